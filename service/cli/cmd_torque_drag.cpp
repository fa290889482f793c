// `annulus torque-drag WELL.yaml [--json] [--out DIR]`: whole-well soft-string torque & drag
// (docs/torque-drag.md): the operations' hookload and surface torque, per-station profiles,
// buckled intervals; with --broomstick, hookload and torque against bit depth per friction
// coefficient, measured points laid over them. A thin adapter over annulus/well.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "annulus/advisory/advisor.hpp"
#include "annulus/io/csv.hpp"
#include "annulus/io/svg_plot.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/units/units.hpp"
#include "annulus/well/broomstick.hpp"
#include "annulus/well/friction_calibration.hpp"
#include "annulus/well/section.hpp"
#include "annulus/well/torque_drag.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

using namespace annulus::well;
namespace fs = std::filesystem;
using units::Quantity;

double kN(double n) { return units::fromSI(n, "kN", Quantity::Force); }
double kNm(double nm) { return units::fromSI(nm, "kN.m", Quantity::Torque); }
double degrees(double rad) { return units::fromSI(rad, "dega", Quantity::PlaneAngle); }

TorqueDragOptions optionsFrom(const Args& args) {
  TorqueDragOptions o;
  if (auto s = args.number("step", 0.01, 100.0)) o.maxStep_m = *s;
  return o;
}

nlohmann::json operationJson(const OperationResult& r) {
  nlohmann::json buckled = nlohmann::json::array();
  for (const BuckledInterval& b : r.buckled)
    buckled.push_back(
        {{"top_md_m", b.topMd_m}, {"bottom_md_m", b.bottomMd_m}, {"state", toString(b.worst)}});
  return {{"hookload_N", r.hookload_N},
          {"surface_torque_Nm", r.surfaceTorque_Nm},
          {"buckled_intervals", buckled}};
}

// Stations at least profileStep_m apart (the bit always kept), for the JSON profiles.
nlohmann::json profileJson(const OperationResult& r, double profileStep_m) {
  nlohmann::json rows = nlohmann::json::array();
  double next_m = -1.0;
  for (std::size_t i = 0; i < r.stations.size(); ++i) {
    const StationResult& s = r.stations[i];
    if (s.md_m < next_m && i + 1 < r.stations.size()) continue;
    next_m = s.md_m + profileStep_m - 1e-9;
    rows.push_back({{"md_m", s.md_m},
                    {"tension_N", s.tension_N},
                    {"torque_Nm", s.torque_Nm},
                    {"side_force_N_per_m", s.sideForce_N_m},
                    {"buckling", toString(s.buckling)}});
  }
  return rows;
}

nlohmann::json reportJson(const Well& w, const TorqueDragReport& rep, const TorqueDragOptions& o,
                          double profileStep_m) {
  nlohmann::json j;
  j["well"] = w.name;
  j["bit_depth_m"] = rep.bitDepth_m;
  j["max_step_m"] = o.maxStep_m;
  j["profile_step_m"] = profileStep_m;
  nlohmann::json ops = nlohmann::json::object(), prof = nlohmann::json::object();
  for (const OperationResult& r : rep.operations) {
    ops[toString(r.kind)] = operationJson(r);
    prof[toString(r.kind)] = profileJson(r, profileStep_m);
  }
  j["operations"] = ops;
  j["profiles"] = prof;
  j["section"] = {{"intervals", nlohmann::json::array()},
                  {"note", "no surrogate model is given: the whole string is soft-string"}};
  j["applied_defaults"] = w.appliedDefaults;
  return j;
}

