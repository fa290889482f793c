#include "annulus/advisory/advisor.hpp"

#include "annulus/core/error.hpp"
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

}  // namespace annulus
