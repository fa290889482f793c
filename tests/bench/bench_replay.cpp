// `annulus replay` in process, without the file writing: a generated 5,000-row WITSML 1.4.1.1
// log (empty samples, nulls, negative rpm, an out-of-range density channel, WOB in t) row by row
// through the telemetry pipeline on the shipped slim-hole model. Reports rows/s (target >= 50,000
// rows/s, issue "rig data path"); and the pieces: parsing, conditioning alone, prediction alone.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "../support/witsml_generator.hpp"
#include "annulus/advisory/advisor.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/telemetry/pipeline.hpp"
#include "annulus/telemetry/witsml_log.hpp"

namespace {

using namespace annulus;

// Bench targets get no ANNULUS_SOURCE_DIR: the shipped model is found from this file's path, or
// wherever ANNULUS_BENCH_MODEL points.
const std::string kModel = [] {
  if (const char* env = std::getenv("ANNULUS_BENCH_MODEL")) return std::string(env);
  return (std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "models" /
          "slimhole-76mm" / "model.json")
      .string();
}();

const telemetry::WitsmlLog& theLog() {
  static const telemetry::WitsmlLog log =
      telemetry::parseWitsmlLog(test::generateWitsmlLog({}).xml, "generated");
  return log;
}

const Advisor& advisor() {
  static const auto a = Advisor::fromFile(kModel);
  return *a;
}

void BM_ReplayInProcess(benchmark::State& state) {
  const auto& log = theLog();
  telemetry::StreamSettings s;
  s.base = rom::operatingPointOf(advisor().model().data().baseScenario);
  std::size_t rows = 0;
  for (auto _ : state) {
    telemetry::Pipeline pipe(telemetry::defaultTelemetryConfig(), s);
    for (const std::string& row : log.rows) {
      const telemetry::WitsmlRow r = telemetry::rowToFrame(log, row);
      benchmark::DoNotOptimize(pipe.process(r.frame, advisor()));
      ++rows;
    }
  }
  state.counters["rows_per_s"] =
      benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReplayInProcess)->Unit(benchmark::kMillisecond);

void BM_ParseLog(benchmark::State& state) {
  const std::string xml = test::generateWitsmlLog({}).xml;
  for (auto _ : state) benchmark::DoNotOptimize(telemetry::parseWitsmlLog(xml, "generated"));
  state.counters["rows_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 5000.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseLog)->Unit(benchmark::kMillisecond);

void BM_ConditionOnly(benchmark::State& state) {
  const auto& log = theLog();
  std::vector<telemetry::Frame> frames;
  for (const auto& row : log.rows) frames.push_back(telemetry::rowToFrame(log, row).frame);
  std::size_t rows = 0;
  for (auto _ : state) {
    telemetry::Conditioner c(telemetry::defaultTelemetryConfig().conditioning);
    for (const auto& f : frames) benchmark::DoNotOptimize(c.condition(f)), ++rows;
  }
  state.counters["rows_per_s"] =
      benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ConditionOnly)->Unit(benchmark::kMillisecond);

void BM_PredictOnly(benchmark::State& state) {
  OperatingPoint p = rom::operatingPointOf(advisor().model().data().baseScenario);
  for (auto _ : state) {
    p.rotarySpeed_rpm = p.rotarySpeed_rpm > 400 ? 300 : p.rotarySpeed_rpm + 1;
    benchmark::DoNotOptimize(advisor().predict(p));
  }
}
BENCHMARK(BM_PredictOnly);

}  // namespace

BENCHMARK_MAIN();
