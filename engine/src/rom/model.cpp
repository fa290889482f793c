#include "annulus/rom/model.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "annulus/core/error.hpp"
#include "annulus/geometry/derived.hpp"
#include "annulus/io/atomic_file.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/rom/parameters_from_scenario.hpp"
#include "annulus/rom/sha256.hpp"
#include "annulus/scenario/scenario_json.hpp"
#include "json_reader.hpp"
#include "model_levels.hpp"

namespace annulus::rom {

using nlohmann::json;

namespace {

json metricsJson(const CvMetrics& m) {
  return {{"q2", m.q2}, {"rmse", m.rmse}, {"coverage95", m.coverage95}};
}

json toJson(const ModelData& m) {
  json j;
  j["schema_version"] = m.schemaVersion;
  j["name"] = m.name;
  j["version"] = m.version;
  j["description"] = m.description;
  j["created_at"] = m.createdAt;
  const Provenance& p = m.provenance;
  j["provenance"] = {{"solver", p.solver},
                     {"solver_version", p.solverVersion},
                     {"engine_version", p.engineVersion},
                     {"git_commit", p.gitCommit},
                     {"resolution_preset", p.resolutionPreset},
                     {"base_scenario_hash", p.baseScenarioHash},
                     {"scenario_hashes", p.scenarioHashes},
                     {"design", p.design}};
  if (!p.failedRuns.empty()) {
    json failed = json::array();
    for (const auto& f : p.failedRuns)
      failed.push_back({{"scenario_hash", f.scenarioHash}, {"reason", f.reason}});
    j["provenance"]["failed_runs"] = failed;
  }
  j["base_scenario"] = json::parse(scenarioToJsonText(m.baseScenario, false));
  json env = json::array();
  for (const auto& e : m.envelope) env.push_back({{"input", e.input}, {"lo", e.lo}, {"hi", e.hi}});
  j["envelope"] = env;
  json names = json::array();
  for (const char* n : featureNames()) names.push_back(n);
  j["features"] = {{"names", names},
                   {"mean", std::vector<double>(m.featureMean.begin(), m.featureMean.end())},
                   {"scale", std::vector<double>(m.featureScale.begin(), m.featureScale.end())}};
  json inputs = json::array();
  for (const auto& op : m.trainingInputs) {
    json row = json::array();
    for (const auto& f : operatingPointFields()) row.push_back(op.*(f.member));
    inputs.push_back(row);
  }
  json inputNames = json::array();
  for (const auto& f : operatingPointFields()) inputNames.push_back(f.key);
  j["training"] = {{"input_names", inputNames}, {"inputs", inputs}};
  json outs = json::array();
  for (const auto& o : m.outputs) {
    outs.push_back({{"name", o.name},
                    {"target", o.target},
                    {"target_mean", o.targetMean},
                    {"target_scale", o.targetScale},
                    {"kernel", "matern52-ard"},
                    {"hyperparameters",
                     {{"length_scales", std::vector<double>(o.hyper.lengthScales.data(),
                                                            o.hyper.lengthScales.data() +
                                                                o.hyper.lengthScales.size())},
                      {"signal_variance", o.hyper.signalVariance},
                      {"noise_variance", o.hyper.noiseVariance}}},
                    {"accuracy",
                     {{"leave_one_out", metricsJson(o.leaveOneOut)},
                      {"k_fold", metricsJson(o.kFold)},
                      {"folds", o.folds}}},
                    {"observed", o.observed}});
  }
  j["outputs"] = outs;
  j["resonance"] = {{"bit_blade_count", m.resonance.bitBladeCount},
                    {"separation", m.resonance.separation},
                    {"rpm_range", {m.resonance.rpmRangeLo, m.resonance.rpmRangeHi}},
                    {"modes", m.modeCount}};
  j["modal_rom"] = {{"method", "dry FE modes + projected added mass and geometric stiffness"},
                    {"elements", m.modal.elements},
                    {"basis_modes_per_group", m.modal.basisModesPerGroup}};
  j["envelope_widening_per_range"] = m.wideningPerRange;
  if (m.fine) detail::writeLevels(m, j);
  return j;
}

using detail::Reader;

CvMetrics readMetrics(Reader& r, const json& j, const std::string& path) {
  CvMetrics m;
  m.q2 = r.number(j, path, "q2");
  m.rmse = r.number(j, path, "rmse");
  m.coverage95 = r.number(j, path, "coverage95");
  return m;
}

GpHyperparameters readHyperparameters(Reader& r, const json& h, const std::string& hp,
                                      ProblemList& problems) {
  GpHyperparameters hyper;
  const auto ls = r.numbers(h, hp, "length_scales", kFeatureCount);
  hyper.lengthScales = Eigen::VectorXd::Ones(kFeatureCount);
  for (std::size_t k = 0; k < ls.size() && k < kFeatureCount; ++k) {
    hyper.lengthScales(static_cast<Eigen::Index>(k)) = ls[k];
    if (!(ls[k] > 0)) problems.add(hp + ".length_scales[" + std::to_string(k) + "]", "must be > 0");
  }
  hyper.signalVariance = r.number(h, hp, "signal_variance");
  hyper.noiseVariance = r.number(h, hp, "noise_variance");
  if (!(hyper.signalVariance > 0)) problems.add(hp + ".signal_variance", "must be > 0");
  if (!(hyper.noiseVariance > 0)) problems.add(hp + ".noise_variance", "must be > 0");
  return hyper;
}

OutputModel readOutput(Reader& r, const json& o, std::size_t i, std::size_t runs,
                       ProblemList& problems) {
  const std::string path = "outputs[" + std::to_string(i) + "]";
  OutputModel om;
  om.name = r.string(o, path, "name");
  if (om.name != outputNames()[i])
    problems.add(path + ".name", "'" + om.name + "', expected '" + outputNames()[i] + "'");
  om.target = r.string(o, path, "target");
  if (om.target.empty()) om.target = kTargetResidual;
  if (om.target != kTargetResidual && om.target != kTargetResidualPerWork)
    problems.add(path + ".target", "'" + om.target + "' is not supported (" + kTargetResidual +
                                       " or " + kTargetResidualPerWork + ")");
  om.targetMean = r.number(o, path, "target_mean");
  om.targetScale = r.number(o, path, "target_scale");
  if (!(om.targetScale > 0)) problems.add(path + ".target_scale", "must be > 0");
  const std::string kernel = r.string(o, path, "kernel");
  if (!kernel.empty() && kernel != "matern52-ard")
    problems.add(path + ".kernel", "'" + kernel + "' is not supported");
  if (const json* h = r.member(o, path, "hyperparameters"))
    om.hyper = readHyperparameters(r, *h, path + ".hyperparameters", problems);
  if (const json* a = r.member(o, path, "accuracy")) {
    om.leaveOneOut = readMetrics(r, a->contains("leave_one_out") ? a->at("leave_one_out") : json(),
                                 path + ".accuracy.leave_one_out");
    om.kFold =
        readMetrics(r, a->contains("k_fold") ? a->at("k_fold") : json(), path + ".accuracy.k_fold");
    om.folds = static_cast<int>(r.number(*a, path + ".accuracy", "folds"));
  }
  om.observed = r.numbers(o, path, "observed", runs);
  return om;
}

void readProvenance(Reader& r, const json& j, ModelData& m, ProblemList& problems) {
  if (const json* p = r.member(j, "", "provenance")) {
    m.provenance.solver = r.string(*p, "provenance", "solver");
    m.provenance.solverVersion = r.string(*p, "provenance", "solver_version");
    m.provenance.engineVersion = r.string(*p, "provenance", "engine_version");
    m.provenance.gitCommit = r.string(*p, "provenance", "git_commit");
    m.provenance.resolutionPreset = r.string(*p, "provenance", "resolution_preset");
    m.provenance.baseScenarioHash = r.string(*p, "provenance", "base_scenario_hash");
    m.provenance.design = r.string(*p, "provenance", "design");
    if (const json* h = r.member(*p, "provenance", "scenario_hashes")) {
      if (!h->is_array())
        problems.add("provenance.scenario_hashes", "must be an array of strings");
      else
        for (const auto& x : *h)
          if (x.is_string())
            m.provenance.scenarioHashes.push_back(x.get<std::string>());
          else
            problems.add("provenance.scenario_hashes", "must be an array of strings");
    }
    if (p->contains("failed_runs")) {  // optional: absent when every run finished
      const json& f = p->at("failed_runs");
      bool ok = f.is_array();
      if (ok)
        for (const auto& x : f) {
          if (!x.is_object() || !x.contains("scenario_hash") || !x["scenario_hash"].is_string() ||
              !x.contains("reason") || !x["reason"].is_string()) {
            ok = false;
            break;
          }
          m.provenance.failedRuns.push_back(
              {x["scenario_hash"].get<std::string>(), x["reason"].get<std::string>()});
        }
      if (!ok)
        problems.add("provenance.failed_runs",
                     "must be an array of {scenario_hash, reason} strings");
    }
  }
}

void readBaseScenario(Reader& r, const json& j, ModelData& m, ProblemList& problems) {
  if (const json* s = r.member(j, "", "base_scenario")) {
    try {
      m.baseScenario = loadScenarioText(s->dump(), "base_scenario");
    } catch (const InputError& e) {
      for (const auto& q : e.problems()) problems.add("base_scenario." + q.path, q.message);
    }
    if (!m.baseScenario.fluid)
      problems.add("base_scenario.fluid", "missing (the ROM varies the fluid)");
  }
}

void readEnvelope(Reader& r, const json& j, ModelData& m, ProblemList& problems) {
  const auto& fields = operatingPointFields();
  if (const json* env = r.member(j, "", "envelope")) {
    if (!env->is_array() || env->size() != fields.size()) {
      problems.add("envelope", "must be an array of " + std::to_string(fields.size()) + " ranges");
    } else {
      for (std::size_t i = 0; i < env->size(); ++i) {
        const std::string path = "envelope[" + std::to_string(i) + "]";
        EnvelopeRange e;
        e.input = r.string((*env)[i], path, "input");
        e.lo = r.number((*env)[i], path, "lo");
        e.hi = r.number((*env)[i], path, "hi");
        if (e.input != fields[i].key)
          problems.add(path + ".input", "'" + e.input + "', expected '" + fields[i].key + "'");
        if (e.lo > e.hi) problems.add(path, "lo > hi");
        m.envelope.push_back(e);
      }
    }
  }
}

void readFeatures(Reader& r, const json& j, ModelData& m, ProblemList& problems) {
  if (const json* f = r.member(j, "", "features")) {
    const auto mean = r.numbers(*f, "features", "mean", kFeatureCount);
    const auto scale = r.numbers(*f, "features", "scale", kFeatureCount);
    if (const json* names = r.member(*f, "features", "names")) {
      bool ok = names->is_array() && names->size() == kFeatureCount;
      for (std::size_t i = 0; ok && i < kFeatureCount; ++i)
        ok = (*names)[i].is_string() && (*names)[i].get<std::string>() == featureNames()[i];
      if (!ok) problems.add("features.names", "do not match this engine's dimensionless groups");
    }
    for (std::size_t i = 0; i < kFeatureCount && i < mean.size() && i < scale.size(); ++i) {
      m.featureMean[i] = mean[i];
      m.featureScale[i] = scale[i];
      if (!(scale[i] > 0)) problems.add("features.scale[" + std::to_string(i) + "]", "must be > 0");
    }
  }
}

// The training rows; returns how many runs there are (0 when absent or invalid).
std::size_t readTraining(Reader& r, const json& j, ModelData& m, ProblemList& problems) {
  const auto& fields = operatingPointFields();
  std::size_t runs = 0;
  if (const json* t = r.member(j, "", "training")) {
    if (const json* in = r.member(*t, "training", "inputs")) {
      if (!in->is_array() || in->empty()) {
        problems.add("training.inputs", "must be a non-empty array of rows");
      } else {
        runs = in->size();
        for (std::size_t i = 0; i < in->size(); ++i) {
          const auto row =
              r.numbers((*in)[i], "training.inputs[" + std::to_string(i) + "]", fields.size());
          OperatingPoint op;
          for (std::size_t k = 0; k < fields.size() && k < row.size(); ++k)
            op.*(fields[k].member) = row[k];
          m.trainingInputs.push_back(op);
        }
      }
    }
  }
  return runs;
}

void readOutputs(Reader& r, const json& j, ModelData& m, std::size_t runs, ProblemList& problems) {
  if (const json* outs = r.member(j, "", "outputs")) {
    if (!outs->is_array() || outs->size() != kOutputCount) {
      problems.add("outputs", "must be an array of " + std::to_string(kOutputCount) + " outputs");
    } else {
      for (std::size_t i = 0; i < kOutputCount; ++i) {
        m.outputs.push_back(readOutput(r, (*outs)[i], i, runs, problems));
      }
    }
  }
}

void readResonance(Reader& r, const json& j, ModelData& m, ProblemList& problems) {
  if (const json* res = r.member(j, "", "resonance")) {
    const double blades = r.number(*res, "resonance", "bit_blade_count");
    if (!(blades >= 1 && blades <= 20))
      problems.add("resonance.bit_blade_count", "must be 1..20");
    else
      m.resonance.bitBladeCount = static_cast<int>(blades);
    m.resonance.separation = r.number(*res, "resonance", "separation");
    if (!(m.resonance.separation > 0 && m.resonance.separation < 1))
      problems.add("resonance.separation", "must be in (0, 1)");
    const auto range = r.numbers(*res, "resonance", "rpm_range", 2);
    if (range.size() == 2) {
      m.resonance.rpmRangeLo = range[0];
      m.resonance.rpmRangeHi = range[1];
      if (!(range[0] < range[1])) problems.add("resonance.rpm_range", "must be increasing");
    }
    const double modes = r.number(*res, "resonance", "modes");
    if (!(modes >= 1 && modes <= 64))
      problems.add("resonance.modes", "must be 1..64");
    else
      m.modeCount = static_cast<int>(modes);
  }
}

void readModalRom(Reader& r, const json& j, ModelData& m, ProblemList& problems) {
  if (const json* mr = r.member(j, "", "modal_rom")) {
    const double el = r.number(*mr, "modal_rom", "elements");
    if (!(el >= 4 && el <= 2000))
      problems.add("modal_rom.elements", "must be 4..2000");
    else
      m.modal.elements = static_cast<int>(el);
    const double b = r.number(*mr, "modal_rom", "basis_modes_per_group");
    if (!(b >= 1 && b <= kMaxBasisPerGroup))
      problems.add("modal_rom.basis_modes_per_group",
                   "must be 1.." + std::to_string(kMaxBasisPerGroup));
    else
      m.modal.basisModesPerGroup = static_cast<int>(b);
  }
}

ModelData fromJson(const json& j, ProblemList& problems) {
  ModelData m;
  Reader r(problems);
  m.schemaVersion = r.string(j, "", "schema_version");
  const bool multiFidelity = m.schemaVersion == kSchemaVersionMultiFidelity;
  if (!m.schemaVersion.empty() && m.schemaVersion != kSchemaVersion && !multiFidelity)
    problems.add("schema_version", "'" + m.schemaVersion + "' is not supported; expected '" +
                                       kSchemaVersion + "' or '" + kSchemaVersionMultiFidelity +
                                       "'");
  if (!multiFidelity && j.contains("levels"))
    problems.add("levels", "a two-level artifact needs schema_version '" +
                               std::string(kSchemaVersionMultiFidelity) + "'");
  m.name = r.string(j, "", "name");
  m.version = r.string(j, "", "version");
  m.description = r.string(j, "", "description");
  m.createdAt = r.string(j, "", "created_at");
  readProvenance(r, j, m, problems);
  readBaseScenario(r, j, m, problems);
  readEnvelope(r, j, m, problems);
  readFeatures(r, j, m, problems);
  const std::size_t runs = readTraining(r, j, m, problems);
  readOutputs(r, j, m, runs, problems);
  readResonance(r, j, m, problems);
  readModalRom(r, j, m, problems);
  m.wideningPerRange = r.number(j, "", "envelope_widening_per_range");
  if (!(m.wideningPerRange >= 0)) problems.add("envelope_widening_per_range", "must be >= 0");
  m.resonance.holeDiameter_m = m.baseScenario.well.holeDiameter_m;
  m.resonance.pipeDiameter_m = m.baseScenario.string.outerDiameter_m;
  if (multiFidelity) detail::readLevels(j, m, problems);
  return m;
}

std::string canonicalContent(json j) {
  j.erase("checksum");
  return j.dump();
}

}  // namespace

std::string artifactChecksum(const std::string& jsonText) {
  return sha256Hex(canonicalContent(json::parse(jsonText)));
}

namespace {

// The GP inputs of a set of runs (their dimensionless groups, standardised as the model's) and
// each run's soft-string baseline and work scale: the GPs learn the fluid's correction to the
// baseline, per unit of work (docs/design.md, "Reduced-order model").
struct TrainingSet {
  Eigen::MatrixXd X;
  std::vector<OutputVector> baselines, workScales;
};

TrainingSet trainingSet(const Scenario& base, const std::vector<OperatingPoint>& inputs,
                        const ModelData& data) {
  const std::size_t n = inputs.size();
  TrainingSet ts{Eigen::MatrixXd(static_cast<Eigen::Index>(n), kFeatureCount),
                 std::vector<OutputVector>(n), std::vector<OutputVector>(n)};
  for (std::size_t i = 0; i < n; ++i) {
    const Scenario s = applyOperatingPoint(base, inputs[i]);
    const DerivedQuantities d = derive(s);
    const FeatureParameters fp = featureParametersFromScenario(s, d);
    const FeatureVector f = dimensionlessGroups(fp);
    for (int k = 0; k < kFeatureCount; ++k)
      ts.X(static_cast<Eigen::Index>(i), k) = (f[k] - data.featureMean[k]) / data.featureScale[k];
    ts.baselines[i] = softStringBaseline(fp);
    ts.workScales[i] = outputWorkScale(fp);
  }
  return ts;
}

// Output k's observed values as the GP's standardised targets.
Eigen::VectorXd standardisedTargets(const OutputModel& o, int k,
                                    const std::vector<double>& observed, const TrainingSet& ts) {
  const std::size_t n = ts.baselines.size();
  Eigen::VectorXd t(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double w = o.workScale(ts.workScales[i], k);
    t(static_cast<Eigen::Index>(i)) =
        ((observed[i] - ts.baselines[i][k]) / w - o.targetMean) / o.targetScale;
  }
  return t;
}

}  // namespace

Model::Model(ModelData data, std::string sourcePath)
    : data_(std::move(data)), sourcePath_(std::move(sourcePath)) {
  ProblemList problems;
  const std::size_t n = data_.trainingInputs.size();
  if (n == 0) problems.add("training.inputs", "no training runs");
  if (data_.outputs.size() != kOutputCount)
    problems.add("outputs", "expected " + std::to_string(kOutputCount) + " outputs");
  if (data_.envelope.size() != operatingPointFields().size())
    problems.add("envelope",
                 "expected " + std::to_string(operatingPointFields().size()) + " ranges");
  for (std::size_t k = 0; k < data_.outputs.size(); ++k)
    if (data_.outputs[k].observed.size() != n)
      problems.add("outputs[" + std::to_string(k) + "].observed",
                   "size differs from the training runs");
  problems.throwIfAny();
  baseForPredict_ = data_.baseScenario;
  baseForPredict_.appliedDefaults.clear();
  baseForPredict_.name.clear();
  data_.resonance.holeDiameter_m = data_.baseScenario.well.holeDiameter_m;
  data_.resonance.pipeDiameter_m = data_.baseScenario.string.outerDiameter_m;
  try {
    modalRom_ = modalRomFromScenario(baseForPredict_, data_.modal);
  } catch (const std::runtime_error& e) {
    throw InputError("modal_rom", e.what());
  }
  const TrainingSet ts = trainingSet(baseForPredict_, data_.trainingInputs, data_);
  for (int k = 0; k < kOutputCount; ++k) {
    const OutputModel& o = data_.outputs[k];
    const Eigen::VectorXd t = standardisedTargets(o, k, o.observed, ts);
    try {
      gps_[k] = GaussianProcess(ts.X, t, o.hyper);
    } catch (const std::runtime_error& e) {
      throw InputError("outputs[" + std::to_string(k) + "]", e.what());
    }
  }
  if (data_.fine) {
    data_.schemaVersion = kSchemaVersionMultiFidelity;
    buildFineLevel();
  }
}

void Model::buildFineLevel() {
  const FineLevel& f = *data_.fine;
  ProblemList problems;
  const std::size_t n = f.inputs.size();
  if (n == 0) problems.add("levels[1].inputs", "no fine runs");
  if (f.outputs.size() != kOutputCount)
    problems.add("levels[1].outputs", "expected " + std::to_string(kOutputCount) + " outputs");
  for (std::size_t k = 0; k < f.outputs.size(); ++k)
    if (f.outputs[k].observed.size() != n)
      problems.add("levels[1].outputs[" + std::to_string(k) + "].observed",
                   "size differs from the fine runs");
  problems.throwIfAny();
  const TrainingSet ts = trainingSet(baseForPredict_, f.inputs, data_);
  for (int k = 0; k < kOutputCount; ++k) {
    const OutputModel& o = data_.outputs[k];
    const Eigen::VectorXd t = standardisedTargets(o, k, f.outputs[k].observed, ts);
    try {
      fine_.emplace_back(gps_[k], ts.X, t, f.outputs[k].cokriging);
    } catch (const std::runtime_error& e) {
      throw InputError("levels[1].outputs[" + std::to_string(k) + "]", e.what());
    }
  }
}

std::shared_ptr<const Model> Model::loadText(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(source, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(source, "a model artifact is a JSON object");
  ProblemList problems;
  // Checksum first: a file that was altered is rejected whatever else it contains.
  if (!j.contains("checksum") || !j["checksum"].is_object() || !j["checksum"].contains("value") ||
      !j["checksum"]["value"].is_string()) {
    problems.add("checksum", "missing (expected {\"algorithm\": \"sha256\", \"value\": HEX})");
  } else {
    if (j["checksum"].value("algorithm", "") != "sha256")
      problems.add("checksum.algorithm", "must be 'sha256'");
    const std::string expected = sha256Hex(canonicalContent(j));
    const std::string stored = j["checksum"]["value"].get<std::string>();
    if (stored != expected)
      problems.add("checksum.value", "mismatch: the file's content hashes to " + expected +
                                         " but it records " + stored +
                                         " (file altered or truncated)");
  }
  ModelData data = fromJson(j, problems);
  if (!problems.empty()) {
    std::vector<InputProblem> ps = problems.problems();
    for (auto& p : ps) p.path = source + ": " + p.path;
    throw InputError(ps);
  }
  try {
    return std::make_shared<const Model>(std::move(data), source);
  } catch (const InputError& e) {
    std::vector<InputProblem> ps = e.problems();
    for (auto& p : ps) p.path = source + ": " + p.path;
    throw InputError(ps);
  }
}

std::shared_ptr<const Model> Model::loadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the model file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return loadText(ss.str(), path);
}

std::string Model::toJsonText(int indent) const {
  json j = toJson(data_);
  j["checksum"] = {{"algorithm", "sha256"}, {"value", sha256Hex(canonicalContent(j))}};
  return j.dump(indent);
}

void Model::saveFile(const std::string& path) const {
  io::writeFileAtomically(path, toJsonText(2) + "\n");
}

FeatureVector Model::normalisedFeatures(const OperatingPoint& p) const {
  const Scenario s = applyOperatingPoint(baseForPredict_, p);
  const DerivedQuantities d = derive(s);
  FeatureVector f = dimensionlessGroups(featureParametersFromScenario(s, d));
  for (int k = 0; k < kFeatureCount; ++k)
    f[k] = (f[k] - data_.featureMean[k]) / data_.featureScale[k];
  return f;
}

Prediction Model::predict(const OperatingPoint& p) const { return predictWith(p, multiFidelity()); }

Prediction Model::predictCoarse(const OperatingPoint& p) const { return predictWith(p, false); }

Prediction Model::predictWith(const OperatingPoint& p, bool fine) const {
  const Scenario s = applyOperatingPoint(baseForPredict_, p);
  const DerivedQuantities d = derive(s);
  const FeatureParameters fp = featureParametersFromScenario(s, d);
  FeatureVector z = dimensionlessGroups(fp);
  for (int k = 0; k < kFeatureCount; ++k)
    z[k] = (z[k] - data_.featureMean[k]) / data_.featureScale[k];
  const OutputVector base = softStringBaseline(fp), work = outputWorkScale(fp);

  Prediction out;
  out.modelName = data_.name;
  out.modelVersion = data_.version;
  // Envelope check in the operating-point inputs (what the caller knows), PHYSICS-free.
  double worstExcess = 0.0;
  const auto& fields = operatingPointFields();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const EnvelopeRange& e = data_.envelope[i];
    const double v = p.*(fields[i].member);
    if (v >= e.lo && v <= e.hi) continue;
    const double width = e.hi > e.lo ? e.hi - e.lo : std::max(std::abs(e.lo), 1e-300);
    const double excess = (v < e.lo ? e.lo - v : v - e.hi) / width;
    worstExcess = std::max(worstExcess, excess);
    out.outOfEnvelope.push_back(std::string(fields[i].key) + " = " + formatNumber(v) + " is " +
                                (v < e.lo ? "below" : "above") + " the calibrated range [" +
                                formatNumber(e.lo) + ", " + formatNumber(e.hi) + "] " +
                                fields[i].unit);
  }
  out.inEnvelope = out.outOfEnvelope.empty();
  const double widen = 1.0 + data_.wideningPerRange * worstExcess;