// The surrogate's section (--model): rotating off bottom and drilling take their torque from it
// where the well matches the model's geometry at the bit.
nlohmann::json applySection(const Well& w, const std::string& modelPath, TorqueDragReport& rep,
                            const TorqueDragOptions& o) {
  const auto advisor = Advisor::fromFile(modelPath);
  const OperatingPoint conditions = sectionConditions(*advisor);
  nlohmann::json intervals = nlohmann::json::array();
  std::string note;
  for (OperationResult& r : rep.operations) {
    if (r.kind != OperationKind::RotatingOffBottom && r.kind != OperationKind::Drilling) continue;
    const WellTorque t = torqueWithSection(w, *advisor, r.kind, conditions, o);
    note = t.section.note;
    r = t.operation;
    if (!t.section.fromSurrogate) continue;
    const SectionTorque& s = t.section;
    intervals.push_back(
        {{"operation", toString(r.kind)},
         {"top_md_m", s.interval.topMd_m},
         {"bottom_md_m", s.interval.bottomMd_m},
         {"model", s.modelName},
         {"model_version", s.modelVersion},
         {"friction_torque_Nm",
          {{"mean", s.frictionTorque_Nm.mean}, {"std", s.frictionTorque_Nm.std}}},
         {"contact_force_N", {{"mean", s.contactForce_N.mean}, {"std", s.contactForce_N.std}}},
         {"soft_string_torque_Nm", t.softStringTorque_Nm},
         {"bit_torque_Nm", t.bitTorque_Nm},
         {"surface_torque_Nm", t.surfaceTorque_Nm},
         {"surface_torque_sigma_Nm", t.surfaceTorqueSigma_Nm}});
  }
  return {{"intervals", intervals}, {"note", note}, {"model_path", modelPath}};
}

void writeProfilesCsv(const fs::path& file, const Trajectory& path, const TorqueDragReport& rep) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  out << "operation,md_m,tvd_m,north_m,east_m,inclination_deg,azimuth_deg,dogleg_deg_30m,"
         "tension_N,torque_Nm,side_force_N_per_m,buckling,sinusoidal_limit_N,helical_limit_N\n";
  out.precision(10);
  for (const OperationResult& r : rep.operations)
    for (const StationResult& s : r.stations) {
      const PathPoint p = path.at(s.md_m);
      out << toString(r.kind) << ',' << s.md_m << ',' << p.position_m[2] << ',' << p.position_m[0]
          << ',' << p.position_m[1] << ',' << degrees(p.inclination_rad) << ','
          << degrees(p.azimuth_rad) << ','
          << units::fromSI(p.doglegSeverity_rad_m, "dega/30m", Quantity::DoglegSeverity) << ','
          << s.tension_N << ',' << s.torque_Nm << ',' << s.sideForce_N_m << ','
          << toString(s.buckling) << ',' << s.sinusoidalLimit_N << ',' << s.helicalLimit_N << '\n';
    }
}

void plotProfiles(const fs::path& dir, const Well& w, const TorqueDragReport& rep) {
  io::SvgPlot tension("Effective tension (" + w.name + ")", "measured depth (m)", "tension (kN)");
  io::SvgPlot torque("Torque (" + w.name + ")", "measured depth (m)", "torque (kN.m)");
  io::SvgPlot side("Side force (" + w.name + ")", "measured depth (m)", "side force (N/m)");
  for (const OperationResult& r : rep.operations) {
    std::vector<double> md, t, q, n;
    // At most about 1,000 points a line (the CSV keeps every station).
    const std::size_t stride = std::max<std::size_t>(1, r.stations.size() / 1000);
    for (std::size_t i = 0; i < r.stations.size(); ++i) {
      if (i % stride != 0 && i + 1 != r.stations.size()) continue;
      const StationResult& s = r.stations[i];
      md.push_back(s.md_m);
      t.push_back(kN(s.tension_N));
      q.push_back(kNm(s.torque_Nm));
      n.push_back(s.sideForce_N_m);
    }
    tension.addLine(toString(r.kind), md, t);
    if (r.surfaceTorque_Nm != 0.0) torque.addLine(toString(r.kind), md, q);
    side.addLine(toString(r.kind), md, n);
  }
  tension.setSize(900, 560).save((dir / "tension.svg").string());
  torque.setSize(900, 560).save((dir / "torque.svg").string());
  side.setSize(900, 560).save((dir / "side-force.svg").string());
}

