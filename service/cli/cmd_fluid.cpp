// `annulus fluid-case NAME [--out DIR] [--spacing M] [--vtu-interval S]`: runs one MPS
// verification case (hydrostatic, poiseuille, power-law, couette, bearing, dam-break), prints the
// computed figure beside its closed form as JSON and, with --out, writes VTU frames and a
// wall-load CSV into DIR.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "annulus/core/error.hpp"
#include "annulus/fluid/cases.hpp"
#include "annulus/fluid/segment_check.hpp"
#include "annulus/geometry/derived.hpp"
#include "annulus/scenario/fluid_parameters.hpp"
#include "annulus/units/units.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

double parsePositive(const std::string& flag, const std::string& text) {
  const double v = parseNumber("--" + flag, text);
  if (!(v > 0.0)) throw InputError("--" + flag, "must be a positive number, got '" + text + "'");
  return v;
}

// The flags every case reads.
struct CaseFlags {
  const Args& args;
  std::string name;
  fluid::CaseOutput out;
  std::optional<double> spacing;
};

nlohmann::json hydrostatic(const CaseFlags& f) {
  fluid::HydrostaticCase c;
  if (f.spacing) c.spacing_m = *f.spacing;
  const auto r = fluid::runHydrostaticTank(c, f.out);
  return {{"bottom_pressure_Pa", r.bottomPressure_Pa},
          {"rho_g_H_Pa", r.nominalPressure_Pa},
          {"relative_error", r.relativeError},
          {"noise_relative", r.noiseRelative},
          {"steps", r.steps}};
}

nlohmann::json poiseuille(const CaseFlags& f) {
  fluid::PoiseuilleCase c;
  if (f.name == "power-law") {
    c.rheology = fluid::Rheology::powerLaw(0.8, 0.7, 5.0);
    c.pressureGradient_Pa_m = 484.0;
    c.spacing_m = 0.000625;
  }
  if (f.spacing) c.spacing_m = *f.spacing;
  const auto r = fluid::runPlanePoiseuille(c, f.out);
  return {{"l2_error", r.l2Error},
          {"max_velocity_m_s", r.maxVelocity_m_s},
          {"expected_max_velocity_m_s", r.expectedMaxVelocity_m_s},
          {"steps", r.steps}};
}

nlohmann::json couette(const CaseFlags& f) {
  fluid::CouetteCase c;
  if (f.name == "bearing") {
    c.eccentricityRatio = 0.5;
    c.spacing_m = 0.0003125;
  }
  if (f.spacing) c.spacing_m = *f.spacing;
  const auto r = fluid::runCouette(c, f.out);
  return {{"torque_per_length_Nm_m", r.torquePerLength_Nm_m},
          {"expected_torque_per_length_Nm_m", r.expectedTorquePerLength_Nm_m},
          {"torque_relative_error", r.torqueRelativeError},
          {"force_per_length_N_m", r.forcePerLength_N_m},
          {"expected_force_per_length_N_m", r.expectedForcePerLength_N_m},
          {"attitude_angle_deg", r.attitudeAngle_deg},
          {"reynolds", r.reynolds},
          {"steps", r.steps}};
}

nlohmann::json damBreak(const CaseFlags& f) {
  fluid::DamBreakCase c;
  if (f.spacing) c.spacing_m = *f.spacing;
  const auto r = fluid::runDamBreak(c, f.out);
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : r.points)
    pts.push_back({{"T", p.T}, {"Z_computed", p.computedZ}, {"Z_measured", p.measuredZ}});
  return {{"points", pts},
          {"max_relative_error", r.maxRelativeError},
          {"mean_offset_a", r.meanOffset},
          {"fitted_release_delay_T", r.timeShiftT},
          {"max_relative_error_after_delay", r.maxRelativeErrorShifted},
          {"steps", r.steps}};
}

// The segment check's case: a small viscous annulus by default; with --scenario, the scenario's
// annulus, fluid, spin and flow; then the flags.
fluid::SegmentCheckCase segmentCase(const CaseFlags& f) {
  const Args& args = f.args;
  fluid::SegmentCheckCase c;
  if (auto path = args.value("scenario")) {
    const Scenario s = loadScenarioFile(*path);
    if (!s.fluid) throw InputError("--scenario", "'" + *path + "' has no fluid block");
    const DerivedQuantities d = derive(s);
    c.innerRadius_m = d.section.outerRadius_m;
    c.outerRadius_m = d.section.holeRadius_m;
    c.spacing_m = s.fluid->particleSpacing_m;
    c.density_kg_m3 = s.fluid->density_kg_m3;
    c.rheology = rheologyFromSpec(s.fluid->rheology, s.fluid->density_kg_m3);
    c.omega_rad_s = d.omega_rad_s;
    c.axialFlowRate_m3_s = -d.fluid->flowRate_m3_s;  // up the annulus, as the coupled strips
    c.axialLength_m = 2.0 * (c.outerRadius_m - c.innerRadius_m);  // one Taylor cell pair
    c.endTime_s = 0.02;
    c.averageFrom_s = 0.015;
  }
  if (f.spacing) c.spacing_m = *f.spacing;
  c.axialLength_m = std::max(c.axialLength_m, 8.0 * c.spacing_m);
  if (auto v = args.number("eccentricity", 0.0, 0.95)) c.eccentricityRatio = *v;
  if (auto v = args.number("rpm", 0.0, 1e5))
    c.omega_rad_s = units::toSI(*v, "rpm", units::Quantity::RotarySpeed, "--rpm");
  if (auto v = args.number("kinematic-viscosity", 1e-8, 1.0))
    c.rheology = fluid::Rheology::newtonian(*v * c.density_kg_m3);
  if (auto v = args.number("end-time", 1e-6, 100.0)) {
    c.averageFrom_s = 0.75 * *v;
    c.endTime_s = *v;
  }
  if (auto v = args.number("average-from", 0.0, c.endTime_s)) c.averageFrom_s = *v;
  if (auto v = args.number("axial-length", 1e-5, 1.0)) c.axialLength_m = *v;
  if (auto v = args.number("perturbation", 0.0, 0.1)) c.perturbation = *v;
  if (auto v = args.number("seed", 0.0, 4294967295.0)) c.seed = static_cast<unsigned>(*v);
  return c;
}

