// `annulus replay LOG.xml --out DIR [--map FILE] [--well WELL.yaml] [--block-weight N]
// [--model M] [--server ADDR] [--speed X] [--set KEY=VALUE ...]`: a WITSML 1.4.1.1 log, row by
// row, through the telemetry pipeline (the one StreamAdvisories runs; in process, or a server's
// StreamAdvisories with --server); advisories.csv, replay.json and SVG plots in DIR (with a well
// also the friction-versus-depth log), replay.json on stdout, progress on stderr.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "annulus/advisory/advisor.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/telemetry/pipeline.hpp"
#include "annulus/telemetry/witsml_log.hpp"
#include "annulus/well/well.hpp"
#include "cli/command.hpp"
#include "cli/replay_output.hpp"
#include "cli/replay_record.hpp"
#include "cli/replay_server.hpp"

namespace annulus::cli {
namespace {

using Clock = std::chrono::steady_clock;

// Progress with an ETA on stderr, at most once a second, and once at the end.
class Progress {
 public:
  explicit Progress(std::size_t total) : total_(total), start_(Clock::now()), last_(start_) {}
  void update(std::size_t done) {
    const auto now = Clock::now();
    if (done < total_ && now - last_ < std::chrono::seconds(1)) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double rate = el > 0 ? static_cast<double>(done) / el : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
    std::fprintf(stderr, "replay: %zu/%zu rows (%.0f %%), %.0f rows/s, ETA %.1f s\n", done, total_,
                 total_ ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0,
                 rate, eta);
  }