void plotPath(const fs::path& dir, const Well& w, const Trajectory& path) {
  std::vector<double> vs, tvd, north, east;
  const double az = path.verticalSectionAzimuth_rad();
  const double end = std::min(path.endMd_m(), w.holeBottom_m());
  const int n = std::max(2, static_cast<int>(end / 5.0));
  for (int i = 0; i <= n; ++i) {
    const PathPoint p = path.at(end * i / n);
    vs.push_back(p.position_m[0] * std::cos(az) + p.position_m[1] * std::sin(az));
    tvd.push_back(-p.position_m[2]);
    north.push_back(p.position_m[0]);
    east.push_back(p.position_m[1]);
  }
  std::vector<double> sx, sy, sn, se;
  for (const Vec3& q : path.stationPositions_m()) {
    sx.push_back(q[0] * std::cos(az) + q[1] * std::sin(az));
    sy.push_back(-q[2]);
    sn.push_back(q[0]);
    se.push_back(q[1]);
  }
  io::SvgPlot vsec("Vertical section (" + w.name + ", azimuth " +
                       formatNumber(std::round(degrees(az) * 10) / 10) + " deg)",
                   "vertical section (m)", "-TVD (m)");
  vsec.addLine("well path", vs, tvd).addScatter("survey stations", sx, sy).setEqualAspect(true);
  vsec.setSize(800, 800).save((dir / "vertical-section.svg").string());
  io::SvgPlot plan("Plan view (" + w.name + ")", "east (m)", "north (m)");
  plan.addLine("well path", east, north).addScatter("survey stations", se, sn).setEqualAspect(true);
  plan.setSize(800, 800).save((dir / "plan-view.svg").string());
}

void printReport(const Well& w, const TorqueDragReport& rep, const TorqueDragOptions& o) {
  std::printf("torque & drag of '%s', bit at %.1f m MD (soft-string, step <= %g m)\n",
              w.name.c_str(), rep.bitDepth_m, o.maxStep_m);
  std::printf("%-22s %14s %18s  %s\n", "operation", "hookload (kN)", "surface torque (kN.m)",
              "buckled intervals");
  for (const OperationResult& r : rep.operations) {
    std::string b;
    for (const BuckledInterval& iv : r.buckled) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s%s %.0f-%.0f m", b.empty() ? "" : ", ", toString(iv.worst),
                    iv.topMd_m, iv.bottomMd_m);
      b += buf;
    }
    std::printf("%-22s %14.2f %18.3f  %s\n", toString(r.kind), kN(r.hookload_N),
                kNm(r.surfaceTorque_Nm), b.empty() ? "none" : b.c_str());
  }
}

int runReport(const Args& args, const Well& w) {
  const TorqueDragOptions o = optionsFrom(args);
  const double profileStep_m = args.number("profile-step", 0.0, 10000.0).value_or(10.0);
  TorqueDragReport rep = analyse(w, o);
  nlohmann::json section;
  if (auto m = args.value("model")) section = applySection(w, *m, rep, o);
  nlohmann::json j = reportJson(w, rep, o, profileStep_m);
  if (!section.is_null()) j["section"] = section;
  if (auto out = args.value("out")) {
    const fs::path dir = *out;
    fs::create_directories(dir);
    const Trajectory path(w.survey);
    std::ofstream((dir / "torque-drag.json").string()) << j.dump(2) << "\n";
    writeProfilesCsv(dir / "profiles.csv", path, rep);
    plotProfiles(dir, w, rep);
    plotPath(dir, w, path);
    std::cerr << "torque-drag: wrote " << dir.string()
              << "/{torque-drag.json, profiles.csv, tension.svg, torque.svg, side-force.svg, "
                 "vertical-section.svg, plan-view.svg}\n";
  }
  if (args.has("json"))
    std::cout << j.dump(2) << "\n";
  else
    printReport(w, rep, o);
  return kExitOk;
}

