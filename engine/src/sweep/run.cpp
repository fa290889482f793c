// The points of a sweep as child processes, `jobs` at a time: each finished point's figures read
// from its own output, a failed one recorded with the last error line it wrote.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "annulus/core/process.hpp"
#include "annulus/rom/backend.hpp"
#include "annulus/sweep/sweep.hpp"
#include "sweep/quantities.hpp"

namespace annulus::sweep {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string readText(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Modal: the wet frequencies (dry where the base has no fluid) of every mode the scenario asks for.
void collectModal(SweepPoint& p, const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  const std::string which = p.wet ? "wet" : "dry";
  const std::string hz = which + "_Hz";
  for (const auto& m : j.at("modes")) {
    p.results.emplace_back(
        "mode_" + std::to_string(m.at("mode").get<int>()) + "_" + hz,
        m.contains(hz) && m[hz].is_number() ? m[hz].get<double>() : std::nan(""));
    p.modeKinds.push_back(m.value(which + "_kind", std::string("?")));
  }
}

// Reads a finished point's figures; false (with p.error) when its output is not what it should be.
bool collectResults(SweepPoint& p, SweepMode mode) {
  const fs::path file = p.dir / (mode == SweepMode::Simulate ? "summary.json" : "modal.json");
  p.results.clear();
  p.modeKinds.clear();
  try {
    const std::string text = readText(file);
    if (mode == SweepMode::Modal) {
      collectModal(p, text);
      return true;
    }
    const rom::SummaryFigures figures = rom::summaryFigures(text, file.string());
    for (const Quantity& q : simulateQuantities())
      p.results.emplace_back(q.column, q.value(figures));
    if (!(p.wall_s > 0)) p.wall_s = figures.run.wallTime_s;  // resumed: the earlier run's
    return true;
  } catch (const std::exception& e) {
    p.error = "its " + file.string() + " is not readable: " + e.what();
    return false;
  }
}

// The last line a failed child wrote to stderr (progress lines end in \r, not \n).
std::string lastStderrLine(const fs::path& log) {
  const std::string text = readText(log);
  std::string last, cur;
  for (char c : text) {
    if (c == '\n' || c == '\r') {
      if (!cur.empty()) last = cur;
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) last = cur;
  if (const auto e = last.find("error:"); e != std::string::npos) last = last.substr(e);
  return last;
}

// The child runs without a shell, its stdout and stderr in files of its point's folder, and it is
// sent SIGTERM if the sweep dies (a killed sweep leaves no runs behind to race its rerun). A
// multi-job sweep gives each child one OpenMP thread: the cores are shared by process.
pid_t startPoint(SweepPoint& p, SweepMode mode, int jobs) {
  std::error_code ec;
  fs::create_directories(p.dir, ec);
  if (ec) {
    p.error = "cannot create " + p.dir.string() + ": " + ec.message();
    return -1;
  }
  if (mode == SweepMode::Simulate)
    fs::remove(p.dir / "summary.json", ec);  // a stale one must not count
  process::ChildSpec spec;
  spec.argv = p.argv;
  if (jobs > 1) spec.env = {"OMP_NUM_THREADS=1"};
  spec.stdoutPath = (p.dir / (mode == SweepMode::Simulate ? "stdout.log" : "modal.json")).string();
  spec.stderrPath = (p.dir / "stderr.log").string();
  try {
    return process::startChild(spec);
  } catch (const std::exception& e) {
    p.error = e.what();
    return -1;
  }
}

std::string etaText(double meanRun_s, std::size_t remaining, int jobs) {
  if (remaining == 0) return "0 s";
  if (!(meanRun_s >= 0)) return "--";
  const double parallel =
      static_cast<double>(std::min<std::size_t>(remaining, static_cast<std::size_t>(jobs)));
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", meanRun_s * static_cast<double>(remaining) / parallel);
  return b;
}

// The points to run, in order; the finished ones are marked resumed with their figures.
std::vector<std::size_t> pointsToRun(std::vector<SweepPoint>& points, const SweepFile& f,
                                     const SweepSettings& set, std::ostream& progress) {
  std::vector<std::size_t> queue;
  for (std::size_t i = 0; i < points.size(); ++i) {
    SweepPoint& p = points[i];
    if (f.mode == SweepMode::Simulate) {
      const std::string why = unfinishedReason(p, set);
      if (why.empty() && collectResults(p, f.mode)) {
        p.status = "resumed";
        progress << "sweep " << f.name << ": point " << p.index << " " << f.key << "="
                 << p.valueText << " already done (" << (p.dir / "summary.json").string()
                 << " is for scenario " << p.scenarioHash << "): not rerun\n";
        continue;
      }
      p.status = "to run";
      p.error.clear();
      if (why != "no summary.json")
        progress << "sweep " << f.name << ": point " << p.index << " reruns: " << why << "\n";
    }
    queue.push_back(i);
  }
  return queue;
}

// Counts and the progress line of each finished point.
struct Tally {
  Clock::time_point t0 = Clock::now();
  std::size_t done = 0, ran = 0, failed = 0;
  double ranWall_s = 0.0;

  void finish(const SweepPoint& p, const SweepFile& f, const SweepSettings& set, std::size_t total,
              std::ostream& progress) {
    ++done;
    if (p.status == "failed") ++failed;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::string eta =
        etaText(ran ? ranWall_s / static_cast<double>(ran) : std::nan(""), total - done, set.jobs);
    char head[160];
    std::snprintf(head, sizeof head, "[%zu/%zu done, %zu failed, elapsed %.1f s, ETA %s]", done,
                  total, failed, elapsed, eta.c_str());
    char wall[32];
    std::snprintf(wall, sizeof wall, "%.1f s", p.wall_s);
    progress << "sweep " << f.name << ": " << head << " point " << p.index << " " << f.key << "="
             << p.valueText << ": " << p.status << ", " << wall << (p.error.empty() ? "" : ": ")
             << p.error << "\n"
             << std::flush;
  }
};

void recordExit(SweepPoint& p, const process::ChildExit& e, SweepMode mode) {
  if (e.exited && e.exitCode == 0) {
    p.status = collectResults(p, mode) ? "ok" : "failed";
    return;
  }
  p.status = "failed";
  const std::string last = lastStderrLine(p.dir / "stderr.log");
  p.error = last.empty() ? e.describe() : e.describe() + ": " + last;
}

}  // namespace

void runSweep(std::vector<SweepPoint>& points, const SweepFile& f, const SweepSettings& set,
              std::ostream& progress) {
  Tally tally;
  const std::vector<std::size_t> queue = pointsToRun(points, f, set, progress);
  tally.done = points.size() - queue.size();
  progress << "sweep " << f.name << ": " << points.size() << " points of " << f.key << ", "
           << queue.size() << " to run (" << tally.done << " done earlier), " << set.jobs
           << " at a time\n";
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running;
  std::size_t next = 0;
  while (next < queue.size() || !running.empty()) {
    while (next < queue.size() && running.size() < static_cast<std::size_t>(set.jobs)) {
      SweepPoint& p = points[queue[next++]];
      const pid_t pid = startPoint(p, f.mode, set.jobs);
      if (pid < 0) {
        p.status = "failed";
        tally.finish(p, f, set, points.size(), progress);
        continue;
      }
      running[pid] = {p.index - 1, Clock::now()};
      progress << "sweep " << f.name << ": point " << p.index << " " << f.key << "=" << p.valueText
               << " started (" << (p.dir / "stderr.log").string() << ")\n";
    }
    if (running.empty()) continue;
    const process::ChildExit e = process::waitForAnyChild();
    const auto it = running.find(e.pid);
    if (it == running.end()) continue;
    SweepPoint& p = points[it->second.first];
    p.wall_s = std::chrono::duration<double>(Clock::now() - it->second.second).count();
    running.erase(it);
    ++tally.ran;
    tally.ranWall_s += p.wall_s;
    recordExit(p, e, f.mode);
    tally.finish(p, f, set, points.size(), progress);
  }
}

std::size_t countStatus(const std::vector<SweepPoint>& points, const std::string& status) {
  return static_cast<std::size_t>(std::count_if(
      points.begin(), points.end(), [&](const SweepPoint& p) { return p.status == status; }));
}

}  // namespace annulus::sweep
