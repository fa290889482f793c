// In-process prediction latency on one core: all five outputs with uncertainty, the modal ROM
// and the resonance risk (Advisor::predict, input validation included). Reports p50 and p99 of
// single calls over operating points spread through the calibrated envelope (target p99 <= 20 us).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "annulus/advisory/advisor.hpp"
#include "annulus/rom/doe.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"

namespace {

using namespace annulus;

// Bench targets get no ANNULUS_SOURCE_DIR: the fixture is found next to this source file
// (compiled with its absolute path), or wherever ANNULUS_BENCH_MODEL points.
const std::string kModel = [] {
  if (const char* env = std::getenv("ANNULUS_BENCH_MODEL")) return std::string(env);
  return (std::filesystem::path(__FILE__).parent_path().parent_path() / "fixtures" /
          "analytic-model.json")
      .string();
}();

std::vector<OperatingPoint> envelopePoints(const rom::Model& m, int n) {
  const Eigen::MatrixXd u = rom::sobol(n, 8, 1);
  const auto& fields = rom::operatingPointFields();
  std::vector<OperatingPoint> pts(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const auto& e = m.data().envelope[k];
      pts[static_cast<std::size_t>(i)].*(fields[k].member) =
          e.lo + u(i, static_cast<Eigen::Index>(k)) * (e.hi - e.lo);
    }
  return pts;
}

template <class Fn>
void timed(benchmark::State& state, const std::vector<OperatingPoint>& pts, Fn&& fn) {
  std::vector<double> us;
  us.reserve(1 << 20);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    fn(pts[i++ % pts.size()]);
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity())
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["p50_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  }
}

void BM_AdvisorPredictAll(benchmark::State& state) {
  const auto adv = Advisor::fromFile(kModel);
  const auto pts = envelopePoints(adv->model(), 1024);
  timed(state, pts, [&](const OperatingPoint& p) { benchmark::DoNotOptimize(adv->predict(p)); });
}
BENCHMARK(BM_AdvisorPredictAll);

void BM_ModalRomOnly(benchmark::State& state) {
  const auto m = rom::Model::loadFile(kModel);
  const auto pts = envelopePoints(*m, 1024);
  NaturalMode modes[64];
  timed(state, pts, [&](const OperatingPoint& p) {
    const double tension_N = -p.feedForce_N - p.pumpPressure_Pa * 2.922e-3;
    benchmark::DoNotOptimize(m->modalRom().naturalModes(p.density_kg_m3, tension_N, 10, modes, 64));
  });
}
BENCHMARK(BM_ModalRomOnly);

void BM_GpOutputsOnly(benchmark::State& state) {
  const auto m = rom::Model::loadFile(kModel);
  const auto pts = envelopePoints(*m, 1024);
  std::vector<rom::FeatureVector> z;
  for (const auto& p : pts) z.push_back(m->normalisedFeatures(p));
  Eigen::VectorXd ws;
  std::size_t i = 0;  // timed() walks the operating points in the same order as z
  timed(state, pts, [&](const OperatingPoint&) {
    const auto& x = z[i++ % z.size()];
    for (int k = 0; k < rom::kOutputCount; ++k) {
      double mean = 0, var = 0;
      m->gp(k).predict(x.data(), mean, var, ws);
      benchmark::DoNotOptimize(mean);
      benchmark::DoNotOptimize(var);
    }
  });
}
BENCHMARK(BM_GpOutputsOnly);

// The same with the portable query kernel (what a CPU without AVX2+FMA runs).
void BM_GpOutputsOnlyPortableKernel(benchmark::State& state) {
  const auto m = rom::Model::loadFile(kModel);
  const auto pts = envelopePoints(*m, 1024);
  std::vector<rom::FeatureVector> z;
  for (const auto& p : pts) z.push_back(m->normalisedFeatures(p));
  std::vector<rom::GaussianProcess> gps;
  for (int k = 0; k < rom::kOutputCount; ++k) {
    gps.push_back(m->gp(k));
    gps.back().usePortableQueryKernel();
  }
  Eigen::VectorXd ws;
  std::size_t i = 0;
  timed(state, pts, [&](const OperatingPoint&) {
    const auto& x = z[i++ % z.size()];
    for (const auto& gp : gps) {
      double mean = 0, var = 0;
      gp.predict(x.data(), mean, var, ws);
      benchmark::DoNotOptimize(mean);
      benchmark::DoNotOptimize(var);
    }
  });
}
BENCHMARK(BM_GpOutputsOnlyPortableKernel);

}  // namespace

BENCHMARK_MAIN();
