#include "run/run_state.hpp"

#include <algorithm>
#include <cmath>

#include "annulus/core/binary_io.hpp"
#include "annulus/geometry/derived.hpp"
#include "annulus/structure/contact.hpp"

namespace annulus::run {

using namespace annulus::structure;

Sample takeSample(const StructureSolver& solver, const coupling::CoupledSolver* coupled) {
  const StructureModel& model = solver.model();
  const int mid = model.nodes / 2;
  Sample x;
  x.t_s = solver.time_s();
  x.topSpeed_rad_s = solver.spinRate_rad_s(model.driveNode);
  x.bitSpeed_rad_s = solver.spinRate_rad_s(model.bitNode());
  x.midX_m = solver.positions()(6 * mid + kX);
  x.midY_m = solver.positions()(6 * mid + kY);
  x.lateral_m = std::hypot(x.midX_m, x.midY_m);
  x.deviation_deg = deviationAngle_rad(x.midX_m, x.midY_m) * 180.0 / kPi;
  for (const NodeContact& c : solver.contacts()) x.contactNodes += c.inContact ? 1 : 0;
  x.driveTorque_Nm = solver.driveTorque_Nm();
  x.frictionTorque_Nm = solver.frictionTorque_Nm();
  x.bitTorque_Nm = solver.bitTorque_Nm();
  x.contactForce_N = solver.totalContactForce_N();
  x.kinetic_J = solver.kineticEnergy_J();
  if (coupled) {
    x.fluidTorque_Nm = coupled->fluidTorque_Nm();
    x.fluidForce_N = coupled->fluidForce_N();
    x.couplingIterations = coupled->statistics().iterations;
    x.fluidAxialForce_N = coupled->fluidAxialForce_N();
  }
  return x;
}

void Stats::add(double v) {
  sum += v;
  sumSq += v * v;
  min = std::min(min, v);
  max = std::max(max, v);
  ++n;
}

nlohmann::json Stats::json() const {
  if (n == 0) return {{"mean", nullptr}, {"std", nullptr}, {"min", nullptr}, {"max", nullptr}};
  const double m = sum / n;
  return {{"mean", m},
          {"std", std::sqrt(std::max(sumSq / n - m * m, 0.0))},
          {"min", min},
          {"max", max}};
}

void WindowStatistics::add(const Sample& x, const StructureSolver& solver,
                           const coupling::CoupledSolver* coupled, double outDt, double length_m) {
  if (!started) {
    startAudit = solver.energyAudit();
    if (coupled) {
      startFluidKinetic_J = coupled->statistics().fluidKinetic_J;
      startFluidDissipated_J = coupled->statistics().fluidDissipated_J;
      startFluidPump_J = coupled->statistics().fluidPumpWork_J;
    }
    started = true;
  }
  friction.add(x.frictionTorque_Nm);
  drive.add(x.driveTorque_Nm);
  deviation.add(x.deviation_deg);
  contact.add(x.contactForce_N);
  lateral.add(x.lateral_m);
  kinetic.add(x.kinetic_J);
  fluid.add(x.fluidTorque_Nm);
  axial.add(x.fluidAxialForce_N);
  // SFED and TREE (docs/physics.md sec. 6): trapezoids between the window's output samples (the
  // first sample opens the window: a rectangle per sample would count one interval too many).
  const double pf = x.frictionTorque_Nm * x.topSpeed_rad_s,
               pd = x.driveTorque_Nm * x.topSpeed_rad_s;
  const double pl = x.fluidTorque_Nm * x.topSpeed_rad_s;
  if (samples > 0) {
    sfed_J_m += 0.5 * (lastFrictionPower_W + pf) * outDt / length_m;
    tree_J += 0.5 * (lastDrivePower_W + pd) * outDt;
    frictionWork_J += 0.5 * (lastFrictionPower_W + pf) * outDt;
    fluidWork_J += 0.5 * (lastFluidPower_W + pl) * outDt;
  }
  lastFrictionPower_W = pf;
  lastDrivePower_W = pd;
  lastFluidPower_W = pl;
  const int nodes = solver.model().nodes;
  if (profileForce_N.empty()) {
    profileForce_N.assign(static_cast<std::size_t>(nodes), 0.0);
    profileAngle_deg.assign(static_cast<std::size_t>(nodes), 0.0);
    profileCount.assign(static_cast<std::size_t>(nodes), 0);
  }
  for (int i = 0; i < nodes; ++i) {
    const NodeContact& c = solver.contacts()[i];
    profileForce_N[i] += c.normalForce_N;
    if (c.inContact) {
      profileAngle_deg[i] += c.contactAngle_rad * 180.0 / kPi;
      ++profileCount[i];
    }
  }
  ++samples;
}

void History::add(const Sample& x) {
  t_s.push_back(x.t_s);
  drive_Nm.push_back(x.driveTorque_Nm);
  friction_Nm.push_back(x.frictionTorque_Nm);
  bit_Nm.push_back(x.bitTorque_Nm);
  fluid_Nm.push_back(x.fluidTorque_Nm);
  contact_N.push_back(x.contactForce_N);
  orbitX_mm.push_back(-x.midX_m * 1e3);  // plotted looking downhole: right = -x
  orbitY_mm.push_back(x.midY_m * 1e3);
  deviation_deg.push_back(x.deviation_deg);
}

namespace {

template <class Io, class W>
void fieldsOf(Io& io, W& w) {
  io.pod(w.started);
  io.pod(w.startAudit);
  io.pod(w.startFluidKinetic_J);
  io.pod(w.startFluidDissipated_J);
  io.pod(w.startFluidPump_J);
  for (auto* s : {&w.friction, &w.drive, &w.deviation, &w.contact, &w.lateral, &w.kinetic, &w.fluid,
                  &w.axial})
    io.pod(*s);
  io.pod(w.sfed_J_m);
  io.pod(w.tree_J);
  io.pod(w.fluidWork_J);
  io.pod(w.frictionWork_J);
  io.pod(w.lastFrictionPower_W);
  io.pod(w.lastDrivePower_W);
  io.pod(w.lastFluidPower_W);
  io.vec(w.profileForce_N);
  io.vec(w.profileAngle_deg);
  io.vec(w.profileCount);
  io.pod(w.samples);
}

template <class Io, class H>
void seriesOf(Io& io, H& h) {
  for (auto* v : {&h.t_s, &h.drive_Nm, &h.friction_Nm, &h.bit_Nm, &h.fluid_Nm, &h.contact_N,
                  &h.orbitX_mm, &h.orbitY_mm, &h.deviation_deg})
    io.vec(*v);
}

template <class Io, class R>
void stateOf(Io& io, R& r) {
  io.pod(r.outputsDone);
  io.pod(r.lastIterations);
  io.pod(r.settled);
  fieldsOf(io, r.window);
  seriesOf(io, r.history);
  io.vec(r.wallAtOutput_s);
  io.pod(r.timeseriesBytes);
  io.pod(r.checkpointsWritten);
  io.pod(r.nextCheckpoint_s);
}

}  // namespace

void RunState::save(core::BinaryWriter& out) const { stateOf(out, *this); }
void RunState::load(core::BinaryReader& in) { stateOf(in, *this); }

}  // namespace annulus::run
