#pragma once
// What the run loop keeps between output samples: the window statistics, the plotted histories
// and the loop's own counters (RunState), with their checkpoint form.
#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "annulus/coupling/coupled_solver.hpp"
#include "annulus/structure/solver.hpp"

namespace annulus::core {
class BinaryWriter;
class BinaryReader;
}  // namespace annulus::core

namespace annulus::run {

// The figures of one output sample.
struct Sample {
  double t_s = 0, topSpeed_rad_s = 0, bitSpeed_rad_s = 0;
  double midX_m = 0, midY_m = 0, lateral_m = 0, deviation_deg = 0;
  int contactNodes = 0;
  double driveTorque_Nm = 0, frictionTorque_Nm = 0, bitTorque_Nm = 0, fluidTorque_Nm = 0;
  Eigen::Vector2d fluidForce_N = Eigen::Vector2d::Zero();
  long long couplingIterations = 0;  // cumulative
  double contactForce_N = 0, kinetic_J = 0, fluidAxialForce_N = 0;
};
Sample takeSample(const structure::StructureSolver& solver, const coupling::CoupledSolver* coupled);

// Mean, standard deviation and range of a sampled quantity.
struct Stats {
  double sum = 0, sumSq = 0, min = 1e300, max = -1e300;
  long long n = 0;
  void add(double v);
  nlohmann::json json() const;
};

// The averaging window: statistics of the samples from simulation.averaging_start_s on, the
// trapezoidal SFED / TREE integrals between them (docs/physics.md sec. 6), the contact profile,
// and the cumulative works at the window's start.
struct WindowStatistics {
  bool started = false;
  structure::EnergyAudit startAudit;
  double startFluidKinetic_J = 0, startFluidDissipated_J = 0, startFluidPump_J = 0;
  Stats friction, drive, deviation, contact, lateral, kinetic, fluid, axial;
  double sfed_J_m = 0, tree_J = 0, fluidWork_J = 0, frictionWork_J = 0;
  double lastFrictionPower_W = 0, lastDrivePower_W = 0, lastFluidPower_W = 0;
  std::vector<double> profileForce_N, profileAngle_deg;
  std::vector<int> profileCount;
  long long samples = 0;
  void add(const Sample& x, const structure::StructureSolver& solver,
           const coupling::CoupledSolver* coupled, double outputInterval_s, double length_m);
};

// The plotted time series.
struct History {
  std::vector<double> t_s, drive_Nm, friction_Nm, bit_Nm, fluid_Nm, contact_N, orbitX_mm, orbitY_mm,
      deviation_deg;
  void add(const Sample& x);
};

struct RunState {
  long long outputsDone = 0;
  long long lastIterations = 0;  // coupling iterations at the last sample
  bool settled = false;
  WindowStatistics window;
  History history;
  std::vector<double> wallAtOutput_s{0.0};  // wall time at the end of each output interval
  std::uint64_t timeseriesBytes = 0;        // timeseries.csv's length after the last row
  long long checkpointsWritten = 0;
  double nextCheckpoint_s = 0;  // simulated time of the next interval checkpoint
  void save(core::BinaryWriter& out) const;
  void load(core::BinaryReader& in);
};

}  // namespace annulus::run
