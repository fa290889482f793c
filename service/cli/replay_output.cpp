#include "cli/replay_output.hpp"

#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "annulus/core/error.hpp"
#include "annulus/io/csv.hpp"
#include "annulus/io/svg_plot.hpp"

namespace annulus::cli {

namespace {

std::string num(const std::optional<double>& v) { return v ? formatNumber(*v) : ""; }

std::string isoTime(const std::optional<std::int64_t>& t_ms) {
  if (!t_ms) return "";
  const std::time_t s = static_cast<std::time_t>(*t_ms / 1000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(((*t_ms % 1000) + 1000) % 1000));
  return buf;
}

std::string joined(const std::vector<std::string>& v, std::size_t omitted) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : "; ") + x;
  if (omitted)
    s += (s.empty() ? "" : "; ") + std::string("and ") + std::to_string(omitted) + " more";
  return s;
}

// x axis of the plots: seconds from the first row with time, else the row number.
std::vector<double> xAxis(const std::vector<ReplayRecord>& r, std::string& label) {
  std::optional<std::int64_t> t0;
  for (const auto& x : r)
    if (x.time_unix_ms && (!t0 || *x.time_unix_ms < *t0)) t0 = x.time_unix_ms;
  label = t0 ? "time from the first row (s)" : "log row";
  std::vector<double> xs;
  for (const auto& x : r)
    xs.push_back(t0 && x.time_unix_ms ? 1e-3 * static_cast<double>(*x.time_unix_ms - *t0)
                                      : static_cast<double>(x.row));
  return xs;
}

}  // namespace

void writeAdvisoriesCsv(const std::string& path, const std::vector<ReplayRecord>& records) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "cannot write");
  out << "row,time_utc,time_unix_ms,depth_m,rig_state,rotary_speed_rpm,feed_force_N,"
         "flow_rate_L_min,density_kg_m3,kinematic_viscosity_m2_s,pump_pressure_Pa,"
         "predicted_torque_Nm,predicted_torque_sigma_Nm,measured_torque_Nm,friction_estimate,"
         "friction_note,alerts,channel_issues,row_error,well_operation,well_expected,"
         "well_measured\n";
  for (const ReplayRecord& r : records) {
    const OperatingPoint& p = r.point;
    const bool ok = r.rowError.empty();
    out << r.row << ',' << isoTime(r.time_unix_ms) << ','
        << (r.time_unix_ms ? std::to_string(*r.time_unix_ms) : "") << ',' << num(r.depth_m) << ','
        << r.rigState << ',';
    if (ok)
      out << formatNumber(p.rotarySpeed_rpm) << ',' << formatNumber(p.feedForce_N) << ','
          << formatNumber(p.flowRate_L_min) << ',' << formatNumber(p.density_kg_m3) << ','
          << formatNumber(p.kinematicViscosity_m2_s) << ',' << formatNumber(p.pumpPressure_Pa);
    else
      out << ",,,,,";
    out << ',' << (r.predictedTorque_Nm ? formatNumber(r.predictedTorque_Nm->mean) : "") << ','
        << (r.predictedTorque_Nm ? formatNumber(r.predictedTorque_Nm->std) : "") << ','
        << num(r.measuredTorque_Nm) << ',' << num(r.frictionEstimate) << ','
        << io::csvField(r.frictionNote) << ',' << io::csvField(joined(r.alerts, 0)) << ','
        << io::csvField(joined(r.issues, r.issuesOmitted)) << ',' << io::csvField(r.rowError) << ','
        << r.wellOperation << ',' << num(r.wellExpected) << ',' << num(r.wellMeasured) << '\n';
  }
  if (!out) throw InputError(path, "write failed");
}

std::string writeReplayJson(const std::string& path, const ReplaySummary& s,
                            const std::vector<ReplayRecord>& records) {
  nlohmann::json j;
  j["log"] = s.log;
  j["source"] = s.source;
  j["model"] = s.model;
  j["well"] = s.well.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.well);
  std::map<std::string, std::size_t> states, reasons;
  std::size_t answered = 0, estimates = 0, listed = 0, omitted = 0, alerts = 0, logged = 0;
  nlohmann::json skipped = nlohmann::json::array();
  for (const ReplayRecord& r : records) {
    if (!r.rowError.empty()) {
      if (skipped.size() < 100) skipped.push_back({{"row", r.row}, {"error", r.rowError}});
      continue;
    }
    ++answered;
    ++states[r.rigState];
    for (const auto& reason : r.issueReasons) ++reasons[reason];
    listed += r.issues.size();
    omitted += r.issuesOmitted;
    estimates += r.frictionEstimate.has_value();
    logged += r.frictionEstimate && r.frictionBitDepth_m;
    alerts += !r.alerts.empty();
  }
  j["rows"] = records.size();
  j["rows_answered"] = answered;
  j["rows_skipped"] = records.size() - answered;
  j["skipped"] = skipped;
  j["rig_states"] = states;
  j["channel_issues"] = reasons;
  j["channel_issues_listed"] = listed;
  j["channel_issues_omitted"] = omitted;
  j["friction_estimates"] = estimates;
  j["friction_log_points"] = logged;
  j["rows_with_alerts"] = alerts;
  j["truncated"] = s.truncated;
  j["elapsed_s"] = s.elapsed_s;
  j["rows_per_s"] = s.elapsed_s > 0 ? static_cast<double>(records.size()) / s.elapsed_s : 0.0;
  const std::string text = j.dump(2);
  std::ofstream out(path);
  out << text << "\n";
  if (!out) throw InputError(path, "cannot write");
  return text;
}

