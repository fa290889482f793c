// Predict over loopback gRPC at fixed request rates (open loop, C++ async client): throughput and
// latency p50/p99/p99.9 as benchmark counters. The server runs in-process on the test-fixture
// model (tests/fixtures/analytic-model.json); client and server share the machine's cores.
// Target (issue 7): p99 <= 1 ms at 5,000 requests/s on the 2-core CI machine.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "server/loadgen.hpp"
#include "server/server.hpp"

namespace {

void BM_PredictAtFixedRate(benchmark::State& state) {
  annulus::server::ServerConfig config;
  config.listenAddress = "127.0.0.1:0";
  config.metricsAddress = "127.0.0.1:0";
  // Bench executables get no source-dir macro; CMake compiles with absolute paths.
  const auto repo = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path();
  config.modelPath = (repo / "tests/fixtures/analytic-model.json").string();
  config.dataDir = (std::filesystem::temp_directory_path() / "annulus-bench-service").string();
  annulus::server::Server server(config);
  annulus::server::LoadSpec spec;
  spec.target = server.grpcTarget();
  spec.rate_per_s = static_cast<double>(state.range(0));
  spec.duration_s = 3.0;
  spec.point.rotarySpeed_rpm = 600;
  spec.point.feedForce_N = 10000;
  spec.point.flowRate_L_min = 50;
  annulus::server::LoadResult r;
  for (auto _ : state) {
    r = annulus::server::runPredictLoad(spec);
    state.SetIterationTime(spec.duration_s);
  }
  state.counters["rate_per_s"] = r.achievedRate_per_s;
  state.counters["ok"] = static_cast<double>(r.ok);
  state.counters["failed"] = static_cast<double>(r.failed);
  state.counters["p50_ms"] = r.p50_ms;
  state.counters["p99_ms"] = r.p99_ms;
  state.counters["p999_ms"] = r.p999_ms;
  state.counters["max_ms"] = r.max_ms;
}

}  // namespace

BENCHMARK(BM_PredictAtFixedRate)
    ->Arg(1000)
    ->Arg(5000)
    ->Arg(10000)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
