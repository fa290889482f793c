#include "model_levels.hpp"

#include "annulus/rom/operating_point.hpp"
#include "json_reader.hpp"

namespace annulus::rom::detail {
namespace {

json accuracyJson(const CvMetrics& m) {
  return {{"loo_q2", m.q2}, {"loo_rmse", m.rmse}, {"coverage_95", m.coverage95}};
}

json perOutput(const std::vector<CvMetrics>& metrics) {
  json j = json::object();
  for (std::size_t k = 0; k < metrics.size(); ++k) j[outputNames()[k]] = accuracyJson(metrics[k]);
  return j;
}

json hyperJson(const GpHyperparameters& h) {
  return {{"length_scales", std::vector<double>(h.lengthScales.data(),
                                                h.lengthScales.data() + h.lengthScales.size())},
          {"signal_variance", h.signalVariance},
          {"noise_variance", h.noiseVariance}};
}

json failedJson(const std::vector<Provenance::FailedRun>& failed) {
  json f = json::array();
  for (const auto& r : failed)
    f.push_back({{"scenario_hash", r.scenarioHash}, {"reason", r.reason}});
  return f;
}

GpHyperparameters readHyper(Reader& r, const json& h, const std::string& path, ProblemList& p) {
  GpHyperparameters out;
  const auto ls = r.numbers(h, path, "length_scales", kFeatureCount);
  out.lengthScales = Eigen::VectorXd::Ones(kFeatureCount);
  for (std::size_t k = 0; k < ls.size() && k < kFeatureCount; ++k) {
    out.lengthScales(static_cast<Eigen::Index>(k)) = ls[k];
    if (!(ls[k] > 0)) p.add(path + ".length_scales[" + std::to_string(k) + "]", "must be > 0");
  }
  out.signalVariance = r.number(h, path, "signal_variance");
  out.noiseVariance = r.number(h, path, "noise_variance");
  if (!(out.signalVariance > 0)) p.add(path + ".signal_variance", "must be > 0");
  if (!(out.noiseVariance > 0)) p.add(path + ".noise_variance", "must be > 0");
  return out;
}

CvMetrics readMetricsAt(Reader& r, const json& j, const std::string& path) {
  CvMetrics m;
  m.q2 = r.number(j, path, "q2");
  m.rmse = r.number(j, path, "rmse");
  m.coverage95 = r.number(j, path, "coverage95");
  return m;
}

std::vector<std::string> readStrings(const json& j, const std::string& path, ProblemList& p) {
  std::vector<std::string> out;
  if (!j.is_array())
    p.add(path, "must be an array of strings");
  else
    for (const auto& x : j)
      if (x.is_string())
        out.push_back(x.get<std::string>());
      else
        p.add(path, "must be an array of strings");
  return out;
}

void readFineOutputs(Reader& r, const json& outs, FineLevel& f, ProblemList& p) {
  const std::string path = "levels[1].outputs";
  if (!outs.is_array() || outs.size() != kOutputCount) {
    p.add(path, "must be an array of " + std::to_string(kOutputCount) + " outputs");
    return;
  }
  for (std::size_t k = 0; k < kOutputCount; ++k) {
    const json& o = outs[k];
    const std::string op = path + "[" + std::to_string(k) + "]";
    FineOutputModel fo;
    if (const std::string name = r.string(o, op, "name"); name != outputNames()[k])
      p.add(op + ".name", "'" + name + "', expected '" + outputNames()[k] + "'");
    fo.cokriging.rho = r.number(o, op, "rho");
    fo.cokriging.beta = r.number(o, op, "beta");
    if (const json* h = r.member(o, op, "delta_hyperparameters"))
      fo.cokriging.delta = readHyper(r, *h, op + ".delta_hyperparameters", p);
    fo.observed = r.numbers(o, op, "observed", f.inputs.size());
    if (const json* a = r.member(o, op, "accuracy")) {
      fo.leaveOneOut =
          readMetricsAt(r, a->value("leave_one_out", json()), op + ".accuracy.leave_one_out");
      fo.coarseOnFine =
          readMetricsAt(r, a->value("coarse_on_fine", json()), op + ".accuracy.coarse_on_fine");
    }
    f.outputs.push_back(std::move(fo));
  }
}

}  // namespace

void writeLevels(const ModelData& m, json& j) {
  const FineLevel& f = *m.fine;
  std::vector<CvMetrics> coarseAcc, fineAcc;
  for (const auto& o : m.outputs) coarseAcc.push_back(o.leaveOneOut);
  for (const auto& o : f.outputs) fineAcc.push_back(o.leaveOneOut);
  json coarse = {{"name", f.coarseName},
                 {"preset", m.provenance.resolutionPreset},
                 {"runs", m.trainingInputs.size()},
                 {"accuracy", perOutput(coarseAcc)}};
  json inputs = json::array();
  for (const auto& op : f.inputs) {
    json row = json::array();
    for (const auto& field : operatingPointFields()) row.push_back(op.*(field.member));
    inputs.push_back(row);
  }
  json outs = json::array();
  for (std::size_t k = 0; k < f.outputs.size(); ++k) {
    const FineOutputModel& o = f.outputs[k];
    outs.push_back({{"name", outputNames()[k]},
                    {"rho", o.cokriging.rho},
                    {"beta", o.cokriging.beta},
                    {"kernel", "matern52-ard"},
                    {"delta_hyperparameters", hyperJson(o.cokriging.delta)},
                    {"observed", o.observed},
                    {"accuracy",
                     {{"leave_one_out",
                       {{"q2", o.leaveOneOut.q2},
                        {"rmse", o.leaveOneOut.rmse},
                        {"coverage95", o.leaveOneOut.coverage95}}},
                      {"coarse_on_fine",
                       {{"q2", o.coarseOnFine.q2},
                        {"rmse", o.coarseOnFine.rmse},
                        {"coverage95", o.coarseOnFine.coverage95}}}}}});
  }
  json provenance = {{"solver", f.solver},
                     {"solver_version", f.solverVersion},
                     {"design", f.design},
                     {"scenario_hashes", f.scenarioHashes}};
  if (!f.failedRuns.empty()) provenance["failed_runs"] = failedJson(f.failedRuns);
  json fine = {{"name", f.name},
               {"preset", f.preset},
               {"runs", f.inputs.size()},
               {"accuracy", perOutput(fineAcc)},
               {"model",
                "autoregressive co-kriging: y_fine = rho m_coarse + beta + delta (Le Gratiet & "
                "Garnier 2014)"},
               {"provenance", provenance},
               {"inputs", inputs},
               {"outputs", outs}};
  j["levels"] = json::array({coarse, fine});
  j["accuracy"] = perOutput(fineAcc);
}

void readLevels(const json& j, ModelData& m, ProblemList& p) {
  Reader r(p);
  const json* levels = r.member(j, "", "levels");
  if (!levels) return;
  if (!levels->is_array() || levels->size() != 2) {
    p.add("levels", "must be an array of 2 levels, coarse first");
    return;
  }
  if (!r.member(j, "", "accuracy")) return;
  FineLevel f;
  f.coarseName = r.string((*levels)[0], "levels[0]", "name");
  const json& fj = (*levels)[1];
  f.name = r.string(fj, "levels[1]", "name");
  f.preset = r.string(fj, "levels[1]", "preset");
  if (const json* pv = r.member(fj, "levels[1]", "provenance")) {
    f.solver = r.string(*pv, "levels[1].provenance", "solver");
    f.solverVersion = r.string(*pv, "levels[1].provenance", "solver_version");
    f.design = r.string(*pv, "levels[1].provenance", "design");
    if (const json* h = r.member(*pv, "levels[1].provenance", "scenario_hashes"))
      f.scenarioHashes = readStrings(*h, "levels[1].provenance.scenario_hashes", p);
    if (pv->contains("failed_runs")) {
      const json& fr = pv->at("failed_runs");
      for (std::size_t i = 0; fr.is_array() && i < fr.size(); ++i) {
        const std::string fp = "levels[1].provenance.failed_runs[" + std::to_string(i) + "]";
        f.failedRuns.push_back(
            {r.string(fr[i], fp, "scenario_hash"), r.string(fr[i], fp, "reason")});
      }
      if (!fr.is_array()) p.add("levels[1].provenance.failed_runs", "must be an array");
    }
  }
  const auto& fields = operatingPointFields();
  if (const json* in = r.member(fj, "levels[1]", "inputs")) {
    if (!in->is_array() || in->empty())
      p.add("levels[1].inputs", "must be a non-empty array of rows");
    for (std::size_t i = 0; in->is_array() && i < in->size(); ++i) {
      const auto row =
          r.numbers((*in)[i], "levels[1].inputs[" + std::to_string(i) + "]", fields.size());
      OperatingPoint op;
      for (std::size_t k = 0; k < fields.size() && k < row.size(); ++k)
        op.*(fields[k].member) = row[k];
      f.inputs.push_back(op);
    }
  }
  if (f.scenarioHashes.size() != f.inputs.size())
    p.add("levels[1].provenance.scenario_hashes", "size differs from levels[1].inputs");
  if (const json* outs = r.member(fj, "levels[1]", "outputs")) readFineOutputs(r, *outs, f, p);
  m.fine = std::move(f);
}

}  // namespace annulus::rom::detail
