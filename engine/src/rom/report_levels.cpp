// The two-level part of the accuracy report (report.hpp): the fine level's leave-one-out accuracy
// beside the coarse level predicting the same fine runs, and the coarse-vs-fine plots.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "annulus/geometry/derived.hpp"
#include "annulus/io/svg_plot.hpp"
#include "annulus/rom/features.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/rom/report.hpp"
#include "rom/report_scale.hpp"

namespace annulus::rom {
namespace fs = std::filesystem;

std::vector<FineLevelPoint> fineLevelPredictions(const Model& m, int output) {
  const ModelData& d = m.data();
  if (!d.fine) return {};
  const FineLevel& f = *d.fine;
  const OutputModel& o = d.outputs.at(static_cast<std::size_t>(output));
  Eigen::VectorXd looMean, looVar;
  m.fineModel(output).leaveOneOut(looMean, looVar);
  std::vector<FineLevelPoint> out(f.inputs.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const detail::OutputScale sc = detail::outputScale(d, f.inputs[i], output);
    const auto toOutput = [&](double t) { return sc.value(t); };
    const auto toStd = [&](double v) { return sc.std(v); };
    FineLevelPoint& p = out[i];
    p.scenarioHash = i < f.scenarioHashes.size() ? f.scenarioHashes[i] : "";
    p.computed = f.outputs[static_cast<std::size_t>(output)].observed[i];
    const auto& hashes = d.provenance.scenarioHashes;
    const auto it = std::find(hashes.begin(), hashes.end(), p.scenarioHash);
    p.coarseComputed = it == hashes.end()
                           ? std::numeric_limits<double>::quiet_NaN()
                           : o.observed[static_cast<std::size_t>(it - hashes.begin())];
    const FeatureVector z = m.normalisedFeatures(f.inputs[i]);
    double cm = 0, cv = 0;
    m.gp(output).predict(z.data(), cm, cv);
    p.coarsePredicted = toOutput(cm);
    p.coarseStd = toStd(cv);
    p.fineLoo = toOutput(looMean(static_cast<Eigen::Index>(i)));
    p.fineLooStd = toStd(looVar(static_cast<Eigen::Index>(i)));
  }
  return out;
}

namespace {

using detail::fmt;

// Coarse vs fine for output k: against each fine run, the coarse level's prediction and the fine
// level's LOO prediction with their 95 % intervals, and the coarse run at the same point.
void plotCoarseVsFine(const Model& m, int k, const std::vector<FineLevelPoint>& pts,
                      const std::string& path) {
  const ModelData& d = m.data();
  const FineLevel& f = *d.fine;
  std::vector<double> xs, coarseRun, coarseModel, fineModel, clo, chi, flo, fhi;
  double a = 1e300, b = -1e300;
  for (const auto& p : pts) {
    xs.push_back(p.computed);
    coarseRun.push_back(p.coarseComputed);
    coarseModel.push_back(p.coarsePredicted);
    fineModel.push_back(p.fineLoo);
    clo.push_back(p.coarsePredicted - 1.96 * p.coarseStd);
    chi.push_back(p.coarsePredicted + 1.96 * p.coarseStd);
    flo.push_back(p.fineLoo - 1.96 * p.fineLooStd);
    fhi.push_back(p.fineLoo + 1.96 * p.fineLooStd);
    for (double v : {p.computed, clo.back(), chi.back(), flo.back(), fhi.back()}) {
      a = std::min(a, v);
      b = std::max(b, v);
    }
    if (std::isfinite(p.coarseComputed))
      a = std::min(a, p.coarseComputed), b = std::max(b, p.coarseComputed);
  }
  if (!(b > a)) a -= 1.0, b += 1.0;
  const std::string name = outputNames()[static_cast<std::size_t>(k)];
  io::SvgPlot plot(d.name + ": " + name + ", " + f.coarseName + " vs " + f.name,
                   "computed at the " + f.name + " level: " + name, "predicted / computed " + name);
  plot.addLine("y = x", {a, b}, {a, b});
  plot.addErrorBars(f.coarseName + " level 95% interval", xs, clo, chi);
  plot.addScatter(f.coarseName + " level (model)", xs, coarseModel);
  plot.addErrorBars(f.name + " level LOO 95% interval", xs, flo, fhi);
  plot.addScatter(f.name + " level (co-kriging, leave-one-out)", xs, fineModel);
  std::vector<double> nx, ny;
  for (std::size_t i = 0; i < xs.size(); ++i)
    if (std::isfinite(coarseRun[i])) nx.push_back(xs[i]), ny.push_back(coarseRun[i]);
  if (!nx.empty()) plot.addScatter(f.coarseName + " run at the same point", nx, ny);
  plot.setXRange(a, b).setYRange(a, b).setEqualAspect(true).setSize(560, 560);
  plot.save(path);
}

}  // namespace

std::string fineLevelReport(const Model& m, const std::string& dir) {
  const ModelData& d = m.data();
  if (!d.fine) return "";
  const FineLevel& f = *d.fine;
  std::ostringstream md;
  md << "## Levels: " << f.coarseName << " and " << f.name << " (served)\n\n"
     << "- " << f.coarseName << ": " << d.trainingInputs.size() << " runs, preset "
     << d.provenance.resolutionPreset << " (the tables above)\n"
     << "- " << f.name << ": " << f.inputs.size() << " runs, preset " << f.preset << ", "
     << f.solver << " " << f.solverVersion << ", " << f.design << "; served: y_" << f.name
     << " = rho m_" << f.coarseName << " + beta + delta (co-kriging)\n\n"
     << "On the " << f.name << " runs: the " << f.name
     << " level by leave-one-out over them, against the " << f.coarseName
     << " level alone predicting them (its error there is mostly the resolution bias).\n\n"
     << "| output | rho | " << f.name << " LOO Q2 | " << f.name << " LOO RMSE | " << f.name
     << " LOO 95% coverage | " << f.coarseName << " Q2 | " << f.coarseName << " RMSE | "
     << f.coarseName << " 95% coverage |\n|---|---|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < f.outputs.size(); ++k) {
    const FineOutputModel& o = f.outputs[k];
    md << "| " << outputNames()[k] << " | " << fmt(o.cokriging.rho, "%.3f") << " | "
       << fmt(o.leaveOneOut.q2, "%.4f") << " | " << fmt(o.leaveOneOut.rmse) << " | "
       << fmt(o.leaveOneOut.coverage95, "%.2f") << " | " << fmt(o.coarseOnFine.q2, "%.4f") << " | "
       << fmt(o.coarseOnFine.rmse) << " | " << fmt(o.coarseOnFine.coverage95, "%.2f") << " |\n";
  }
  md << "\n";
  for (int k = 0; k < kOutputCount; ++k) {
    const std::string name = outputNames()[static_cast<std::size_t>(k)];
    const std::vector<FineLevelPoint> pts = fineLevelPredictions(m, k);
    const std::string svg = "levels_" + name + ".svg";
    plotCoarseVsFine(m, k, pts, (fs::path(dir) / svg).string());
    std::ofstream csv(fs::path(dir) / ("levels_" + name + ".csv"));
    csv << "run,scenario_hash,computed_" << f.name << ",computed_" << f.coarseName << ",predicted_"
        << f.coarseName << ",std_" << f.coarseName << ",predicted_" << f.name << "_loo,std_"
        << f.name << "_loo\n";
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const FineLevelPoint& p = pts[i];
      csv << i << "," << p.scenarioHash << "," << p.computed << ",";
      if (std::isfinite(p.coarseComputed)) csv << p.coarseComputed;
      csv << "," << p.coarsePredicted << "," << p.coarseStd << "," << p.fineLoo << ","
          << p.fineLooStd << "\n";
    }
    md << "![" << name << ", " << f.coarseName << " vs " << f.name << "](" << svg << ")\n";
  }
  md << "\n";
  return md.str();
}

}  // namespace annulus::rom
