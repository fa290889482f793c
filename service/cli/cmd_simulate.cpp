// `annulus simulate SCENARIO.yaml --out DIR`: the drill-string dynamics (structure module) over
// the scenario's time, with summary.json, timeseries.csv, contact_profile.csv and SVG plots
// (CONTRACTS.md). With a fluid block the fluid enters as buoyancy and added mass only (stated in
// summary.json solver.fluid_model), until the coupled MPS solver is part of the build.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "annulus/geometry/derived.hpp"
#include "annulus/io/csv.hpp"
#include "annulus/io/svg_plot.hpp"
#include "annulus/scenario/scenario.hpp"
#include "annulus/scenario/scenario_json.hpp"
#include "annulus/structure/modal.hpp"
#include "annulus/structure/solver.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

using namespace annulus::structure;

struct Stats {
  double sum = 0, sumSq = 0, min = 1e300, max = -1e300;
  long long n = 0;
  void add(double v) {
    sum += v;
    sumSq += v * v;
    min = std::min(min, v);
    max = std::max(max, v);
    ++n;
  }
  nlohmann::json json() const {
    if (n == 0) return {{"mean", nullptr}, {"std", nullptr}, {"min", nullptr}, {"max", nullptr}};
    const double mean = sum / n;
    return {{"mean", mean}, {"std", std::sqrt(std::max(sumSq / n - mean * mean, 0.0))}, {"min", min}, {"max", max}};
  }
};

std::vector<double> lowestFrequencies(const StructureModel& m, const Scenario& s, bool wet) {
  ModalOptions o;
  o.modes = s.modal.modes;
  o.includeAddedMass = wet;
  o.supportStiffness_N_m2 = s.modal.supportStiffness_N_m2;
  o.supportAngle_deg = s.modal.supportAngle_deg;
  std::vector<double> f;
  for (const Mode& md : computeModes(m, o)) f.push_back(md.frequency_Hz);
  return f;
}