nlohmann::json segmentSide(const fluid::SegmentCheckSide& s) {
  return {{"torque_Nm_m", s.torque_Nm_m},
          {"force_x_N_m", s.forceX_N_m},
          {"force_y_N_m", s.forceY_N_m},
          {"force_N_m", s.force_N_m},
          {"attitude_angle_deg", s.attitudeAngle_deg},
          {"axial_pressure_gradient_Pa_m", s.axialPressureGradient_Pa_m},
          {"axial_velocity_fluctuation_over_wall_speed", s.axialFluctuation},
          {"particles", s.particles},
          {"fluid_particles", s.fluidParticles},
          {"steps", s.steps},
          {"wall_time_s", s.wall_s}};
}

// A 2.5-D strip beside a 3-D periodic segment (annulus/fluid/segment_check.hpp).
nlohmann::json segment3d(const CaseFlags& f) {
  fluid::SegmentCheckCase c = segmentCase(f);
  const auto start = std::chrono::steady_clock::now();
  c.progress = [&](int side, double t, double end) {
    const double el =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "segment-3d: %s t = %.4g / %.4g s, wall %.1f s\n",
                 side == 0 ? "strip" : "3-D segment", t, end, el);
  };
  std::string csv;
  if (!f.out.directory.empty()) {
    std::filesystem::create_directories(f.out.directory);
    csv = f.out.directory + "/segment_check.csv";
  }
  const auto r = fluid::runSegmentCheck(c, csv);
  return {{"inner_radius_m", c.innerRadius_m},
          {"outer_radius_m", c.outerRadius_m},
          {"spacing_m", c.spacing_m},
          {"axial_length_m", c.axialLength_m},
          {"eccentricity_ratio", c.eccentricityRatio},
          {"omega_rad_s", c.omega_rad_s},
          {"axial_flow_rate_m3_s", c.axialFlowRate_m3_s},
          {"end_time_s", c.endTime_s},
          {"averaging_from_s", c.averageFrom_s},
          {"strip_2_5d", segmentSide(r.strip)},
          {"segment_3d", segmentSide(r.segment)},
          {"laminar_couette_torque_Nm_m", r.expectedTorque_Nm_m},
          {"couette_reynolds", r.couetteReynolds},
          {"taylor_number", r.taylorNumber},
          {"taylor_vortices_expected", r.taylorNumber > 1700.0},
          {"torque_difference_segment_vs_strip", r.torqueDifference},
          {"force_difference_segment_vs_strip", r.forceDifference}};
}

int run(const Args& args) {
  CaseFlags f{args, args.positional(0, "NAME"), {}, {}};
  if (auto dir = args.value("out")) f.out.directory = *dir;
  if (auto v = args.value("vtu-interval")) f.out.vtuInterval_s = parsePositive("vtu-interval", *v);
  if (auto v = args.value("spacing")) f.spacing = parsePositive("spacing", *v);
  static const std::map<std::string, nlohmann::json (*)(const CaseFlags&)> cases = {
      {"hydrostatic", hydrostatic}, {"poiseuille", poiseuille}, {"power-law", poiseuille},
      {"couette", couette},         {"bearing", couette},       {"dam-break", damBreak},
      {"segment-3d", segment3d}};
  const auto it = cases.find(f.name);
  if (it == cases.end())
    throw InputError(
        "NAME",
        "unknown case '" + f.name +
            "' (hydrostatic, poiseuille, power-law, couette, bearing, dam-break, segment-3d)");
  nlohmann::json j = {{"case", f.name}};
  j.update(it->second(f));
  std::cout << j.dump(2) << '\n';
  return kExitOk;
}

const Registrar reg({"fluid-case",
                     "annulus fluid-case NAME [--out DIR] [--spacing M] [--vtu-interval S] "
                     "[segment-3d: --scenario FILE --eccentricity E --rpm N --kinematic-viscosity "
                     "M2_S --end-time S --average-from S "
                     "--axial-length M --perturbation F --seed N]",
                     "Runs an MPS verification case (hydrostatic, poiseuille, power-law, couette, "
                     "bearing, dam-break); "
                     "prints the result beside its closed form, writes VTU and wall-load CSV with "
                     "--out. segment-3d runs "
                     "a 2.5-D strip and a 3-D periodic segment of the same annulus side by side "
                     "(what the strips miss).",
                     {"out", "spacing", "vtu-interval", "scenario", "eccentricity", "rpm",
                      "kinematic-viscosity", "end-time", "average-from", "axial-length",
                      "perturbation", "seed"},
                     {},
                     run});

}  // namespace
}  // namespace annulus::cli
