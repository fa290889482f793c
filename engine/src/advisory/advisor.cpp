#include "annulus/advisory/advisor.hpp"

#include "annulus/core/error.hpp"
#include "annulus/geometry/derived.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"

namespace annulus {

std::shared_ptr<const Advisor> Advisor::fromFile(const std::string& modelPath) {
  return std::make_shared<const Advisor>(rom::Model::loadFile(modelPath));
}

Advisor::Advisor(std::shared_ptr<const rom::Model> model) : model_(std::move(model)) {
  if (!model_) throw InputError("model", "no model given");
}

ModelInfo Advisor::info() const {
  const rom::ModelData& d = model_->data();
  ModelInfo i;
  i.name = d.name;
  i.version = d.version;
  i.path = model_->sourcePath();
  i.schemaVersion = d.schemaVersion;
  i.createdAt = d.createdAt;
  i.solverVersion = d.provenance.solver + " " + d.provenance.solverVersion;
  i.trainingRuns = static_cast<int>(d.trainingInputs.size());
  for (const auto& e : d.envelope) i.envelope.push_back({e.input, {e.lo, e.hi}});
  return i;
}

Prediction Advisor::predict(const OperatingPoint& point) const {
  rom::validateOperatingPoint(point);
  return model_->predict(point);
}

advisory::Recommendation Advisor::recommend(advisory::RecommendRequest request,
                                            const advisory::RuleSet* rules) const {
  if (!(request.geometry.annularArea_m2 > 0)) {
    const DerivedQuantities d = derive(model_->data().baseScenario);
    if (d.fluid) request.geometry.annularArea_m2 = d.fluid->annularArea_m2;
  }
  return advisory::recommend(
      request, [this](const OperatingPoint& p) { return predict(p); }, rules);
}

advisory::FrictionEstimate Advisor::estimateFriction(const advisory::FrictionMeasurement& m) const {
  double lo = 0.05, hi = 0.6;
  for (const auto& e : model_->data().envelope)
    if (e.input == "friction_coefficient") lo = e.lo, hi = e.hi;
  return advisory::estimateFriction(
      m, [this](const OperatingPoint& p) { return predict(p); }, lo, hi);
}

}  // namespace annulus
