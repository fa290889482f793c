// MPS fluid throughput: particle-steps per second and the PPE share, 2-D channel of 10k / 100k /
// 1M particles and a 3-D periodic annular segment of ~100k, at 1 and 2 threads; the PPE's factor
// reuse against a factorisation every step.
// Run: build/ci/tests/bench_fluid --benchmark_filter=... (label slow; CI does not run it).
#include <benchmark/benchmark.h>

#include <cmath>

#include "annulus/fluid/mps_solver.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace annulus::fluid;

namespace {
void setThreads(int n) {
#ifdef _OPENMP
  omp_set_num_threads(n);
#else
  (void)n;
#endif
}

MpsSolver channel2d(long particles, PpeFactorisation factorisation = PpeFactorisation::Auto,
                    int factorReuse = -1) {
  // 100 fluid rows + 8 wall rows; the length sets the count.
  const double l = 1.0e-4;
  const int rows = 100;
  const double length = std::max(16.0, std::round(double(particles) / (rows + 8))) * l;
  FluidProperties f;
  f.rheology = Rheology::newtonian(1.0e-3);
  f.bodyAcceleration_m_s2 = Vec3(1.0, 0, 0);
  MpsOptions o;
  o.ppeFactorisation = factorisation;
  if (factorReuse >= 0) o.ppeFactorReuseIterations = factorReuse;
  return MpsSolver(makeChannel(rows * l, length, l), f, o);
}

MpsSolver annulus3d(long particles) {
  const double l = 5.0e-4;
  AnnulusSpec s{0.0355, 0.038, l};
  s.axialLength_m = 4.0 * l;
  const std::size_t perSlice = makeAnnulus3d(s).particles.size() / 4;
  s.axialLength_m = std::max(4.0, std::round(double(particles) / double(perSlice))) * l;
  FluidProperties f;
  f.rheology = Rheology::newtonian(1.0e-3);
  f.axialFlowRate_m3_s = 50.0 / 60000.0;
  MpsSolver solver(makeAnnulus3d(s), f, MpsOptions{});
  solver.setWallMotion(0, Vec3::Zero(), Vec3::Zero(), 20.0);
  return solver;
}

void run(benchmark::State& state, MpsSolver solver, int threads) {
  setThreads(threads);
  // The stable step at every step: the body force accelerates the flow, and a step held at its
  // value at rest broke the Courant limit (a 2k particle channel diverged at step 69 of 1 ms).
  solver.step(solver.stableTimeStep_s());  // first step: allocation and the first CHOLMOD analysis
  double ppe = 0.0, total = 0.0, iterations = 0.0;
  long steps = 0;
  for (auto _ : state) {
    const StepReport r = solver.step(solver.stableTimeStep_s());
    ppe += r.ppeTime_s;
    total += r.stepTime_s;
    iterations += r.ppeIterations;
    ++steps;
  }
  const double n = static_cast<double>(solver.particles().size());
  state.counters["particles"] = n;
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(n * steps, benchmark::Counter::kIsRate);
  state.counters["ppe_share"] = total > 0.0 ? ppe / total : 0.0;
  state.counters["ppe_iterations"] = steps ? iterations / steps : 0.0;
}

void Channel2d(benchmark::State& state) {
  run(state, channel2d(state.range(0)), static_cast<int>(state.range(1)));
}
void Annulus3d(benchmark::State& state) {
  run(state, annulus3d(state.range(0)), static_cast<int>(state.range(1)));
}
// CHOLMOD's factor kind on one thread (range 1: 0 simplicial, 1 supernodal): the data behind
// PressureSolver's switch to supernodal (ppe.cpp, kSupernodalSwitchSerialised).
void Channel2dFactor(benchmark::State& state) {
  const long n = state.range(0);
  state.SetLabel(state.range(1) ? "supernodal" : "simplicial");
  state.counters["supernodal"] = static_cast<double>(state.range(1));
  run(state,
      channel2d(n, state.range(1) ? PpeFactorisation::Supernodal : PpeFactorisation::Simplicial),
      1);
}
// The PPE with the last factor as CG preconditioner (range 1: 1) against a factorisation every
// step (0), one thread: MpsOptions::ppeFactorReuseIterations.
void Channel2dFactorReuse(benchmark::State& state) {
  state.SetLabel(state.range(1) ? "factor reused" : "factorised every step");
  run(state,
      channel2d(state.range(0), PpeFactorisation::Auto,
                state.range(1) ? MpsOptions{}.ppeFactorReuseIterations : 0),
      1);
}
}  // namespace

BENCHMARK(Channel2dFactorReuse)
    ->ArgsProduct({{4000, 10000, 40000}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);
BENCHMARK(Channel2dFactor)
    ->ArgsProduct({{2000, 10000, 40000, 100000}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);
BENCHMARK(Channel2d)
    ->Args({10000, 1})
    ->Args({10000, 2})
    ->Args({100000, 1})
    ->Args({100000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);
BENCHMARK(Channel2d)
    ->Args({1000000, 1})
    ->Args({1000000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(Annulus3d)
    ->Args({100000, 1})
    ->Args({100000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(5);

BENCHMARK_MAIN();
