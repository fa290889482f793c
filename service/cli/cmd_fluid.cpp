// `annulus fluid-case NAME [--out DIR] [--spacing M] [--vtu-interval S]`: runs one MPS
// verification case (hydrostatic, poiseuille, power-law, couette, bearing, dam-break), prints the
// computed figure beside its closed form as JSON and, with --out, writes VTU frames and a
// wall-load CSV into DIR.
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "annulus/core/error.hpp"
#include "annulus/fluid/cases.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

double parsePositive(const std::string& flag, const std::string& text) {
  const double v = parseNumber("--" + flag, text);
  if (!(v > 0.0)) throw InputError("--" + flag, "must be a positive number, got '" + text + "'");
  return v;
}

int run(const Args& args) {
  const std::string name = args.positional(0, "NAME");
  fluid::CaseOutput out;
  if (auto dir = args.value("out")) out.directory = *dir;
  if (auto v = args.value("vtu-interval")) out.vtuInterval_s = parsePositive("vtu-interval", *v);
  std::optional<double> spacing;
  if (auto v = args.value("spacing")) spacing = parsePositive("spacing", *v);
  nlohmann::json j = {{"case", name}};
  if (name == "hydrostatic") {
    fluid::HydrostaticCase c;
    if (spacing) c.spacing_m = *spacing;
    const auto r = fluid::runHydrostaticTank(c, out);
    j.update({{"bottom_pressure_Pa", r.bottomPressure_Pa}, {"rho_g_H_Pa", r.nominalPressure_Pa},
              {"relative_error", r.relativeError}, {"noise_relative", r.noiseRelative}, {"steps", r.steps}});
  } else if (name == "poiseuille" || name == "power-law") {
    fluid::PoiseuilleCase c;
    if (name == "power-law") {
      c.rheology = fluid::Rheology::powerLaw(0.8, 0.7, 5.0);
      c.pressureGradient_Pa_m = 484.0;
      c.spacing_m = 0.000625;
    }
    if (spacing) c.spacing_m = *spacing;
    const auto r = fluid::runPlanePoiseuille(c, out);
    j.update({{"l2_error", r.l2Error}, {"max_velocity_m_s", r.maxVelocity_m_s},
              {"expected_max_velocity_m_s", r.expectedMaxVelocity_m_s}, {"steps", r.steps}});
  } else if (name == "couette" || name == "bearing") {
    fluid::CouetteCase c;
    if (name == "bearing") {
      c.eccentricityRatio = 0.5;
      c.spacing_m = 0.0003125;
    }
    if (spacing) c.spacing_m = *spacing;
    const auto r = fluid::runCouette(c, out);
    j.update({{"torque_per_length_Nm_m", r.torquePerLength_Nm_m}, {"expected_torque_per_length_Nm_m", r.expectedTorquePerLength_Nm_m},
              {"torque_relative_error", r.torqueRelativeError}, {"force_per_length_N_m", r.forcePerLength_N_m},
              {"expected_force_per_length_N_m", r.expectedForcePerLength_N_m}, {"attitude_angle_deg", r.attitudeAngle_deg},
              {"reynolds", r.reynolds}, {"steps", r.steps}});
  } else if (name == "dam-break") {
    fluid::DamBreakCase c;
    if (spacing) c.spacing_m = *spacing;
    const auto r = fluid::runDamBreak(c, out);
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : r.points) pts.push_back({{"T", p.T}, {"Z_computed", p.computedZ}, {"Z_measured", p.measuredZ}});
    j.update({{"points", pts}, {"max_relative_error", r.maxRelativeError}, {"mean_offset_a", r.meanOffset},
              {"fitted_release_delay_T", r.timeShiftT}, {"max_relative_error_after_delay", r.maxRelativeErrorShifted},
              {"steps", r.steps}});
  } else {
    throw InputError("NAME", "unknown case '" + name + "' (hydrostatic, poiseuille, power-law, couette, bearing, dam-break)");
  }
  std::cout << j.dump(2) << '\n';
  return kExitOk;
}

const Registrar reg({"fluid-case", "annulus fluid-case NAME [--out DIR] [--spacing M] [--vtu-interval S]",
                     "Runs an MPS verification case (hydrostatic, poiseuille, power-law, couette, bearing, dam-break); "
                     "prints the result beside its closed form, writes VTU and wall-load CSV with --out.",
                     {"out", "spacing", "vtu-interval"},
                     {},
                     run});

}  // namespace
}  // namespace annulus::cli
