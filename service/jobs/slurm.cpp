#include "jobs/slurm.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "annulus/core/error.hpp"
#include "annulus/core/process.hpp"
#include "annulus/io/atomic_file.hpp"
#include "annulus/scenario/scenario.hpp"
#include "annulus/scenario/scenario_json.hpp"

namespace annulus::jobs {
namespace fs = std::filesystem;

const char* toString(SlurmState s) {
  switch (s) {
    case SlurmState::Pending:
      return "pending";
    case SlurmState::Running:
      return "running";
    case SlurmState::Completed:
      return "completed";
    case SlurmState::Failed:
      return "failed";
    case SlurmState::Cancelled:
      return "cancelled";
    case SlurmState::Unknown:
      break;
  }
  return "unknown";
}

namespace {

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\n')) ++i;
  return s.substr(i);
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

constexpr double kToolTimeout_s = 60.0;

}  // namespace

std::vector<std::string> mpiLaunch(int tasks, int cpusPerTask, std::vector<std::string> argv) {
  if (tasks <= 1) return argv;
  // srun of Slurm 22.05 does not take --cpus-per-task from the allocation: it is repeated here.
  std::vector<std::string> launch = {"srun", "--mpi=pmix", "--kill-on-bad-exit=1",
                                     "--ntasks=" + std::to_string(tasks),
                                     "--cpus-per-task=" + std::to_string(cpusPerTask)};
  launch.insert(launch.end(), argv.begin(), argv.end());
  return launch;
}

namespace {

// The words of argv, each single-quoted, space-separated.
std::string quoted(const std::vector<std::string>& argv) {
  std::string line;
  for (const auto& a : argv) {
    if (!line.empty()) line += ' ';
    line += quote(a);
  }
  return line;
}

// K ranks on a node each start an OpenMP team as wide as the node unless told otherwise: the
// ranks' threads would then outnumber the CPUs Slurm gave them (cpus-per-task each).
std::string ompThreadsLine(int tasks, int cpusPerTask) {
  if (tasks <= 1) return "";
  return "[ -n \"$OMP_NUM_THREADS\" ] || export OMP_NUM_THREADS=" + std::to_string(cpusPerTask) +
         "\n";
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", s);
  return buf;
}

void writeExecutable(const std::string& path, const std::string& text) {
  try {
    io::writeFileAtomically(path, text,
                            fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                fs::perms::others_read | fs::perms::others_exec);
  } catch (const std::runtime_error&) {
    throw SlurmError("cannot write the job script " + path);
  }
}

}  // namespace

std::string recomputationScriptText(const RecomputationJobScript& j) {
  std::vector<std::string> fresh = {j.annulus,  "simulate",      j.scenarioPath,
                                    "--out",    j.outDir,        "--fidelity",
                                    j.fidelity, "--fluid-model", j.fluidModel};
  std::ostringstream s;
  s << "#!/bin/sh\n# written by annulus for sbatch: one recomputation";
  if (j.checkpointWall_s <= 0.0) {
    s << "\n"
      << ompThreadsLine(j.tasks, j.cpusPerTask) << "exec "
      << quoted(mpiLaunch(j.tasks, j.cpusPerTask, fresh)) << "\n";
    return s.str();
  }
  fresh.insert(fresh.end(), {"--checkpoint-wall-s", seconds(j.checkpointWall_s)});
  const std::string out = quote(j.outDir);
  s << ", checkpointed every " << seconds(j.checkpointWall_s)
    << " s of wall time;\n# started again by Slurm (a requeue) with a checkpoint on disk, it "
       "resumes from it (docs/checkpoints.md)\n"
    << ompThreadsLine(j.tasks, j.cpusPerTask) << "if ls " << out
    << "/checkpoint/ckpt-*.bin >/dev/null 2>&1; then\n"
    << "  echo \"annulus job: resuming from the checkpoint in \"" << out
    << "\"/checkpoint (Slurm restart ${SLURM_RESTART_COUNT:-0})\" >&2\n  "
    << quoted(mpiLaunch(j.tasks, j.cpusPerTask, {j.annulus, "simulate", "--resume", j.outDir}))
    << "\n  rc=$?\n  [ \"$rc\" -ne 2 ] && exit \"$rc\"\n"
    << "  echo \"annulus job: the checkpoint cannot be resumed (exit 2): it is removed and the "
       "run starts again\" >&2\n"
    << "  rm -rf " << out << "/checkpoint\nfi\n"
    << "exec " << quoted(mpiLaunch(j.tasks, j.cpusPerTask, fresh)) << "\n";
  return s.str();
}

void writeRecomputationScript(const std::string& path, const RecomputationJobScript& j) {
  writeExecutable(path, recomputationScriptText(j));
}

std::string calibrationArrayScriptText(const std::string& runsFile, const std::string& annulus,
                                       const std::string& backend, int tasks, int cpusPerTask) {
  std::ostringstream sh;
  sh << "#!/bin/sh\n# written by annulus: one calibration run per array task"
     << (tasks > 1 ? ", on " + std::to_string(tasks) + " MPI tasks" : std::string()) << "\n"
     << ompThreadsLine(tasks, cpusPerTask) << "dir=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" "
     << quote(runsFile) << ")\n"
     << quoted(mpiLaunch(tasks, cpusPerTask, {annulus, "run-backend", "--backend", backend}))
     << " \"$dir/scenario.json\" --out \"$dir/result.json\" > \"$dir/stdout.txt\" 2> "
        "\"$dir/stderr.txt\"\n"
     << "rc=$?\necho $rc > \"$dir/exit_code.tmp\" && mv \"$dir/exit_code.tmp\" "
        "\"$dir/exit_code\"\nexit $rc\n";
  return sh.str();
}

int recomputationTasks(int strips, bool twoWay, int maxTasks) {
  if (!twoWay || strips <= 1) return 1;
  return std::clamp(strips, 1, std::max(1, maxTasks));
}

std::string fileTail(const std::string& path, std::size_t maxBytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const auto size = static_cast<std::size_t>(in.tellg());
  const std::size_t from = size > maxBytes ? size - maxBytes : 0;
  in.seekg(static_cast<std::streamoff>(from));
  std::string text(size - from, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  // Progress lines end in carriage returns: keep what a terminal would show.
  std::string shown;
  std::size_t lineStart = 0;
  for (char c : text) {
    if (c == '\r')
      shown.resize(lineStart);
    else {
      shown += c;
      if (c == '\n') lineStart = shown.size();
    }
  }
  return trim(shown);
}

SlurmClient::SlurmClient(SlurmConfig config) : config_(std::move(config)) {
  ProblemList p;
  if (config_.sharedDir.empty()) {
    p.add("slurm.shared_dir", "required: a directory the compute nodes also see");
  } else {
    std::error_code ec;
    fs::create_directories(config_.sharedDir, ec);
    if (ec || access(config_.sharedDir.c_str(), W_OK) != 0)
      p.add("slurm.shared_dir", "'" + config_.sharedDir + "' is not a writable directory");
    else
      config_.sharedDir = fs::absolute(config_.sharedDir).lexically_normal().string();
  }
  if (config_.cpusPerTask < 1 || config_.cpusPerTask > 1024)
    p.add("slurm.cpus_per_task",
          "value " + std::to_string(config_.cpusPerTask) + " must be in [1, 1024]");
  if (config_.maxTasks < 1 || config_.maxTasks > 4096)
    p.add("slurm.max_tasks", "value " + std::to_string(config_.maxTasks) + " must be in [1, 4096]");
  p.requireRange("slurm.poll_interval_s", config_.pollInterval_s, 0.05, 60.0, "s");
  if (!config_.slurmConf.empty() && !fs::exists(config_.slurmConf))
    p.add("slurm.conf", "'" + config_.slurmConf + "' does not exist");
  p.throwIfAny();
  const CommandResult v = runCommand({"sbatch", "--version"}, env(), kToolTimeout_s);
  if (v.exitCode != 0)
    throw InputError(
        "executor",
        "slurm: sbatch is not usable here (" + trim(v.err.empty() ? v.out : v.err) +
            "); install the Debian package slurm-client and point SLURM_CONF at the cluster");
}

std::vector<std::string> SlurmClient::env() const {
  if (config_.slurmConf.empty()) return {};
  return {"SLURM_CONF=" + config_.slurmConf};
}

std::string SlurmClient::annulusBinary() const {
  return config_.annulusBinary.empty() ? selfExecutable() : config_.annulusBinary;
}

// sbatch of `scriptPath` with the common options plus `extra`; returns the job id.
std::string SlurmClient::sbatch(const std::string& scriptPath, const std::string& jobName,
                                const std::vector<std::string>& extra) const {
  std::vector<std::string> argv = {"sbatch", "--parsable", "--job-name=" + jobName,
                                   "--cpus-per-task=" + std::to_string(config_.cpusPerTask),
                                   "--chdir=" + fs::path(scriptPath).parent_path().string()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  if (!config_.partition.empty()) argv.push_back("--partition=" + config_.partition);
  if (!config_.timeLimit.empty()) argv.push_back("--time=" + config_.timeLimit);
  for (const auto& a : config_.extraSbatchArgs) argv.push_back(a);
  argv.push_back(scriptPath);
  const CommandResult r = runCommand(argv, env(), kToolTimeout_s);
  if (r.exitCode != 0) throw SlurmError("sbatch failed: " + trim(r.err.empty() ? r.out : r.err));
  std::string id = trim(r.out);
  if (const auto semi = id.find(';'); semi != std::string::npos)
    id = id.substr(0, semi);  // "id;cluster"
  if (id.empty() || id.find_first_not_of("0123456789_") != std::string::npos)
    throw SlurmError("sbatch printed no job id: '" + trim(r.out) + "'");
  return id;
}

std::string SlurmClient::submit(const std::string& scriptPath, const std::string& jobName,
                                const std::string& stdoutPath, const std::string& stderrPath,
                                int tasks) const {
  std::vector<std::string> extra = {"--output=" + stdoutPath, "--error=" + stderrPath};
  if (tasks > 1) extra.push_back("--ntasks=" + std::to_string(tasks));
  return sbatch(scriptPath, jobName, extra);
}

std::string SlurmClient::submitArray(const std::string& scriptPath, const std::string& jobName,
                                     int tasks, int maxConcurrent, const std::string& outputPattern,
                                     int ntasksEach) const {
  std::vector<std::string> extra = {
      "--array=0-" + std::to_string(tasks - 1) + "%" + std::to_string(std::max(1, maxConcurrent)),
      "--output=" + outputPattern};
  if (ntasksEach > 1) extra.push_back("--ntasks=" + std::to_string(ntasksEach));
  return sbatch(scriptPath, jobName, extra);
}

SlurmJobStatus SlurmClient::status(const std::string& jobId) const {
  SlurmJobStatus s;
  const CommandResult r =
      runCommand({"scontrol", "show", "job", "-o", jobId}, env(), kToolTimeout_s);
  if (r.exitCode != 0) {
    // "Invalid job id specified": purged after MinJobAge; the caller decides from its files.
    s.reason = trim(r.err);
    return s;
  }
  // One line per job, or per task (group) of an array: the array is alive while any task is.
  auto classify = [](const std::string& st) {
    if (st == "PENDING" || st == "CONFIGURING" || st == "REQUEUED" || st == "RESIZING" ||
        st == "SUSPENDED" || st == "REQUEUE_HOLD" || st == "REQUEUE_FED")
      return SlurmState::Pending;
    if (st == "RUNNING" || st == "COMPLETING" || st == "STAGE_OUT" || st == "SIGNALING")
      return SlurmState::Running;
    if (st == "COMPLETED") return SlurmState::Completed;
    if (st == "CANCELLED") return SlurmState::Cancelled;
    if (!st.empty())
      return SlurmState::Failed;  // FAILED, TIMEOUT, NODE_FAIL, OUT_OF_MEMORY, BOOT_FAIL, ...
    return SlurmState::Unknown;
  };
  std::istringstream lines(r.out);
  std::string line;
  bool alive = false;
  while (std::getline(lines, line)) {
    SlurmJobStatus one;
    std::istringstream words(line);
    std::string w;
    while (words >> w) {
      if (w.rfind("JobState=", 0) == 0)
        one.rawState = w.substr(9);
      else if (w.rfind("ExitCode=", 0) == 0)
        one.exitCode = w.substr(9);
      else if (w.rfind("Reason=", 0) == 0)
        one.reason = w.substr(7);
      else if (w.rfind("Restarts=", 0) == 0)
        one.restarts = std::atoi(w.c_str() + 9);
    }
    if (one.rawState.empty()) continue;
    one.state = classify(one.rawState);
    const bool live = one.state == SlurmState::Pending || one.state == SlurmState::Running;
    // A live task wins; among ended ones a failure wins over a completion.
    if (!alive && (live || s.state == SlurmState::Unknown || s.state == SlurmState::Completed))
      s = one;
    alive |= live;
  }
  return s;
}

void SlurmClient::cancel(const std::string& jobId) const {
  (void)runCommand({"scancel", jobId}, env(), kToolTimeout_s);
}

// ---------------------------------------------------------------- calibration executor

SlurmExecutor::SlurmExecutor(const SlurmClient& client, std::string backendName, int maxInFlight,
                             std::function<void(const std::string&)> log, int tasks)
    : client_(client),
      backend_(std::move(backendName)),
      maxInFlight_(std::max(1, maxInFlight)),
      log_(std::move(log)),
      tasks_(tasks) {
  if (tasks_ < 1 || tasks_ > kMaxCalibrationTasks)
    throw InputError("--slurm-tasks", "value " + std::to_string(tasks_) + " must be in [1, " +
                                          std::to_string(kMaxCalibrationTasks) + "]");
}

namespace {

// Each run's directory under base (by scenario hash), cleared of an earlier attempt and holding
// its scenario.json.
std::vector<fs::path> writeRunDirs(const fs::path& base, const std::vector<Scenario>& runs) {
  std::vector<fs::path> dirs;
  for (const Scenario& s : runs) {
    const fs::path dir = base / scenarioHash(s);
    fs::create_directories(dir);
    for (const char* f : {"result.json", "exit_code", "stderr.txt", "stdout.txt"})
      fs::remove(dir / f);
    std::ofstream out(dir / "scenario.json");
    out << scenarioToJsonText(s, false) << "\n";
    if (!out) throw SlurmError("cannot write " + (dir / "scenario.json").string());
    dirs.push_back(dir);
  }
  return dirs;
}

// runs.txt (one run directory a line) and job.sh (task i runs line i + 1 and records its exit
// code) in arrayDir.
void writeArrayJob(const fs::path& arrayDir, const std::vector<fs::path>& dirs,
                   const std::string& annulusBinary, const std::string& backend, int tasks,
                   int cpusPerTask) {
  fs::create_directories(arrayDir);
  {
    std::ofstream out(arrayDir / "runs.txt");
    for (const fs::path& dir : dirs) out << dir.string() << "\n";
  }
  writeExecutable((arrayDir / "job.sh").string(),
                  calibrationArrayScriptText((arrayDir / "runs.txt").string(), annulusBinary,
                                             backend, tasks, cpusPerTask));
}

// The result of a task that recorded exit code 0; throws for any other exit code.
rom::RunResult taskResult(const std::string& id, std::size_t i, const fs::path& dir) {
  int rc = -1;
  std::ifstream(dir / "exit_code") >> rc;
  if (rc != 0)
    throw SlurmError("slurm array job " + id + " task " + std::to_string(i) + " (" + dir.string() +
                     ") failed with exit " + std::to_string(rc) + ": " +
                     fileTail((dir / "stderr.txt").string()));
  std::ifstream in(dir / "result.json");
  std::ostringstream text;
  text << in.rdbuf();
  return rom::runResultFromJson(text.str(), (dir / "result.json").string());
}

}  // namespace

void SlurmExecutor::execute(const std::vector<Scenario>& runs,
                            const std::function<void(std::size_t, const rom::RunResult&)>& onDone) {
  if (runs.empty()) return;
  // One job array per batch of runs: task i runs the i-th line of runs.txt, at most maxInFlight
  // at a time (--array=0-(n-1)%max); each task writes its exit code next to its result, so that
  // completion is read from the shared directory and Slurm is asked only whether the array lives.
  const fs::path base = fs::path(client_.config().sharedDir) / "calibration";
  const std::vector<fs::path> dirs = writeRunDirs(base, runs);
  const fs::path arrayDir = base / ("array-" + scenarioHash(runs.front()).substr(0, 12) + "-" +
                                    std::to_string(runs.size()));
  writeArrayJob(arrayDir, dirs, client_.annulusBinary(), backend_, tasks_,
                client_.config().cpusPerTask);
  const std::string id = client_.submitArray((arrayDir / "job.sh").string(), "annulus-calibration",
                                             static_cast<int>(runs.size()), maxInFlight_,
                                             (arrayDir / "slurm-%a.out").string(), tasks_);
  if (log_)
    log_("slurm array job " + id + ": " + std::to_string(runs.size()) + " runs, at most " +
         std::to_string(maxInFlight_) + " at a time" +
         (tasks_ > 1 ? ", " + std::to_string(tasks_) + " MPI tasks each" : std::string()) +
         ", in " + arrayDir.string());
  try {
    waitForArray(id, dirs, arrayDir, onDone);
  } catch (...) {
    client_.cancel(id);
    throw;
  }
}

void SlurmExecutor::waitForArray(
    const std::string& id, const std::vector<fs::path>& dirs, const fs::path& arrayDir,
    const std::function<void(std::size_t, const rom::RunResult&)>& onDone) const {
  std::vector<bool> done(dirs.size(), false);
  std::size_t remaining = dirs.size();
  while (remaining > 0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(client_.config().pollInterval_s));
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      if (done[i] || !fs::exists(dirs[i] / "exit_code")) continue;
      const rom::RunResult r = taskResult(id, i, dirs[i]);
      done[i] = true;
      --remaining;
      onDone(i, r);
    }
    if (remaining == 0) break;
    // Tasks without an exit code while the array has ended: killed by Slurm (time limit, node
    // failure, scancel) before the script could record anything.
    const SlurmJobStatus st = client_.status(id);
    if (st.state != SlurmState::Pending && st.state != SlurmState::Running) {
      std::this_thread::sleep_for(
          std::chrono::milliseconds(200));  // the last exit codes may be in flight
      bool missing = false;
      for (std::size_t i = 0; i < dirs.size(); ++i)
        missing |= !done[i] && !fs::exists(dirs[i] / "exit_code");
      if (missing)
        throw SlurmError("slurm array job " + id + " ended (" +
                         (st.rawState.empty() ? st.reason : st.rawState) +
                         ") with runs that never finished; see " + arrayDir.string());
    }
  }
}

}  // namespace annulus::jobs