std::vector<double> parseFrictions(const Args& args) {
  const std::string text = args.value("friction").value_or("0.1,0.2,0.3,0.4");
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const double mu = parseNumber("--friction", item);
    if (!(mu >= 0.0 && mu <= 2.0))
      throw InputError("--friction",
                       "value " + formatNumber(mu) + " is out of range; allowed [0, 2]");
    out.push_back(mu);
  }
  if (out.empty() || out.size() > 20)
    throw InputError("--friction", "'" + text + "': give 1 to 20 comma-separated coefficients");
  return out;
}

std::vector<double> parseDepths(const Args& args, const Well& w) {
  const double hole_m = std::min(w.holeBottom_m(), w.survey.back().md_m);
  const auto text = args.value("depths");
  if (!text) return depthRange(hole_m / 20.0, hole_m, hole_m / 20.0, "--depths");
  const auto a = text->find(':'), b = text->find(':', a == std::string::npos ? a : a + 1);
  if (a == std::string::npos || b == std::string::npos)
    throw InputError("--depths", "'" + *text + "' is not FROM:TO:STEP (m)");
  const double from = parseNumber("--depths", text->substr(0, a));
  const double to = parseNumber("--depths", text->substr(a + 1, b - a - 1));
  const double step = parseNumber("--depths", text->substr(b + 1));
  const std::vector<double> d = depthRange(from, to, step, "--depths");
  if (!(d.front() > 0.0) || to > hole_m + 1e-6)
    throw InputError("--depths", "'" + *text + "': depths must lie in (0, " + formatNumber(hole_m) +
                                     "] m (the hole)");
  return d;
}

void plotBroomstick(const fs::path& dir, const Well& w, const std::vector<double>& mus,
                    const std::vector<BroomstickPoint>& pts,
                    const std::vector<MeasuredPoint>& measured) {
  io::SvgPlot hook("Broomstick: hookload (" + w.name + ")", "bit depth (m)", "hookload (kN)");
  io::SvgPlot torque("Broomstick: rotating torque (" + w.name + ")", "bit depth (m)",
                     "surface torque (kN.m)");
  for (double mu : mus) {
    std::vector<double> d, pu, so, rot, tq;
    for (const BroomstickPoint& p : pts) {
      if (p.friction != mu) continue;
      d.push_back(p.bitDepth_m);
      pu.push_back(kN(p.pickUpHookload_N));
      so.push_back(kN(p.slackOffHookload_N));
      rot.push_back(kN(p.rotatingHookload_N));
      tq.push_back(kNm(p.rotatingTorque_Nm));
    }
    const std::string m = "mu " + formatNumber(mu);
    hook.addLine("pick-up " + m, d, pu).addLine("slack-off " + m, d, so);
    torque.addLine("rotating " + m, d, tq);
    if (mu == mus.front()) hook.addLine("rotating (free weight)", d, rot);
  }
  auto scatter = [&](io::SvgPlot& plot, const char* name, auto member, auto scale) {
    std::vector<double> d, v;
    for (const MeasuredPoint& m : measured)
      if ((m.*member).has_value()) d.push_back(m.bitDepth_m), v.push_back(scale(*(m.*member)));
    if (!d.empty()) plot.addScatter(name, d, v);
  };
  scatter(hook, "measured pick-up", &MeasuredPoint::pickUpHookload_N, kN);
  scatter(hook, "measured slack-off", &MeasuredPoint::slackOffHookload_N, kN);
  scatter(hook, "measured rotating", &MeasuredPoint::rotatingHookload_N, kN);
  scatter(torque, "measured rotating torque", &MeasuredPoint::rotatingTorque_Nm, kNm);
  hook.setSize(900, 600).save((dir / "broomstick-hookload.svg").string());
  torque.setSize(900, 600).save((dir / "broomstick-torque.svg").string());
}