 private:
  std::size_t total_;
  Clock::time_point start_, last_;
};

OperatingPoint basePoint(const Args& args, OperatingPoint p) {
  for (const std::string& kv : args.values("set")) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw InputError("--set " + kv, "expected KEY=VALUE");
    const std::string key = kv.substr(0, eq);
    if (rom::operatingPointFieldIndex(key) < 0)
      throw InputError("--set " + key,
                       "unknown key; did you mean '" + rom::closestOperatingPointKey(key) + "'?");
    rom::setOperatingPointField(p, key, parseNumber("--set " + key, kv.substr(eq + 1)));
  }
  return p;
}

std::string fileText(const std::string& path, const std::string& flag = "--map") {
  std::ifstream in(path);
  if (!in) throw InputError(flag, "cannot open '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Waits so that frame time runs `speed` times faster than the wall clock.
void pace(double speed, const std::optional<std::int64_t>& t, std::optional<std::int64_t>& t0,
          Clock::time_point start) {
  if (speed <= 0 || !t) return;
  if (!t0) t0 = t;
  const double due_s = 1e-3 * static_cast<double>(*t - *t0) / speed;
  std::this_thread::sleep_until(
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(due_s)));
}

int run(const Args& args) {
  const std::string logPath = args.positional(0, "LOG.xml");
  const std::string outDir = args.require("out");
  const double speed = args.number("speed", 0.0, 1e6).value_or(0.0);
  const std::optional<std::string> server = args.value("server");
  if (!server && !args.value("model"))
    throw InputError("--model", "required without --server (e.g. models/slimhole-76mm/model.json)");
  const std::string mapText = args.value("map") ? fileText(*args.value("map")) : "";
  const telemetry::TelemetryConfig config =
      mapText.empty() ? telemetry::defaultTelemetryConfig()
                      : telemetry::telemetryConfigFromText(mapText, *args.value("map"));
  // The well is checked before the log is read: a bad one exits 2 naming the entry.
  const std::string wellText = args.value("well") ? fileText(*args.value("well"), "--well") : "";
  std::shared_ptr<const well::Well> wellFile;
  if (args.value("well"))
    wellFile =
        std::make_shared<const well::Well>(well::loadWellText(wellText, *args.value("well")));
  const double blockWeight_N = args.number("block-weight", 0.0, 1e7).value_or(0.0);
  telemetry::WitsmlLog log = telemetry::readWitsmlLog(logPath);
  if (!log.truncated.empty())
    std::fprintf(stderr, "replay: warning: %s ends early (%s); replaying the rows before the cut\n",
                 logPath.c_str(), log.truncated.c_str());
  if (log.logsInFile > 1)
    std::fprintf(stderr, "replay: %zu logs in the file; replaying the first\n", log.logsInFile);
  // A decreasing time log is replayed in time order, as a live feed would have sent it.
  std::vector<std::size_t> order(log.rows.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (log.timeIndex && log.decreasing) std::reverse(order.begin(), order.end());
  std::filesystem::create_directories(outDir);

  std::shared_ptr<const Advisor> advisor;
  telemetry::StreamSettings settings;
  if (args.value("model")) {
    advisor = Advisor::fromFile(*args.value("model"));
    settings.base = rom::operatingPointOf(advisor->model().data().baseScenario);
  }
  settings.base = basePoint(args, settings.base);
  settings.well = wellFile;
  settings.blockWeight_N = blockWeight_N;
  std::unique_ptr<RemoteStream> remote;
  if (server) remote = openRemoteStream(*server, settings.base, mapText, wellText, blockWeight_N);
  std::optional<telemetry::Pipeline> pipeline;
  if (!server) pipeline.emplace(config, settings);

  std::vector<ReplayRecord> records(order.size());
  Progress progress(order.size());
  const auto start = Clock::now();
  std::optional<std::int64_t> t0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    ReplayRecord& r = records[k];
    r.row = order[k] + 1;
    telemetry::WitsmlRow row = telemetry::rowToFrame(log, log.rows[order[k]]);
    r.time_unix_ms = row.frame.time_unix_ms;
    r.depth_m = row.indexDepth_m;
    if (!row.error.empty()) {
      r.rowError = row.error;
      r.rigState = "";
      std::fprintf(stderr, "replay: row %zu skipped: %s\n", r.row, row.error.c_str());
      continue;
    }
    pace(speed, row.frame.time_unix_ms, t0, start);
    if (remote)
      remote->answer(row.frame, r);
    else
      fillRecord(pipeline->process(row.frame, *advisor), r);
    progress.update(k + 1);
  }
  if (remote) remote->finish();
  progress.update(order.size());
  ReplaySummary s;
  s.log = logPath;
  s.source = server ? "server " + *server : "in process";
  s.model = advisor ? advisor->info().name + " " + advisor->info().version : "(the server's)";
  s.rows = records.size();
  s.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
  s.truncated = log.truncated;
  // Through a server, its own `well:` may answer even without --well.
  const bool wellAnswered = std::any_of(records.begin(), records.end(), [](const ReplayRecord& r) {
    return r.frictionBitDepth_m.has_value() || !r.wellOperation.empty();
  });
  s.well = wellFile ? wellFile->name : wellAnswered ? "(the server's)" : "";
  const std::filesystem::path dir(outDir);
  writeAdvisoriesCsv((dir / "advisories.csv").string(), records);
  writeReplayPlots(outDir, records);
  if (wellFile || wellAnswered) writeFrictionLog(outDir, records);
  std::cout << writeReplayJson((dir / "replay.json").string(), s, records) << "\n";
  return kExitOk;
}

const Registrar reg({"replay",
                     "annulus replay LOG.xml --out DIR [--model MODEL.json] [--map FILE] "
                     "[--well WELL.yaml] [--block-weight N] [--server ADDR] [--speed X] "
                     "[--set KEY=VALUE ...]",
                     "Replays a WITSML 1.4.1.1 log row by row through the telemetry pipeline "
                     "(conditioning, rig state, advisory, friction on steady windows), in process "
                     "with --model or through a server's StreamAdvisories with --server; writes "
                     "advisories.csv, replay.json, torque.svg, friction.svg and rig_state.svg to "
                     "DIR. --map: telemetry map YAML (docs/rig-data.md); --well: the whole well "
                     "(docs/torque-drag.md): friction from the well's calibration (TQA rotating, "
                     "HKLA tripping) at the row's bit depth, the expected surface figures, and "
                     "friction_log.csv / friction_log.svg (also when the server has a well); "
                     "--block-weight: travelling block "
                     "weight in N, subtracted from HKLA; --speed X: X times real time (default: "
                     "as fast as possible); --set: base-point inputs no channel carries.",
                     {"out", "map", "well", "block-weight", "model", "server", "speed", "set"},
                     {},
                     run});

}  // namespace
}  // namespace annulus::cli
