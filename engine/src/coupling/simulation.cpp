// The run loop shared by `annulus simulate`, recomputation jobs and calibration.
#include "annulus/coupling/simulation.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "annulus/geometry/derived.hpp"
#include "annulus/io/csv.hpp"
#include "annulus/io/svg_plot.hpp"
#include "annulus/scenario/scenario_json.hpp"
#include "annulus/structure/contact.hpp"
#include "annulus/structure/modal.hpp"
#include "annulus/version.hpp"

namespace annulus {

using namespace annulus::structure;

Scenario applyFidelity(Scenario s, Fidelity f) {
  // Resolution only: physics inputs are never touched. Spacing keeps >= 4 particles across the
  // concentric gap (the fluid module's floor); simulated time is capped so that the cost is bounded.
  const double gap = 0.5 * (s.well.holeDiameter_m - s.string.outerDiameter_m);
  auto set = [&](int maxElements, double spacingFraction, int strips, double maxEnd_s) {
    s.string.elements = std::min(s.string.elements, maxElements);
    if (s.fluid) {
      s.fluid->particleSpacing_m = std::max(s.fluid->particleSpacing_m, gap * spacingFraction);
      s.fluid->strips = std::min(s.fluid->strips, strips);
    }
    if (s.simulation.endTime_s > maxEnd_s) {
      const double frac = s.simulation.averagingStart_s / s.simulation.endTime_s;
      s.simulation.endTime_s = maxEnd_s;
      s.simulation.averagingStart_s = frac * maxEnd_s;
      s.simulation.outputInterval_s = std::min(s.simulation.outputInterval_s, maxEnd_s / 20);
    }
  };
  switch (f) {
    case Fidelity::AsGiven: break;
    // One strip (session 8; two before): the fluid is 98% of a two-way run's cost and each strip
    // costs the same, so a strip fewer halves the run. The error this costs is measured on the
    // 20 m benchmark against two strips (issue 5 note; models/reports/paper-comparison.md).
    case Fidelity::Calibration: set(40, 0.24, 1, 0.4); break;
    case Fidelity::Standard: set(100, 0.18, 5, 1.5); break;
    case Fidelity::Fine: break;
  }
  return s;
}

namespace {

// The structure's energy audit over the averaging window (end minus start of the cumulative works).
nlohmann::json energyBalanceJson(const structure::EnergyAudit& a, const structure::EnergyAudit& b, bool twoWay,
                                 bool preconditioned) {
  const double drive = b.drive_J - a.drive_J;
  const double works = b.works_J() - a.works_J();
  const double dKin = b.kinetic_J - a.kinetic_J, dStrain = b.strain_J - a.strain_J;
  const double residual = dKin + dStrain - works;
  return {{"window_s", b.duration_s - a.duration_s},
          {"drive_work_J", drive},
          {"wall_friction_work_J", b.wallFriction_J - a.wallFriction_J},
          {"wall_normal_work_J", b.wallNormal_J - a.wallNormal_J},
          {"bit_work_J", b.bit_J - a.bit_J},
          {"seal_work_J", b.seal_J - a.seal_J},
          {"damping_work_J", b.damping_J - a.damping_J},
          {"gravity_work_J", b.gravity_J - a.gravity_J},
          {"fluid_work_J", b.externalLoads_J - a.externalLoads_J},
          {"kinetic_energy_change_J", dKin},
          {"strain_energy_change_J", dStrain},
          {"residual_J", residual},
          {"residual_fraction_of_drive_work", drive != 0 ? residual / std::abs(drive) : 0.0},
          {"note", twoWay && preconditioned
                       ? "works done on the string (negative: dissipated); fluid_work_J is the strips' loads "
                         "including the added-mass preconditioner's m_a a, whose work is the added mass's "
                         "share of kinetic_energy_change_J; residual: the time integration's"
                   : twoWay ? "works done on the string (negative: dissipated); fluid_work_J is the strips' loads; "
                              "residual: the time integration's"
                            : "works done on the string (negative: dissipated); residual: the time integration's"}};
}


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
  double mean() const { return n ? sum / n : 0.0; }
  nlohmann::json json() const {
    if (n == 0) return {{"mean", nullptr}, {"std", nullptr}, {"min", nullptr}, {"max", nullptr}};
    const double m = sum / n;
    return {{"mean", m}, {"std", std::sqrt(std::max(sumSq / n - m * m, 0.0))}, {"min", min}, {"max", max}};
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

// Tangential velocity and pressure around the circumference of one strip, in angle bins measured
// like the deviation angle (from the low side, positive to the right looking downhole): the bins'
// sums, 3 x kBins (velocity, pressure, count).
constexpr int kBins = 36;
std::vector<double> stripProfileSums(const fluid::MpsSolver& strip) {
  std::vector<double> sums(3 * kBins, 0.0);
  double* ut = sums.data();
  double* p = ut + kBins;
  double* n = p + kBins;
  const auto& ps = strip.particles();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != fluid::ParticleKind::Fluid) continue;
    const auto& x = ps.position_m[i];
    const double a = std::atan2(-x.x(), -x.y());  // 0 at the bottom, + to the right (-x)
    const double r = std::hypot(x.x(), x.y());
    if (r <= 0) continue;
    // Tangential velocity, positive in the direction of positive spin (+z rotation).
    const double uT = (-x.y() * ps.velocity_m_s[i].x() + x.x() * ps.velocity_m_s[i].y()) / r;
    int b = static_cast<int>(std::floor((a + kPi) / (2 * kPi) * kBins));
    b = std::clamp(b, 0, kBins - 1);
    ut[b] += uT;
    p[b] += ps.pressure_Pa[i];
    n[b] += 1;
  }
  return sums;
}

void writeStripProfile(const std::vector<double>& sums, const std::filesystem::path& dir, const std::string& tag) {
  std::vector<double> ang(kBins);
  const double* ut = sums.data();
  const double* p = ut + kBins;
  const double* n = p + kBins;
  std::vector<double> xs, us, pres;
  io::CsvWriter csv((dir / ("strip_profile_" + tag + ".csv")).string(),
                    {"angle_deg", "tangential_velocity_m_s", "pressure_Pa", "particles"});
  for (int b = 0; b < kBins; ++b) {
    ang[b] = (-180.0 + (b + 0.5) * 360.0 / kBins);
    if (n[b] == 0) continue;
    xs.push_back(ang[b]);
    us.push_back(ut[b] / n[b]);
    pres.push_back(p[b] / n[b]);
    csv.row({ang[b], us.back(), pres.back(), n[b]});
  }
  csv.flush();
  io::SvgPlot vel("Annular tangential velocity around the circumference (strip " + tag + ")",
                  "angle from low side, + right looking downhole (deg)", "velocity (m/s)");
  vel.addLine("mean tangential velocity", xs, us);
  vel.save((dir / ("strip_velocity_" + tag + ".svg")).string());
  io::SvgPlot pr("Annular pressure around the circumference (strip " + tag + ")",
                 "angle from low side, + right looking downhole (deg)", "pressure (Pa, zero mean)");
  pr.addLine("mean pressure", xs, pres);
  pr.save((dir / ("strip_pressure_" + tag + ".svg")).string());
}

}  // namespace