int runBroomstick(const Args& args, const Well& w) {
  const std::vector<double> mus = parseFrictions(args);
  const std::vector<double> depths = parseDepths(args, w);
  std::vector<MeasuredPoint> measured;
  if (auto m = args.value("measured")) measured = loadMeasuredCsv(*m);
  const std::vector<BroomstickPoint> pts = broomstick(w, mus, depths, optionsFrom(args));
  nlohmann::json rows = nlohmann::json::array();
  for (const BroomstickPoint& p : pts)
    rows.push_back({{"bit_depth_m", p.bitDepth_m},
                    {"friction_coefficient", p.friction},
                    {"pick_up_hookload_N", p.pickUpHookload_N},
                    {"slack_off_hookload_N", p.slackOffHookload_N},
                    {"rotating_hookload_N", p.rotatingHookload_N},
                    {"rotating_torque_Nm", p.rotatingTorque_Nm}});
  const nlohmann::json j = {{"well", w.name},
                            {"friction_coefficients", mus},
                            {"points", rows},
                            {"measured_points", measured.size()}};
  if (auto out = args.value("out")) {
    const fs::path dir = *out;
    fs::create_directories(dir);
    io::CsvWriter csv((dir / "broomstick.csv").string(),
                      {"bit_depth_m", "friction_coefficient", "pick_up_hookload_N",
                       "slack_off_hookload_N", "rotating_hookload_N", "rotating_torque_Nm"});
    for (const BroomstickPoint& p : pts)
      csv.row({p.bitDepth_m, p.friction, p.pickUpHookload_N, p.slackOffHookload_N,
               p.rotatingHookload_N, p.rotatingTorque_Nm});
    csv.flush();
    plotBroomstick(dir, w, mus, pts, measured);
    std::cerr << "torque-drag: wrote " << dir.string()
              << "/{broomstick.csv, broomstick-hookload.svg, broomstick-torque.svg}\n";
  }
  if (args.has("json")) {
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("%12s %6s %14s %14s %14s %16s\n", "bit depth m", "mu", "pick-up kN", "slack-off kN",
              "rotating kN", "torque kN.m");
  for (const BroomstickPoint& p : pts)
    std::printf("%12.1f %6.3f %14.2f %14.2f %14.2f %16.3f\n", p.bitDepth_m, p.friction,
                kN(p.pickUpHookload_N), kN(p.slackOffHookload_N), kN(p.rotatingHookload_N),
                kNm(p.rotatingTorque_Nm));
  return kExitOk;
}

nlohmann::json calibrationJson(const FrictionCalibration& c) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"cased_friction", c.cased},
          {"cased_friction_sigma", num(c.casedSigma)},
          {"cased_identifiable", c.casedIdentifiable},
          {"cased_at_bound", c.casedAtBound},
          {"open_friction", c.open},
          {"open_friction_sigma", num(c.openSigma)},
          {"open_identifiable", c.openIdentifiable},
          {"open_at_bound", c.openAtBound},
          {"rms_normalised_residual", c.rmsNormalisedResidual},
          {"residuals", c.residuals},
          {"iterations", c.iterations}};
}