void writeReplayPlots(const std::string& dir, const std::vector<ReplayRecord>& records) {
  std::string xLabel;
  const std::vector<double> xs = xAxis(records, xLabel);
  std::vector<double> tx, pred, lo, hi, mx, meas, fx, fv;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const ReplayRecord& r = records[i];
    if (r.predictedTorque_Nm) {
      tx.push_back(xs[i]);
      pred.push_back(r.predictedTorque_Nm->mean);
      lo.push_back(r.predictedTorque_Nm->mean - 1.959964 * r.predictedTorque_Nm->std);
      hi.push_back(r.predictedTorque_Nm->mean + 1.959964 * r.predictedTorque_Nm->std);
    }
    if (r.measuredTorque_Nm) mx.push_back(xs[i]), meas.push_back(*r.measuredTorque_Nm);
    if (r.frictionEstimate) fx.push_back(xs[i]), fv.push_back(*r.frictionEstimate);
  }
  io::SvgPlot torque("Measured vs predicted friction torque", xLabel, "torque (N m)");
  torque.addLine("predicted", tx, pred).addLine("95 % band, lower", tx, lo);
  torque.addLine("95 % band, upper", tx, hi).addScatter("measured (TQA)", mx, meas);
  torque.setSize(1000, 520).save((std::filesystem::path(dir) / "torque.svg").string());
  io::SvgPlot friction("Friction coefficient from measured torque (steady windows)", xLabel,
                       "friction coefficient (-)");
  friction.addScatter("estimate", fx, fv).addLine("trend", fx, fv);
  friction.setSize(1000, 420).save((std::filesystem::path(dir) / "friction.svg").string());
  static const std::vector<std::string> order = {
      "UNKNOWN",        "IDLE",        "CIRCULATING",         "IN_SLIPS",
      "TRIPPING_OUT",   "TRIPPING_IN", "ROTATING_OFF_BOTTOM", "SLIDING",
      "ROTARY_DRILLING"};
  io::SvgPlot band(
      "Rig state (0 UNKNOWN, 1 IDLE, 2 CIRCULATING, 3 IN_SLIPS, 4 TRIPPING_OUT, "
      "5 TRIPPING_IN, 6 ROTATING_OFF_BOTTOM, 7 SLIDING, 8 ROTARY_DRILLING)",
      xLabel, "rig state");
  for (std::size_t k = 0; k < order.size(); ++k) {
    std::vector<double> sx, sy;
    for (std::size_t i = 0; i < records.size(); ++i)
      if (records[i].rowError.empty() && records[i].rigState == order[k])
        sx.push_back(xs[i]), sy.push_back(static_cast<double>(k));
    if (!sx.empty()) band.addScatter(order[k], sx, sy);
  }
  band.setYRange(-0.5, 8.5).setSize(1000, 360);
  band.save((std::filesystem::path(dir) / "rig_state.svg").string());
}

}  // namespace annulus::cli

namespace annulus::cli {

void writeFrictionLog(const std::string& dir, const std::vector<ReplayRecord>& records) {
  const std::filesystem::path d(dir);
  std::ofstream out(d / "friction_log.csv");
  if (!out) throw InputError((d / "friction_log.csv").string(), "cannot write");
  out << "row,time_utc,bit_depth_m,operation,hole,friction,friction_sigma,at_bound\n";
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> byOperation;
  for (const ReplayRecord& r : records) {
    if (!r.frictionEstimate || !r.frictionBitDepth_m) continue;
    out << r.row << ',' << isoTime(r.time_unix_ms) << ',' << formatNumber(*r.frictionBitDepth_m)
        << ',' << r.frictionOperation << ',' << r.frictionHole << ','
        << formatNumber(*r.frictionEstimate) << ',' << num(r.frictionSigma) << ','
        << (r.frictionAtBound ? "true" : "false") << '\n';
    auto& [xs, ys] = byOperation[r.frictionOperation + " (" + r.frictionHole + " hole)" +
                                 (r.frictionAtBound ? ", at the bound" : "")];
    xs.push_back(*r.frictionBitDepth_m);
    ys.push_back(*r.frictionEstimate);
  }
  if (!out) throw InputError((d / "friction_log.csv").string(), "write failed");
  io::SvgPlot plot("Friction versus bit depth (the well's calibration, one point per window)",
                   "bit depth (m MD)", "friction coefficient (-)");
  for (auto& [name, xy] : byOperation) plot.addScatter(name, xy.first, xy.second);
  if (byOperation.empty()) plot.addScatter("no estimate", {}, {});
  plot.setSize(1000, 480).save((d / "friction_log.svg").string());
}

}  // namespace annulus::cli
