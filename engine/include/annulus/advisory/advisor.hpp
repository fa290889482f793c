#pragma once
// annulus::Advisor: the in-process facade rig software embeds (no gRPC in this header).
// Thread-safe: const methods may be called concurrently; a loaded Advisor is immutable.
#include <memory>
#include <string>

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

  const rom::Model& model() const { return *model_; }

 private:
  std::shared_ptr<const rom::Model> model_;
};

}  // namespace annulus