// --calibrate FILE.csv: cased and open-hole friction from all the measurements together, and a
// friction-versus-depth log (each bit depth on its own).
int runCalibration(const Args& args, const Well& w) {
  const std::vector<MeasuredPoint> pts = loadMeasuredCsv(*args.value("calibrate"));
  FrictionCalibrationOptions o;
  o.torqueDrag = optionsFrom(args);
  if (auto s = args.number("hookload-sigma", 1.0, 1e7)) o.hookloadSigma_N = *s;
  if (auto s = args.number("torque-sigma", 0.01, 1e6)) o.torqueSigma_Nm = *s;
  std::vector<SurfaceMeasurement> m;
  for (const MeasuredPoint& p : pts) {
    SurfaceMeasurement s;
    s.bitDepth_m = p.bitDepth_m;
    s.pickUpHookload_N = p.pickUpHookload_N;
    s.slackOffHookload_N = p.slackOffHookload_N;
    s.rotatingTorque_Nm = p.rotatingTorque_Nm;
    m.push_back(s);
  }
  const FrictionCalibration all = calibrateFriction(w, m, o);
  nlohmann::json log = nlohmann::json::array();
  for (const SurfaceMeasurement& one : m) {
    nlohmann::json row = calibrationJson(calibrateFriction(w, {one}, o));
    row["bit_depth_m"] = one.bitDepth_m;
    log.push_back(row);
  }
  const nlohmann::json j = {{"well", w.name},
                            {"hookload_sigma_N", o.hookloadSigma_N},
                            {"torque_sigma_Nm", o.torqueSigma_Nm},
                            {"calibration", calibrationJson(all)},
                            {"friction_log", log}};
  if (auto out = args.value("out")) {
    fs::create_directories(*out);
    std::ofstream((fs::path(*out) / "friction-calibration.json").string()) << j.dump(2) << "\n";
  }
  if (args.has("json")) {
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("friction from %d figures at %zu bit depths (noise %g N, %g N.m):\n", all.residuals,
              m.size(), o.hookloadSigma_N, o.torqueSigma_Nm);
  std::printf("  cased %.4f +- %.4f%s   open hole %.4f +- %.4f%s\n", all.cased, all.casedSigma,
              all.casedIdentifiable ? "" : " (not reached)", all.open, all.openSigma,
              all.openIdentifiable ? "" : " (not reached)");
  return kExitOk;
}

int run(const Args& args) {
  const Well w = loadWellFile(args.positional(0, "WELL.yaml"));
  if (args.has("calibrate") && (args.has("broomstick") || args.has("model")))
    throw InputError("--calibrate", "applies without --broomstick and --model only");
  if (args.has("model") && args.has("broomstick"))
    throw InputError("--model", "applies without --broomstick only");
  for (const char* f : {"friction", "depths", "measured"})
    if (args.has(f) && !args.has("broomstick"))
      throw InputError(std::string("--") + f, "applies only with --broomstick");
  if (args.has("calibrate")) return runCalibration(args, w);
  return args.has("broomstick") ? runBroomstick(args, w) : runReport(args, w);
}

const Registrar reg(
    {"torque-drag",
     "annulus torque-drag WELL.yaml [--json] [--out DIR] [--step M] [--profile-step M] "
     "[--model MODEL.json] "
     "[--broomstick [--friction 0.1,0.2,...] [--depths FROM:TO:STEP] [--measured FILE.csv]] "
     "[--calibrate FILE.csv [--hookload-sigma N] [--torque-sigma N.m]]",
     "Whole-well soft-string torque & drag: hookload and surface torque for pick-up, slack-off, "
     "rotating off bottom, drilling, sliding and tripping with rotation; profiles of tension, "
     "torque, side force and buckling (--out DIR: torque-drag.json, profiles.csv and SVG plots). "
     "--model: where the hole and pipe at the bit match the model's section, rotating and "
     "drilling take that interval's torque from the surrogate (with its sigma). "
     "--broomstick: hookloads and rotating torque against bit depth per friction coefficient "
     "(broomstick.csv, SVG), with measured points (CSV: bit_depth_m, pick_up_hookload_N, "
     "slack_off_hookload_N, rotating_hookload_N, rotating_torque_Nm) laid over. "
     "--calibrate: cased and open-hole friction coefficients (with 1 sigma) from such a CSV, "
     "and per bit depth.",
     {"out", "step", "profile-step", "friction", "depths", "measured", "model", "calibrate",
      "hookload-sigma", "torque-sigma"},
     {"json", "broomstick"},
     run});

}  // namespace
}  // namespace annulus::cli
