#pragma once
// annulus::Advisor: the in-process facade rig software embeds (no gRPC in this header).
// Thread-safe: const methods may be called concurrently; a loaded Advisor is immutable.
#include <memory>
#include <string>

#include "annulus/advisory/friction.hpp"
#include "annulus/advisory/recommend.hpp"
#include "annulus/advisory/rules.hpp"
#include "annulus/advisory/types.hpp"

namespace annulus {

namespace rom {
class Model;
}

class Advisor {
 public:
  // Loads and validates a model artifact (JSON); throws InputError naming what is wrong.
  static std::shared_ptr<const Advisor> fromFile(const std::string& modelPath);
  explicit Advisor(std::shared_ptr<const rom::Model> model);

  ModelInfo info() const;
  // Validates the point (InputError naming each bad field: non-finite, negative, unphysical).
  Prediction predict(const OperatingPoint& point) const;
  // Setpoint search over this model (annulus/advisory/recommend.hpp), with the study's field
  // strategies when a rule set is given; the annular area comes from the model's geometry.
  advisory::Recommendation recommend(advisory::RecommendRequest request,
                                     const advisory::RuleSet* rules = nullptr) const;
  // Friction coefficient from measured surface torque, searched over the model's calibrated
  // friction range (annulus/advisory/friction.hpp).
  advisory::FrictionEstimate estimateFriction(const advisory::FrictionMeasurement& m) const;

  const rom::Model& model() const { return *model_; }

 private:
  std::shared_ptr<const rom::Model> model_;
};

}  // namespace annulus
