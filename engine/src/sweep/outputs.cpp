// What a sweep leaves in its folder: sweep.json (every point, its status and figures),
// sweep.csv (one row per point) and one SVG per quantity against the swept value.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "annulus/io/csv.hpp"
#include "annulus/io/svg_plot.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/sweep/sweep.hpp"
#include "sweep/quantities.hpp"

namespace annulus::sweep {

const std::vector<Quantity>& simulateQuantities() {
  using F = rom::SummaryFigures;
  static const std::vector<Quantity> q = {
      {"friction_torque_Nm_mean", "friction torque, window mean (N m)",
       [](const F& f) { return f.run.frictionTorque_Nm; }},
      {"drive_torque_Nm_mean", "drive torque, window mean (N m)",
       [](const F& f) { return f.run.driveTorque_Nm; }},
      {"contact_force_N_mean", "contact force, window mean (N)",
       [](const F& f) { return f.run.contactForce_N; }},
      {"deviation_angle_deg_mean", "deviation angle, window mean (deg, + right)",
       [](const F& f) { return f.run.deviationAngle_deg; }},
      {"lateral_displacement_m_mean", "lateral displacement, window mean (m)",
       [](const F& f) { return f.lateralDisplacementMean_m; }},
      {"sfed_J_per_m", "SFED (J/m)", [](const F& f) { return f.run.sfed_J_per_m; }},
      {"tree_J", "TREE (J)", [](const F& f) { return f.run.tree_J; }},
      {"kinetic_energy_J_max", "kinetic energy, window max (J)",
       [](const F& f) { return f.kineticEnergyMax_J; }},
      {"coupling_mean_iterations_per_step", "coupling iterations per step, mean (two-way only)",
       [](const F& f) { return f.couplingMeanIterationsPerStep; }},
  };
  return q;
}

namespace {

namespace fs = std::filesystem;
using ordered_json = nlohmann::ordered_json;

// The column names of the results, in order (a modal sweep's follow the modes it found).
std::vector<std::string> resultColumns(const std::vector<SweepPoint>& points, SweepMode mode) {
  std::vector<std::string> cols;
  if (mode == SweepMode::Simulate) {
    for (const Quantity& q : simulateQuantities()) cols.emplace_back(q.column);
    return cols;
  }
  for (const SweepPoint& p : points)
    for (const auto& [name, v] : p.results)
      if (std::find(cols.begin(), cols.end(), name) == cols.end()) cols.push_back(name);
  return cols;
}

double resultOf(const SweepPoint& p, const std::string& column) {
  for (const auto& [name, v] : p.results)
    if (name == column) return v;
  return std::nan("");
}

std::string plotLabel(const std::string& column, SweepMode mode) {
  if (mode == SweepMode::Simulate)
    for (const Quantity& q : simulateQuantities())
      if (column == q.column) return q.label;
  return column;
}

ordered_json finite(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

ordered_json pointJson(const SweepPoint& p) {
  ordered_json e;
  e["point"] = p.index;
  e["value"] = p.value;
  e["dir"] = p.dir.filename().string();
  e["status"] = p.status;
  e["wall_s"] = finite(p.wall_s);
  if (!p.scenarioHash.empty()) e["scenario_hash"] = p.scenarioHash;
  if (!p.error.empty()) e["error"] = p.error;
  ordered_json r = ordered_json::object();
  for (const auto& [name, v] : p.results) r[name] = finite(v);
  e["results"] = r;
  if (!p.modeKinds.empty()) e["mode_kinds"] = p.modeKinds;
  return e;
}

void writeJson(const std::vector<SweepPoint>& points, const SweepFile& f, const SweepSettings& set,
               const std::string& unit, double wall_s) {
  ordered_json j;
  j["sweep"] = f.name;
  j["key"] = f.key;
  j["unit"] = unit;
  j["values"] = f.values;
  j["mode"] = toString(f.mode);
  j["base"] = f.base.string();
  if (!f.study.empty()) j["study"] = f.study;
  if (f.mode == SweepMode::Simulate) {
    j["fidelity"] = toString(set.fidelity);
    j["fluid_model"] = toString(set.fluidModel);
  }
  j["jobs"] = set.jobs;
  j["wall_s"] = wall_s;
  ordered_json arr = ordered_json::array();
  for (const SweepPoint& p : points) arr.push_back(pointJson(p));
  j["points"] = arr;
  j["failed"] = countStatus(points, "failed");
  std::ofstream((*set.outDir / "sweep.json").string()) << j.dump(2) << "\n";
}

void writeCsv(const std::vector<SweepPoint>& points, const SweepFile& f, const fs::path& out,
              const std::vector<std::string>& cols) {
  std::vector<std::string> header = {"point", f.key, "status_ok", "wall_s"};
  header.insert(header.end(), cols.begin(), cols.end());
  io::CsvWriter csv((out / "sweep.csv").string(), header);
  for (const SweepPoint& p : points) {
    std::vector<double> row = {static_cast<double>(p.index), p.value,
                               p.status == "failed" ? 0.0 : 1.0, p.wall_s};
    for (const auto& c : cols) row.push_back(resultOf(p, c));
    csv.row(row);
  }
}

// One plot per quantity over the points that have it, in the order of the swept value.
void writePlots(const std::vector<SweepPoint>& points, const SweepFile& f, const SweepSettings& set,
                const std::string& unit, const std::vector<std::string>& cols) {
  std::vector<const SweepPoint*> byValue;
  for (const SweepPoint& p : points)
    if (p.status != "failed") byValue.push_back(&p);
  std::sort(byValue.begin(), byValue.end(),
            [](const SweepPoint* a, const SweepPoint* b) { return a->value < b->value; });
  const std::string series = f.mode == SweepMode::Modal
                                 ? std::string("annulus modal")
                                 : "annulus (" + std::string(toString(set.fidelity)) + ", " +
                                       toString(set.fluidModel) + ")";
  for (const std::string& c : cols) {
    std::vector<double> xs, ys;
    for (const SweepPoint* p : byValue)
      if (const double v = resultOf(*p, c); std::isfinite(v)) {
        xs.push_back(p->value);
        ys.push_back(v);
      }
    if (xs.empty()) continue;
    io::SvgPlot plot(f.name + ": " + plotLabel(c, f.mode), f.key + " (" + unit + ")",
                     plotLabel(c, f.mode));
    plot.addLine(series, xs, ys).addScatter("points", xs, ys);
    plot.save((*set.outDir / (c + ".svg")).string());
  }
}

}  // namespace

void writeSweepOutputs(const std::vector<SweepPoint>& points, const SweepFile& f,
                       const SweepSettings& set, double wall_s) {
  const std::vector<std::string> cols = resultColumns(points, f.mode);
  const std::string unit =
      rom::operatingPointFields()[static_cast<std::size_t>(rom::operatingPointFieldIndex(f.key))]
          .unit;
  writeJson(points, f, set, unit, wall_s);
  writeCsv(points, f, *set.outDir, cols);
  writePlots(points, f, set, unit, cols);
}

}  // namespace annulus::sweep