int run(const Args& args) {
  const std::string path = args.positional(0, "SCENARIO.yaml");
  const std::filesystem::path outDir = args.require("out");
  const Scenario s = loadScenarioFile(path);
  const DerivedQuantities d = derive(s);
  std::filesystem::create_directories(outDir);

  const bool wet = s.fluid.has_value();
  const char* fluidModel = wet ? "added-mass+buoyancy only" : "none (dry)";
  if (wet)
    std::cerr << "annulus simulate: NOTE: the coupled MPS fluid solver is not in this build; the fluid "
                 "enters as buoyancy and added mass only (solver.fluid_model = \"added-mass+buoyancy only\")\n";

  const StructureModel model = StructureModel::fromScenario(s, d);
  StructureSolver solver(model, SolverOptions::fromScenario(s));
  const bool settled = solver.settleStatic();
  const double endTime = s.simulation.endTime_s;
  const double outDt = s.simulation.outputInterval_s > 0 ? s.simulation.outputInterval_s : endTime / 100;
  const double nominalDt = s.simulation.timeStep_s > 0 ? s.simulation.timeStep_s : solver.defaultTimeStep_s();
  const bool explicitPath = s.simulation.integrator == Integrator::ExplicitCentralDifference;
  // Implicit: substeps of at most the nominal step inside each output interval; explicit: the
  // solver sub-cycles at its stable step by itself.
  const long long perOutput = explicitPath ? 1 : std::max<long long>(1, std::llround(std::ceil(outDt / nominalDt - 1e-9)));
  const double h = outDt / static_cast<double>(perOutput);
  const long long outputs = std::llround(std::ceil(endTime / outDt - 1e-9));
  const int mid = model.nodes / 2;
  const double L = model.length_m();

  io::CsvWriter csv((outDir / "timeseries.csv").string(),
                    {"time_s", "top_drive_speed_rad_s", "bit_speed_rad_s", "drive_torque_Nm",
                     "friction_torque_Nm", "bit_torque_Nm", "contact_force_N", "contact_nodes",
                     "mid_x_m", "mid_y_m", "mid_lateral_displacement_m", "deviation_angle_deg",
                     "kinetic_energy_J"});
  std::vector<double> ts, tDrive, tFric, tBit, fContact, orbitX, orbitY;
  Stats sFric, sDrive, sDev, sContact, sLat, sKin;
  double sfed = 0, tree = 0;
  std::vector<double> profileForce(model.nodes, 0.0), profileAngle(model.nodes, 0.0);
  std::vector<int> profileCount(model.nodes, 0);
  long long windowSamples = 0;

  const auto wall0 = std::chrono::steady_clock::now();
  auto lastReport = wall0;
  for (long long k = 1; k <= outputs; ++k) {
    for (long long j = 0; j < perOutput; ++j) solver.advance(h);
    const double t = solver.time_s();
    const double omegaTop = solver.spinRate_rad_s(model.driveNode);
    const double x = solver.positions()(6 * mid + kX), y = solver.positions()(6 * mid + kY);
    const double lat = std::hypot(x, y);
    const double dev = deviationAngle_rad(x, y) * 180.0 / kPi;
    int nContact = 0;
    for (const NodeContact& c : solver.contacts()) nContact += c.inContact ? 1 : 0;
    const double drive = solver.driveTorque_Nm(), fric = solver.frictionTorque_Nm();
    csv.row({t, omegaTop, solver.spinRate_rad_s(model.bitNode()), drive, fric, solver.bitTorque_Nm(),
             solver.totalContactForce_N(), static_cast<double>(nContact), x, y, lat, dev,
             solver.kineticEnergy_J()});
    ts.push_back(t);
    tDrive.push_back(drive);
    tFric.push_back(fric);
    tBit.push_back(solver.bitTorque_Nm());
    fContact.push_back(solver.totalContactForce_N());
    orbitX.push_back(-x * 1e3);  // plotted looking downhole: right = -x
    orbitY.push_back(y * 1e3);
    if (t >= s.simulation.averagingStart_s - 1e-12) {
      sFric.add(fric);
      sDrive.add(drive);
      sDev.add(dev);
      sContact.add(solver.totalContactForce_N());
      sLat.add(lat);
      sKin.add(solver.kineticEnergy_J());
      // SFED and TREE (PHYSICS.md sec. 6): rectangle rule at the output interval.
      sfed += fric * omegaTop * outDt / L;
      tree += drive * omegaTop * outDt;
      for (int i = 0; i < model.nodes; ++i) {
        const NodeContact& c = solver.contacts()[i];
        profileForce[i] += c.normalForce_N;
        if (c.inContact) {
          profileAngle[i] += c.contactAngle_rad * 180.0 / kPi;
          ++profileCount[i];
        }
      }
      ++windowSamples;
    }
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - lastReport).count() > 1.0 || k == outputs) {
      lastReport = now;
      const double elapsed = std::chrono::duration<double>(now - wall0).count();
      const double eta = elapsed / static_cast<double>(k) * static_cast<double>(outputs - k);
      std::fprintf(stderr, "\rsimulate: t = %.3f / %.3f s (%5.1f%%), wall %.1f s, ETA %.1f s   ", t, endTime,
                   100.0 * static_cast<double>(k) / static_cast<double>(outputs), elapsed, eta);
    }
  }
  std::fprintf(stderr, "\n");
  csv.flush();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  {
    io::CsvWriter prof((outDir / "contact_profile.csv").string(),
                       {"node", "position_m", "mean_contact_force_N", "contact_fraction", "mean_contact_angle_deg"});
    for (int i = 0; i < model.nodes; ++i) {
      const double n = static_cast<double>(std::max<long long>(windowSamples, 1));
      prof.row({static_cast<double>(i), solver.nodePosition_m(i)(2) - solver.positions()(6 * i + kZ),
                profileForce[i] / n, profileCount[i] / n,
                profileCount[i] ? profileAngle[i] / profileCount[i] : std::nan("")});
    }
  }

  io::SvgPlot torque("Torques (" + s.name + ")", "time (s)", "torque (N m)");
  torque.addLine("drive", ts, tDrive).addLine("wall friction", ts, tFric).addLine("bit", ts, tBit);
  torque.save((outDir / "torques.svg").string());
  io::SvgPlot orbit("Centroid orbit at mid-string, looking downhole", "right (mm)", "up (mm)");
  std::vector<double> cx, cy;
  for (int i = 0; i <= 120; ++i) {
    const double a = 2 * kPi * i / 120.0;
    cx.push_back(model.contact.clearance_m * 1e3 * std::cos(a));
    cy.push_back(model.contact.clearance_m * 1e3 * std::sin(a));
  }
  orbit.addLine("clearance circle", cx, cy).addLine("centre", orbitX, orbitY).setEqualAspect(true);
  orbit.save((outDir / "orbit.svg").string());
  io::SvgPlot contact("Wall contact force (sum over nodes)", "time (s)", "contact force (N)");
  contact.addLine("total normal force", ts, fContact);
  contact.save((outDir / "contact_force.svg").string());

  Scenario dry = s;
  dry.fluid.reset();
  const DerivedQuantities dDry = derive(dry);
  nlohmann::json freq;
  freq["dry"] = lowestFrequencies(StructureModel::fromScenario(dry, dDry), dry, false);
  freq["wet"] = wet ? nlohmann::json(lowestFrequencies(model, s, true)) : nlohmann::json::array();

  nlohmann::json regime;
  if (d.fluid) {
    const FluidLoading& f = *d.fluid;
    regime = {{"couette_reynolds", f.couetteReynolds},
              {"taylor_number", f.taylorNumber},
              {"axial_reynolds", f.axialReynolds},
              {"sommerfeld_number", nullptr},
              {"taylor_vortices_expected", f.taylorVorticesExpected},
              {"approximations", "fluid as added mass (C_m potential flow) and buoyancy only; no "
                                 "hydrodynamic film forces, no viscous torque"}};
  } else {
    regime = {{"fluid", "none"}, {"approximations", "dry string; Hertz contact and regularised Coulomb friction"}};
  }

  const StepStatistics& st = solver.statistics();
  nlohmann::json summary;
  summary["friction_torque_Nm"] = sFric.json();
  summary["drive_torque_Nm"] = sDrive.json();
  summary["deviation_angle_deg"] = sDev.json();
  summary["contact_force_N"] = sContact.json();
  summary["lateral_displacement_m"] = sLat.json();
  summary["sfed_J_per_m"] = sfed;
  summary["tree_J"] = tree;
  summary["tree_J_per_m"] = tree / L;
  summary["kinetic_energy_J"] = sKin.json();
  summary["natural_frequencies_Hz"] = freq;
  summary["regime"] = regime;
  summary["coupling"] = {{"mode", wet ? "one-way: added mass and buoyancy" : "none"},
                         {"iterations", 0},
                         {"residuals", nlohmann::json::array()}};
  summary["solver"] = {
      {"fluid_model", fluidModel},
      {"integrator", toString(s.simulation.integrator)},
      {"linear_solver", toString(s.simulation.linearSolver)},
      {"rho_infinity", s.simulation.rhoInfinity},
      {"time_step_s", explicitPath ? solver.statistics().minSubstep_s : h},
      {"steps", st.steps},
      {"rejected_steps", st.rejectedSteps},
      {"newton_iterations", st.newtonIterations},
      {"max_newton_iterations_per_step", st.maxNewtonIterations},
      {"min_substep_s", st.minSubstep_s},
      {"particles", 0},
      {"nodes", model.nodes},
      {"wall_time_s", wall},
      {"static_settle_converged", settled},
      {"lateral_damping_rate_1_s", model.lateralDampingRate_1_s},
      {"averaging_window_s", {s.simulation.averagingStart_s, endTime}},
      {"axis_convention", "z downhole from the top drive, y up (gravity -y), x = y cross z (left looking downhole); "
                          "spin positive about +z (clockwise looking downhole)"},
      {"deviation_angle_convention", "from the downward vertical to the line hole centre -> string centre at "
                                     "mid-string, positive to the right looking downhole"},
      {"sfed_tree_definition", "integrals of T_fric * omega_top and T_drive * omega_top over the averaging window"}};
  summary["scenario"] = nlohmann::json::parse(scenarioToJsonText(s));
  std::ofstream((outDir / "summary.json").string()) << summary.dump(2) << "\n";
  std::cout << "wrote " << (outDir / "summary.json").string() << ": friction torque "
            << summary["friction_torque_Nm"]["mean"] << " N m, drive torque " << summary["drive_torque_Nm"]["mean"]
            << " N m, deviation " << summary["deviation_angle_deg"]["mean"] << " deg (fluid model: " << fluidModel
            << ")\n";
  return kExitOk;
}

const Registrar reg({"simulate", "annulus simulate SCENARIO.yaml --out DIR",
                     "Runs the drill-string dynamics (recursive implicit solver by default) and writes "
                     "summary.json, timeseries.csv, contact_profile.csv and SVG plots to DIR. With a "
                     "fluid block: buoyancy and added mass only (no MPS coupling in this build).",
                     {"out"},
                     {},
                     run});

}  // namespace
}  // namespace annulus::cli
