// Soft-string torque & drag cost on one core (docs/torque-drag.md sec. 6): one operation on a
// 5,000-station well (target <= 1 ms) and a broomstick of 50 depths x 5 friction coefficients x
// 3 operations (target <= 100 ms). Run under `taskset -c 1`.
#include <benchmark/benchmark.h>

#include <cmath>

#include "annulus/well/broomstick.hpp"
#include "annulus/well/torque_drag.hpp"

namespace {

using namespace annulus::well;

// 5,000 stations 1 m apart along a 3-D path: vertical, a build, a turning tangent and a drop.
Well fiveThousandStationWell() {
  constexpr double kPi = 3.14159265358979323846;
  Well w;
  w.name = "bench";
  for (int i = 0; i < 5000; ++i) {
    const double md = i;
    const double inc = md < 800 ? 0.0 : 70.0 * std::sin(kPi / 2 * std::min(1.0, (md - 800) / 1200));
    const double azi = 30.0 + 40.0 * std::max(0.0, md - 2000) / 3000.0;
    w.survey.push_back({md, inc * kPi / 180, azi * kPi / 180});
  }
  w.holeSections = {{0, 2000, 0.2205, 0.2, true}, {2000, 4999, 0.2159, 0.3, false}};
  StringComponent dc{"collars", 150, 0.1651, 0.0714, 7850, 2.07e11, 135.4, std::nullopt};
  StringComponent dp{"pipe", 4849, 0.127, 0.1086, 7850, 2.07e11, 33.6, 0.084};
  w.stringComponents = {dc, dp};
  w.mudDensity_kg_m3 = 1200;
  w.bitDepth_m = 4999;
  return w;
}

const Well& benchWell() {
  static const Well w = fiveThousandStationWell();
  return w;
}

void BM_OneOperation(benchmark::State& state) {
  const Well& w = benchWell();
  const Trajectory path(w.survey);
  const StringGrid g = buildGrid(w, path, w.bitDepth_m);
  Operation op;
  op.kind = OperationKind::RotatingOffBottom;
  for (auto _ : state) benchmark::DoNotOptimize(solve(g, op, true));
  state.counters["cells"] = static_cast<double>(g.cells.size());
}
BENCHMARK(BM_OneOperation)->Unit(benchmark::kMillisecond);

// The same without per-station output (what the broomstick runs).
void BM_OneOperationSurfaceOnly(benchmark::State& state) {
  const Well& w = benchWell();
  const Trajectory path(w.survey);
  const StringGrid g = buildGrid(w, path, w.bitDepth_m);
  Operation op;
  op.kind = OperationKind::RotatingOffBottom;
  for (auto _ : state) benchmark::DoNotOptimize(solve(g, op, false));
}
BENCHMARK(BM_OneOperationSurfaceOnly)->Unit(benchmark::kMillisecond);

void BM_GridAndOneOperation(benchmark::State& state) {
  const Well& w = benchWell();
  const Trajectory path(w.survey);
  Operation op;
  op.kind = OperationKind::PickUp;
  for (auto _ : state) benchmark::DoNotOptimize(solve(buildGrid(w, path, w.bitDepth_m), op, true));
}
BENCHMARK(BM_GridAndOneOperation)->Unit(benchmark::kMillisecond);

void BM_Broomstick50x5x3(benchmark::State& state) {
  const Well& w = benchWell();
  const std::vector<double> depths = depthRange(99.98, 4999.0, 99.98);
  const std::vector<double> mus = {0.1, 0.2, 0.3, 0.4, 0.5};
  for (auto _ : state) benchmark::DoNotOptimize(broomstick(w, mus, depths));
  state.counters["depths"] = static_cast<double>(depths.size());
}
BENCHMARK(BM_Broomstick50x5x3)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