  thread_local Eigen::VectorXd workspace;
  Estimate* estimates[kOutputCount] = {&out.frictionTorque_Nm, &out.deviationAngle_deg,
                                       &out.sfed_J_per_m, &out.tree_J, &out.contactForce_N};
  for (int k = 0; k < kOutputCount; ++k) {
    double mean = 0, var = 0;
    if (fine)
      fine_[static_cast<std::size_t>(k)].predict(z.data(), mean, var, workspace);
    else
      gps_[k].predict(z.data(), mean, var, workspace);
    const OutputModel& o = data_.outputs[k];
    const double w = o.workScale(work, k);
    estimates[k]->mean = base[k] + w * (o.targetMean + o.targetScale * mean);
    if (outputIsNonNegative(k)) estimates[k]->mean = std::max(0.0, estimates[k]->mean);
    estimates[k]->std = w * o.targetScale * std::sqrt(var) * widen;
  }
  out.uncertaintyWidening = widen;
  out.recomputationSuggested = !out.inEnvelope;

  NaturalMode modes[64];
  const int nModes = modalRom_.naturalModes(p.density_kg_m3, effectiveTensionFromScenario_N(s, d),
                                            data_.modeCount, modes, 64);
  out.modes.assign(modes, modes + nModes);
  out.risk = resonanceRisk(p.rotarySpeed_rpm, modes, nModes, data_.resonance);
  return out;
}

}  // namespace annulus::rom