// A two-way run's cost per simulated second grows while the string spins up (the fluid steps
// shrink with the wall speed): at the calibration preset 0.29 s per simulated ms over the last
// 0.1 s against 0.065 over the first 0.04 s, and the mean rate since the start promised a third
// of the time left at 20 % (session 14).
double progressEta_s(const std::vector<double>& wallAtOutput_s, long long outputs) {
  const long long done = static_cast<long long>(wallAtOutput_s.size()) - 1;
  if (done < 1 || outputs <= done) return 0.0;
  const long long recent = std::max(1LL, done / 4);
  const double span = wallAtOutput_s.back() - wallAtOutput_s[static_cast<std::size_t>(done - recent)];
  return std::max(0.0, span / static_cast<double>(recent) * static_cast<double>(outputs - done));
}

std::string runSimulation(const Scenario& s, const SimulationOptions& o) {
  namespace fs = std::filesystem;
  const DerivedQuantities d = derive(s);
#ifdef _OPENMP
  if (o.threads > 0) omp_set_num_threads(o.threads);  // this thread's parallel regions only
#endif
  const bool wet = s.fluid.has_value();
  const bool twoWay = wet && o.coupling == FluidCoupling::TwoWay;
  // Several ranks (couplingOptions.comm): each steps its share of the strips and solves the whole
  // structure; rank 0 alone writes the files and reports progress, except the VTU snapshots,
  // which each strip's owner writes.
  const std::shared_ptr<coupling::StripComm> comm =
      o.couplingOptions.comm ? o.couplingOptions.comm : std::make_shared<coupling::StripComm>();
  const bool root = comm->rank() == 0, parallel = comm->size() > 1;
  const bool files = !o.outDir.empty() && root;
  const fs::path outDir = o.outDir;
  if (files) fs::create_directories(outDir);

  std::unique_ptr<coupling::CoupledSolver> coupled;
  std::unique_ptr<StructureSolver> dryOrAddedMass;
  StructureSolver* solver = nullptr;
  if (twoWay) {
    coupling::CouplingOptions co = o.couplingOptions;
    if (!co.cancelled) co.cancelled = o.cancelled;
    co.comm = comm;
    coupled = std::make_unique<coupling::CoupledSolver>(s, d, SolverOptions::fromScenario(s), co);
    solver = &coupled->structure();
  } else {
    dryOrAddedMass = std::make_unique<StructureSolver>(StructureModel::fromScenario(s, d),
                                                       SolverOptions::fromScenario(s));
    solver = dryOrAddedMass.get();
  }
  const StructureModel& model = solver->model();
  // Two-way: the strips' walls follow the settled pipe (CoupledSolver::settleStatic).
  const bool settled = twoWay ? coupled->settleStatic() : solver->settleStatic();
  solver->resetEnergyAudit();
  structure::EnergyAudit windowStartAudit;
  double windowStartFluidKinetic_J = 0.0, windowStartFluidDissipated_J = 0.0, windowStartFluidPump_J = 0.0;
  bool windowStarted = false;
  const double endTime = s.simulation.endTime_s;
  const double outDt = s.simulation.outputInterval_s > 0 ? s.simulation.outputInterval_s : endTime / 100;
  const double nominalDt = twoWay ? coupled->couplingStep_s()
                           : s.simulation.timeStep_s > 0 ? s.simulation.timeStep_s
                                                         : solver->defaultTimeStep_s();
  const bool explicitPath = s.simulation.integrator == Integrator::ExplicitCentralDifference;
  const long long perOutput =
      (explicitPath || twoWay) ? 1 : std::max<long long>(1, std::llround(std::ceil(outDt / nominalDt - 1e-9)));
  const double h = outDt / static_cast<double>(perOutput);
  const long long outputs = std::llround(std::ceil(endTime / outDt - 1e-9));
  const int mid = model.nodes / 2;
  const double L = model.length_m();

  std::unique_ptr<io::CsvWriter> csv;
  if (files)
    csv = std::make_unique<io::CsvWriter>(
        (outDir / "timeseries.csv").string(),
        std::vector<std::string>{"time_s", "top_drive_speed_rad_s", "bit_speed_rad_s", "drive_torque_Nm",
                                 "friction_torque_Nm", "bit_torque_Nm", "fluid_torque_Nm", "contact_force_N",
                                 "contact_nodes", "mid_x_m", "mid_y_m", "mid_lateral_displacement_m",
                                 "deviation_angle_deg", "kinetic_energy_J", "fluid_force_x_N", "fluid_force_y_N",
                                 "coupling_iterations", "drive_work_J", "wall_friction_work_J", "wall_normal_work_J",
                                 "bit_work_J", "fluid_work_J"});
  std::vector<double> ts, tDrive, tFric, tBit, tFluid, fContact, orbitX, orbitY, devs;
  Stats sFric, sDrive, sDev, sContact, sLat, sKin, sFluid, sAxial;
  double sfed = 0, tree = 0, fluidWork_J = 0, frictionWork_J = 0;
  // Window integrals by the trapezoidal rule between output samples (the window's first sample
  // opens it: a rectangle per sample would count one interval more than the window holds).
  double lastFricPower_W = 0, lastDrivePower_W = 0, lastFluidPower_W = 0;
  std::vector<double> profileForce(model.nodes, 0.0), profileAngle(model.nodes, 0.0);
  std::vector<int> profileCount(model.nodes, 0);
  long long windowSamples = 0;
  long long lastIterations = 0;

  const auto wall0 = std::chrono::steady_clock::now();
  auto lastReport = wall0;
  // Wall time at the end of each output interval (index 0: the start), for the ETA below.
  std::vector<double> wallAtOutput{0.0};
  wallAtOutput.reserve(static_cast<std::size_t>(outputs) + 1);
  for (long long k = 1; k <= outputs; ++k) {
    for (long long j = 0; j < perOutput; ++j) {
      // (two-way on several ranks: the coupled solver polls it, agreed over the ranks)
      if (o.cancelled && !(twoWay && parallel) && o.cancelled()) throw std::runtime_error("cancelled");
      if (twoWay)
        coupled->advance(h);
      else
        solver->advance(h);
    }
    const double t = solver->time_s();
    const double omegaTop = solver->spinRate_rad_s(model.driveNode);
    const double x = solver->positions()(6 * mid + kX), y = solver->positions()(6 * mid + kY);
    const double lat = std::hypot(x, y);
    const double dev = deviationAngle_rad(x, y) * 180.0 / kPi;
    int nContact = 0;
    for (const NodeContact& c : solver->contacts()) nContact += c.inContact ? 1 : 0;
    const double drive = solver->driveTorque_Nm(), fric = solver->frictionTorque_Nm();
    const double fluidTq = twoWay ? coupled->fluidTorque_Nm() : 0.0;
    const Eigen::Vector2d ff = twoWay ? coupled->fluidForce_N() : Eigen::Vector2d::Zero();
    const long long iters = twoWay ? coupled->statistics().iterations : 0;
    if (csv) {
      // Works done on the string since the start (energy audit): where the kinetic energy comes from.
      const structure::EnergyAudit& ea = solver->energyAudit();
      csv->row({t, omegaTop, solver->spinRate_rad_s(model.bitNode()), drive, fric, solver->bitTorque_Nm(), fluidTq,
                solver->totalContactForce_N(), static_cast<double>(nContact), x, y, lat, dev,
                solver->kineticEnergy_J(), ff.x(), ff.y(), static_cast<double>(iters - lastIterations), ea.drive_J,
                ea.wallFriction_J, ea.wallNormal_J, ea.bit_J, ea.externalLoads_J});
    }
    lastIterations = iters;
    ts.push_back(t);
    tDrive.push_back(drive);
    tFric.push_back(fric);
    tBit.push_back(solver->bitTorque_Nm());
    tFluid.push_back(fluidTq);
    fContact.push_back(solver->totalContactForce_N());
    orbitX.push_back(-x * 1e3);  // plotted looking downhole: right = -x
    orbitY.push_back(y * 1e3);
    devs.push_back(dev);
    if (t >= s.simulation.averagingStart_s - 1e-12) {
      if (!windowStarted) {
        windowStartAudit = solver->energyAudit();
        if (twoWay) {
          windowStartFluidKinetic_J = coupled->statistics().fluidKinetic_J;
          windowStartFluidDissipated_J = coupled->statistics().fluidDissipated_J;
          windowStartFluidPump_J = coupled->statistics().fluidPumpWork_J;
        }
        windowStarted = true;
      }
      sFric.add(fric);
      sDrive.add(drive);
      sDev.add(dev);
      sContact.add(solver->totalContactForce_N());
      sLat.add(lat);
      sKin.add(solver->kineticEnergy_J());
      sFluid.add(fluidTq);
      sAxial.add(twoWay ? coupled->fluidAxialForce_N() : 0.0);
      // SFED and TREE (PHYSICS.md sec. 6): trapezoids between the window's output samples.
      const double pf = fric * omegaTop, pd = drive * omegaTop, pl = fluidTq * omegaTop;
      if (windowSamples > 0) {
        sfed += 0.5 * (lastFricPower_W + pf) * outDt / L;
        tree += 0.5 * (lastDrivePower_W + pd) * outDt;
        frictionWork_J += 0.5 * (lastFricPower_W + pf) * outDt;
        fluidWork_J += 0.5 * (lastFluidPower_W + pl) * outDt;
      }
      lastFricPower_W = pf;
      lastDrivePower_W = pd;
      lastFluidPower_W = pl;
      for (int i = 0; i < model.nodes; ++i) {
        const NodeContact& c = solver->contacts()[i];
        profileForce[i] += c.normalForce_N;
        if (c.inContact) {
          profileAngle[i] += c.contactAngle_rad * 180.0 / kPi;
          ++profileCount[i];
        }
      }
      ++windowSamples;
    }
    if (!o.outDir.empty() && o.vtk && twoWay)
      for (int kk = 0; kk < coupled->map().strips(); ++kk) {
        if (!coupled->ownsStrip(kk)) continue;  // its owner writes it (rank 0 made the folder)
        char name[64];
        std::snprintf(name, sizeof name, "strip%02d_%06lld.vtu", kk, k);
        coupled->strip(kk).writeVtu((outDir / name).string());
      }
    const auto now = std::chrono::steady_clock::now();
    wallAtOutput.push_back(std::chrono::duration<double>(now - wall0).count());
    if (root && (std::chrono::duration<double>(now - lastReport).count() > 1.0 || k == outputs)) {
      lastReport = now;
      const double elapsed = wallAtOutput.back();
      const double frac = static_cast<double>(k) / static_cast<double>(outputs);
      const double eta = progressEta_s(wallAtOutput, outputs);
      if (o.progressToStderr) {
        std::fprintf(stderr, "\rsimulate: t = %.4f / %.3f s (%5.1f%%), wall %.1f s, ETA %.1f s", t, endTime,
                     100.0 * frac, elapsed, eta);
        // Where a two-way run's time goes: coupling steps and their iterations, step cuts, the
        // strips' fluid steps (a stall shows as one of these running away).
        if (twoWay) {
          const coupling::CouplingStatistics& cs = coupled->statistics();
          std::fprintf(stderr, "; coupling %lld steps, %.2f it/step, %lld cuts, min step %.2g s; fluid %lld steps, %.0f%% of wall",
                       cs.steps, cs.steps ? static_cast<double>(cs.iterations) / static_cast<double>(cs.steps) : 0.0,
                       cs.stepCuts, cs.minCouplingStep_s, cs.fluidSteps,
                       elapsed > 0.0 ? 100.0 * cs.fluidTime_s / elapsed : 0.0);
        }
        std::fprintf(stderr, "   ");
      }
      if (o.progress) {
        nlohmann::json partial = {{"time_s", t},
                                  {"friction_torque_Nm", fric},
                                  {"drive_torque_Nm", drive},
                                  {"deviation_angle_deg", dev},
                                  {"contact_force_N", solver->totalContactForce_N()}};
        o.progress(frac, elapsed, eta, partial.dump());
      }
    }
  }
  if (o.progressToStderr && root) std::fprintf(stderr, "\n");
  if (csv) csv->flush();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  // The mid strip's profile: its owner's bins, summed over the ranks (the others add -0.0).
  std::vector<double> midProfile;
  if (twoWay && !o.outDir.empty()) {
    const int midStrip = coupled->map().strips() / 2;
    midProfile = coupled->ownsStrip(midStrip) ? stripProfileSums(coupled->strip(midStrip))
                                              : std::vector<double>(3 * kBins, -0.0);
    comm->allreduceSum(midProfile.data(), static_cast<int>(midProfile.size()));
  }

  if (files) {
    io::CsvWriter prof((outDir / "contact_profile.csv").string(),
                       {"node", "position_m", "mean_contact_force_N", "contact_fraction", "mean_contact_angle_deg"});
    for (int i = 0; i < model.nodes; ++i) {
      const double n = static_cast<double>(std::max<long long>(windowSamples, 1));
      prof.row({static_cast<double>(i), solver->nodePosition_m(i)(2) - solver->positions()(6 * i + kZ),
                profileForce[i] / n, profileCount[i] / n,
                profileCount[i] ? profileAngle[i] / profileCount[i] : std::nan("")});
    }
    io::SvgPlot torque("Torques (" + s.name + ")", "time (s)", "torque (N m)");
    torque.addLine("drive", ts, tDrive).addLine("wall friction", ts, tFric).addLine("bit", ts, tBit);
    if (twoWay) torque.addLine("fluid (viscous)", ts, tFluid);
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
    io::SvgPlot devPlot("Deviation angle at mid-string (+ right looking downhole)", "time (s)", "angle (deg)");
    devPlot.addLine("deviation angle", ts, devs);
    devPlot.save((outDir / "deviation_angle.svg").string());
    if (twoWay) writeStripProfile(midProfile, outDir, "mid");
  }

  Scenario dry = s;
  dry.fluid.reset();
  const DerivedQuantities dDry = derive(dry);
  nlohmann::json freq;
  freq["dry"] = lowestFrequencies(StructureModel::fromScenario(dry, dDry), dry, false);
  freq["wet"] = wet ? nlohmann::json(lowestFrequencies(StructureModel::fromScenario(s, d), s, true))
                    : nlohmann::json::array();

  nlohmann::json regime;
  if (d.fluid) {
    const FluidLoading& f = *d.fluid;
    std::vector<std::string> notes;
    if (f.taylorVorticesExpected)
      notes.push_back("Ta > 1700: Taylor vortices expected; a laminar 2-D strip is outside its validity");
    else
      notes.push_back("Ta <= 1700: laminar Couette flow; 2-D strips valid");
    if (twoWay) {
      notes.push_back("2.5-D MPS strips (axial flow as a field); buoyancy analytic in the structure; "
                      "strips carry no gravity");
      notes.push_back("fluid pipe centre held >= 2 particle spacings off the wall: the film under a "
                      "contact is not resolved (contact is the structure's)");
    } else {
      notes.push_back("fluid as potential-flow added mass (C_m) and buoyancy only: no film forces, no "
                      "viscous torque");
    }
    int clamped = 0;
    if (twoWay)
      for (const auto& r : coupled->strips()) clamped += r.offsetClamped ? 1 : 0;
    regime = {{"couette_reynolds", f.couetteReynolds},
              {"taylor_number", f.taylorNumber},
              {"axial_reynolds", f.axialReynolds},
              {"sommerfeld_number", sommerfeldNumber(s, d)},
              {"taylor_vortices_expected", f.taylorVorticesExpected},
              {"strips_with_clamped_offset", clamped},
              {"approximations", notes}};
  } else {
    regime = {{"fluid", "none"},
              {"approximations", {"dry string; Hertz contact and regularised Coulomb friction"}}};
  }

  const StepStatistics& st = solver->statistics();
  nlohmann::json summary;
  summary["friction_torque_Nm"] = sFric.json();
  summary["drive_torque_Nm"] = sDrive.json();
  summary["deviation_angle_deg"] = sDev.json();
  summary["contact_force_N"] = sContact.json();
  summary["lateral_displacement_m"] = sLat.json();
  summary["fluid_torque_Nm"] = sFluid.json();
  // Axial viscous drag of the annular flow on the whole string, along +z (downhole): < 0.
  summary["fluid_axial_force_N"] = sAxial.json();
  summary["sfed_J_per_m"] = sfed;
  summary["tree_J"] = tree;
  summary["tree_J_per_m"] = tree / L;
  summary["kinetic_energy_J"] = sKin.json();
  summary["natural_frequencies_Hz"] = freq;
  if (windowStarted) {
    summary["energy_balance"] = energyBalanceJson(windowStartAudit, solver->energyAudit(), twoWay,
                                                  twoWay && coupled->options().addedMassPreconditioner);
    if (twoWay && coupled->options().fluidEnergyAudit) {
      // The fluid's side of the string's work on it (MPS strips, over their tributary lengths).
      const coupling::CouplingStatistics& cs = coupled->statistics();
      const double dKin = cs.fluidKinetic_J - windowStartFluidKinetic_J;
      const double dissipated = cs.fluidDissipated_J - windowStartFluidDissipated_J;
      const double pump = cs.fluidPumpWork_J - windowStartFluidPump_J;
      const double fromString = -summary["energy_balance"]["fluid_work_J"].get<double>();
      summary["energy_balance"]["fluid_side"] = {
          {"work_from_string_J", fromString},
          {"pump_work_J", pump},
          {"fluid_kinetic_energy_change_J", dKin},
          {"viscous_dissipation_J", dissipated},
          {"residual_J", fromString + pump - dKin - dissipated},
          {"note", "from the particle velocities and their gradients: work from the string + pump work = dKE + "
                   "viscous dissipation + residual; the residual is the MPS's own numerical dissipation "
                   "(projection, shifting, guards) or gain, and the gradients' error at the strips' resolution"}};
    }
  }
  summary["regime"] = regime;
  if (twoWay) {
    const coupling::CouplingStatistics& cs = coupled->statistics();
    nlohmann::json stripInfo = nlohmann::json::array();
    for (const auto& r : coupled->strips())
      stripInfo.push_back({{"z_m", r.z_m}, {"particles", r.particles}, {"eccentricity", r.eccentricity},
                           {"offset_clamped", r.offsetClamped}});
    const bool aitken = coupled->options().accelerator == coupling::CouplingOptions::Accelerator::Aitken;
    std::string mode = aitken ? "two-way, Aitken-relaxed interface iterations" : "two-way, interface quasi-Newton (IQN-ILS) iterations";
    if (coupled->options().addedMassPreconditioner) mode += ", added-mass preconditioned";
    summary["coupling"] = {{"mode", mode},
                           {"coupling_step_s", coupled->couplingStep_s()},
                           {"tolerance", coupled->options().tolerance},
                           {"steps", cs.steps},
                           {"iterations", cs.iterations},
                           {"mean_iterations_per_step", cs.steps ? double(cs.iterations) / cs.steps : 0.0},
                           {"max_iterations_in_step", cs.maxIterationsInStep},
                           {"max_final_residual", cs.maxFinalResidual},
                           {"unconverged_steps", cs.unconvergedSteps},
                           {"step_cuts", cs.stepCuts},
                           {"min_coupling_step_s", cs.minCouplingStep_s},
                           {"fluid_wall_time_s", cs.fluidTime_s},
                           {"structure_wall_time_s", cs.structureTime_s},
                           {"fluid_steps", cs.fluidSteps},
                           {"ppe", {{"solves_by_reused_factor", cs.ppeFactorReuses},
                                    {"mean_cg_iterations_by_reused_factor",
                                     cs.ppeFactorReuses ? double(cs.ppeFactorReuseIterations) / cs.ppeFactorReuses : 0.0},
                                    {"other_solves", cs.ppeOtherSolves},
                                    {"reused_factor_wall_time_s", cs.ppeFactorReuseTime_s},
                                    {"other_wall_time_s", cs.ppeOtherTime_s}}},
                           {"strips", stripInfo},
                           {"energy_window_J", {{"wall_friction", frictionWork_J}, {"fluid_viscous", fluidWork_J}}}};
  } else {
    summary["coupling"] = {{"mode", wet ? "one-way: added mass and buoyancy" : "none"},
                           {"iterations", 0},
                           {"residuals", nlohmann::json::array()}};
  }
  summary["solver"] = {
      {"version", kVersion},
      {"git_commit", gitCommit()},
      {"fluid_model", twoWay ? "two-way MPS strips" : wet ? "added-mass+buoyancy only" : "none (dry)"},
      {"integrator", toString(s.simulation.integrator)},
      {"linear_solver", toString(s.simulation.linearSolver)},
      {"rho_infinity", s.simulation.rhoInfinity},
      {"time_step_s", explicitPath ? solver->statistics().minSubstep_s : h},
      {"steps", st.steps},
      {"rejected_steps", st.rejectedSteps},
      {"impact_step_reductions", st.impactRejections},
      {"newton_iterations", st.newtonIterations},
      {"max_newton_iterations_per_step", st.maxNewtonIterations},
      {"min_substep_s", st.minSubstep_s},
      {"particles", twoWay ? coupled->particles() : 0},
      {"nodes", model.nodes},
      {"mpi_ranks", comm->size()},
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
  summary["scenario_hash"] = scenarioHash(s);
  const std::string text = summary.dump(2);
  if (files) std::ofstream((outDir / "summary.json").string()) << text << "\n";
  return text;
}

}  // namespace annulus
