// Structure benchmarks (label slow): recursive implicit vs sparse implicit vs explicit.
//  - BM_StepCost/<path>/<elements>: wall time of one time step, 100 .. 10,000 elements
//    (fit the exponent from the per-step times: t ~ N^p).
//  - BM_DryString/<path>/<dt_us>: the study's 20 m dry string, 200 elements, 600 rpm, simulated
//    ANNULUS_BENCH_SIM_TIME_S seconds (default 3), one iteration; counters give the mean friction
//    and drive torque over the second half, which is how the accuracy of each run is compared.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "annulus/geometry/derived.hpp"
#include "annulus/run/physics_from_scenario.hpp"
#include "annulus/structure/solver.hpp"

namespace {

using namespace annulus;
using namespace annulus::structure;

// The study's benchmark string (models/scenarios/paper-benchmark.yaml) without the fluid block.
constexpr const char* kDryString = R"(
name: bench-dry-string
well:
  hole_diameter_m: 0.076
  inclination_deg: 90.0
  formation: {youngs_modulus_Pa: 52.0e9, poisson_ratio: 0.26, density_kg_m3: 2600}
string:
  length_m: 20.0
  outer_diameter_m: 0.071
  inner_diameter_m: 0.061
  material: {youngs_modulus_Pa: 205.0e9, poisson_ratio: 0.29, density_kg_m3: 7850}
  elements: 200
operation:
  rotary_speed_rpm: 600
  feed_force_N: 10000
  pump_pressure_Pa: 0.5e6
contact:
  friction_coefficient: 0.3621
  bit_friction_coefficient: 0.3529
boundary:
  top_lateral: centred
  bit_lateral: centred
simulation:
  end_time_s: 3.0
  output_interval_s: 0.01
)";

Scenario dryString(int elements) {
  Scenario s = loadScenarioText(kDryString, "bench");
  s.string.elements = elements;
  s.operation.rotarySpeed_rpm = 600;
  return s;
}

enum PathId { kRecursive = 0, kSparse = 1, kExplicit = 2 };
const char* kPathNames[] = {"recursive_implicit", "sparse_implicit", "explicit"};

SolverOptions optionsFor(const Scenario& s, int path) {
  SolverOptions o = solverOptionsFromScenario(s);
  o.integrator =
      path == kExplicit ? Integrator::ExplicitCentralDifference : Integrator::GeneralizedAlpha;
  o.linearSolver = path == kSparse ? LinearSolverPath::Sparse : LinearSolverPath::Recursive;
  return o;
}

void BM_StepCost(benchmark::State& state) {
  const int path = static_cast<int>(state.range(0));
  const int elements = static_cast<int>(state.range(1));
  const Scenario s = dryString(elements);
  StructureSolver solver(structureModelFromScenario(s, derive(s)), optionsFor(s, path));
  solver.settleStatic();
  // Implicit: a fixed 1e-4 s step; explicit: its own stable step, 20 substeps per call.
  const double h = path == kExplicit ? 20 * solver.stableExplicitTimeStep_s() : 1e-4;
  for (int k = 0; k < 5; ++k) solver.advance(h);  // spinning up, in contact
  const long long steps0 = solver.statistics().steps;
  for (auto _ : state) solver.advance(h);
  const double steps = static_cast<double>(solver.statistics().steps - steps0);
  state.counters["steps_per_iteration"] = steps / static_cast<double>(state.iterations());
  state.counters["time_per_step_s"] =
      benchmark::Counter(steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(kPathNames[path]);
}

void stepCostArgs(benchmark::internal::Benchmark* b) {
  for (int path : {kRecursive, kSparse, kExplicit})
    for (int n : {100, 300, 1000, 3000, 10000}) b->Args({path, n});
}
BENCHMARK(BM_StepCost)->Apply(stepCostArgs)->Unit(benchmark::kMicrosecond)->MinTime(0.2);

void BM_DryString(benchmark::State& state) {
  const int path = static_cast<int>(state.range(0));
  const double dt = static_cast<double>(state.range(1)) * 1e-6;  // implicit step; 0 = default
  const char* env = std::getenv("ANNULUS_BENCH_SIM_TIME_S");
  const double endTime = env ? std::atof(env) : 3.0;
  const Scenario s = dryString(200);
  for (auto _ : state) {
    StructureSolver solver(structureModelFromScenario(s, derive(s)), optionsFor(s, path));
    solver.settleStatic();
    const double out = 1e-3;  // sampling interval of the averaged outputs
    const double h = path == kExplicit ? out : (dt > 0 ? dt : solver.defaultTimeStep_s());
    const int sub =
        path == kExplicit ? 1 : std::max(1, static_cast<int>(std::ceil(out / h - 1e-9)));
    double fric = 0, drive = 0, bitSpeed = 0;
    long long n = 0;
    while (solver.time_s() < endTime - 1e-9) {
      for (int k = 0; k < sub; ++k) solver.advance(out / sub);
      if (solver.time_s() >= 0.5 * endTime) {
        fric += solver.frictionTorque_Nm();
        drive += solver.driveTorque_Nm();
        bitSpeed += solver.spinRate_rad_s(solver.model().bitNode());
        ++n;
      }
    }
    state.counters["mean_friction_torque_Nm"] = fric / n;
    state.counters["mean_drive_torque_Nm"] = drive / n;
    state.counters["mean_bit_speed_rad_s"] = bitSpeed / n;
    state.counters["steps"] = static_cast<double>(solver.statistics().steps);
    state.counters["step_s"] = solver.statistics().minSubstep_s;
    state.counters["impact_step_reductions"] =
        static_cast<double>(solver.statistics().impactRejections);
    state.counters["simulated_s"] = endTime;
  }
  state.SetLabel(kPathNames[path]);
}
// dt in microseconds for the implicit paths (0: the solver's default, ten steps per wall-contact
// period); the explicit path always uses its stable step.
BENCHMARK(BM_DryString)
    ->Args({kExplicit, 0})
    ->Args({kRecursive, 0})
    ->Args({kRecursive, 250})
    ->Args({kRecursive, 1000})
    ->Args({kSparse, 250})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
