#include "jobs/slurm.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "annulus/core/error.hpp"
#include "annulus/scenario/scenario.hpp"
#include "annulus/scenario/scenario_json.hpp"

extern char** environ;

namespace annulus::jobs {
namespace fs = std::filesystem;

const char* toString(SlurmState s) {
  switch (s) {
    case SlurmState::Pending: return "pending";
    case SlurmState::Running: return "running";
    case SlurmState::Completed: return "completed";
    case SlurmState::Failed: return "failed";
    case SlurmState::Cancelled: return "cancelled";
    case SlurmState::Unknown: break;
  }
  return "unknown";
}

CommandResult runCommand(const std::vector<std::string>& argv, const std::vector<std::string>& env,
                         double timeout_s) {
  CommandResult r;
  if (argv.empty()) {
    r.err = "no command";
    return r;
  }
  // Everything the child needs is prepared before fork (the server is multi-threaded).
  // Resolve the program on PATH here: the child only calls async-signal-safe functions.
  std::string program = argv[0];
  if (program.find('/') == std::string::npos) {
    std::string path = std::getenv("PATH") ? std::getenv("PATH") : "/usr/bin:/bin";
    std::istringstream dirs(path);
    std::string d;
    bool found = false;
    while (std::getline(dirs, d, ':'))
      if (!d.empty() && access((d + "/" + program).c_str(), X_OK) == 0) {
        program = d + "/" + program;
        found = true;
        break;
      }
    if (!found) {
      r.err = "'" + argv[0] + "' is not installed (not found on PATH)";
      return r;
    }
  }
  std::vector<char*> args;
  args.push_back(program.data());
  for (std::size_t i = 1; i < argv.size(); ++i) args.push_back(const_cast<char*>(argv[i].c_str()));
  args.push_back(nullptr);
  std::map<std::string, std::string> merged;
  for (char** e = environ; e && *e; ++e) {
    const std::string kv(*e);
    const auto eq = kv.find('=');
    merged[kv.substr(0, eq)] = eq == std::string::npos ? "" : kv.substr(eq + 1);
  }
  for (const auto& kv : env) {
    const auto eq = kv.find('=');
    merged[kv.substr(0, eq)] = eq == std::string::npos ? "" : kv.substr(eq + 1);
  }
  std::vector<std::string> envStrings;
  for (const auto& [k, v] : merged) envStrings.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& s : envStrings) envp.push_back(s.data());
  envp.push_back(nullptr);

  int outPipe[2], errPipe[2];
  if (pipe2(outPipe, O_CLOEXEC) != 0) {
    r.err = std::string("pipe: ") + std::strerror(errno);
    return r;
  }
  if (pipe2(errPipe, O_CLOEXEC) != 0) {
    close(outPipe[0]);
    close(outPipe[1]);
    r.err = std::string("pipe: ") + std::strerror(errno);
    return r;
  }
  const pid_t pid = fork();
  if (pid < 0) {
    for (int fd : {outPipe[0], outPipe[1], errPipe[0], errPipe[1]}) close(fd);
    r.err = std::string("fork: ") + std::strerror(errno);
    return r;
  }
  if (pid == 0) {
    dup2(outPipe[1], STDOUT_FILENO);
    dup2(errPipe[1], STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    execve(args[0], args.data(), envp.data());
    const char msg[] = "cannot execute the command\n";
    (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
    _exit(127);
  }
  close(outPipe[1]);
  close(errPipe[1]);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  pollfd fds[2] = {{outPipe[0], POLLIN, 0}, {errPipe[0], POLLIN, 0}};
  int open = 2;
  bool timedOut = false;
  char buf[4096];
  while (open > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timedOut = true;
      break;
    }
    const int n = poll(fds, 2, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (n < 0 && errno != EINTR) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t got = read(fds[i].fd, buf, sizeof buf);
      if (got > 0) {
        (i == 0 ? r.out : r.err).append(buf, static_cast<std::size_t>(got));
      } else if (got == 0 || (errno != EINTR && errno != EAGAIN)) {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open;
      }
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) close(f.fd);
  if (timedOut) kill(pid, SIGKILL);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timedOut) {
    r.exitCode = -1;
    r.err += "\n" + argv[0] + " did not finish within " + formatNumber(timeout_s) + " s and was killed";
  } else {
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  return r;
}

std::string selfExecutable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("annulus") : p.string();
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
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

constexpr double kToolTimeout_s = 60.0;

}  // namespace

void writeJobScript(const std::string& path, const std::vector<std::string>& argv) {
  std::ostringstream s;
  s << "#!/bin/sh\n# written by annulus for sbatch\nexec";
  for (const auto& a : argv) s << " " << quote(a);
  s << "\n";
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << s.str();
    if (!out) throw SlurmError("cannot write the job script " + path);
  }
  fs::permissions(tmp, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                           fs::perms::others_read | fs::perms::others_exec);
  fs::rename(tmp, path);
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
    if (c == '\r') shown.resize(lineStart);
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
    p.add("slurm.cpus_per_task", "value " + std::to_string(config_.cpusPerTask) + " must be in [1, 1024]");
  p.requireRange("slurm.poll_interval_s", config_.pollInterval_s, 0.05, 60.0, "s");
  if (!config_.slurmConf.empty() && !fs::exists(config_.slurmConf))
    p.add("slurm.conf", "'" + config_.slurmConf + "' does not exist");
  p.throwIfAny();
  const CommandResult v = runCommand({"sbatch", "--version"}, env(), kToolTimeout_s);
  if (v.exitCode != 0)
    throw InputError("executor", "slurm: sbatch is not usable here (" + trim(v.err.empty() ? v.out : v.err) +
                                     "); install the Debian package slurm-client and point SLURM_CONF at the cluster");
}

std::vector<std::string> SlurmClient::env() const {
  if (config_.slurmConf.empty()) return {};
  return {"SLURM_CONF=" + config_.slurmConf};
}

std::string SlurmClient::annulusBinary() const {
  return config_.annulusBinary.empty() ? selfExecutable() : config_.annulusBinary;
}

std::string SlurmClient::submit(const std::string& scriptPath, const std::string& jobName,
                                const std::string& stdoutPath, const std::string& stderrPath) const {
  std::vector<std::string> argv = {"sbatch", "--parsable", "--job-name=" + jobName, "--output=" + stdoutPath,
                                   "--error=" + stderrPath, "--cpus-per-task=" + std::to_string(config_.cpusPerTask),
                                   "--chdir=" + fs::path(scriptPath).parent_path().string()};
  if (!config_.partition.empty()) argv.push_back("--partition=" + config_.partition);
  if (!config_.timeLimit.empty()) argv.push_back("--time=" + config_.timeLimit);
  for (const auto& a : config_.extraSbatchArgs) argv.push_back(a);
  argv.push_back(scriptPath);
  const CommandResult r = runCommand(argv, env(), kToolTimeout_s);
  if (r.exitCode != 0) throw SlurmError("sbatch failed: " + trim(r.err.empty() ? r.out : r.err));
  std::string id = trim(r.out);
  if (const auto semi = id.find(';'); semi != std::string::npos) id = id.substr(0, semi);  // "id;cluster"
  if (id.empty() || id.find_first_not_of("0123456789_") != std::string::npos)
    throw SlurmError("sbatch printed no job id: '" + trim(r.out) + "'");
  return id;
}

SlurmJobStatus SlurmClient::status(const std::string& jobId) const {
  SlurmJobStatus s;
  const CommandResult r = runCommand({"scontrol", "show", "job", "-o", jobId}, env(), kToolTimeout_s);
  if (r.exitCode != 0) {
    // "Invalid job id specified": purged after MinJobAge; the caller decides from its files.
    s.reason = trim(r.err);
    return s;
  }
  std::istringstream words(r.out);
  std::string w;
  while (words >> w) {
    if (w.rfind("JobState=", 0) == 0) s.rawState = w.substr(9);
    else if (w.rfind("ExitCode=", 0) == 0) s.exitCode = w.substr(9);
    else if (w.rfind("Reason=", 0) == 0) s.reason = w.substr(7);
  }
  const std::string& st = s.rawState;
  if (st == "PENDING" || st == "CONFIGURING" || st == "REQUEUED" || st == "RESIZING" || st == "SUSPENDED" ||
      st == "REQUEUE_HOLD" || st == "REQUEUE_FED")
    s.state = SlurmState::Pending;
  else if (st == "RUNNING" || st == "COMPLETING" || st == "STAGE_OUT" || st == "SIGNALING")
    s.state = SlurmState::Running;
  else if (st == "COMPLETED")
    s.state = SlurmState::Completed;
  else if (st == "CANCELLED")
    s.state = SlurmState::Cancelled;
  else if (!st.empty())
    s.state = SlurmState::Failed;  // FAILED, TIMEOUT, NODE_FAIL, OUT_OF_MEMORY, BOOT_FAIL, DEADLINE, PREEMPTED
  return s;
}

void SlurmClient::cancel(const std::string& jobId) const {
  (void)runCommand({"scancel", jobId}, env(), kToolTimeout_s);
}

// ---------------------------------------------------------------- calibration executor

SlurmExecutor::SlurmExecutor(const SlurmClient& client, std::string backendName, int maxInFlight,
                             std::function<void(const std::string&)> log)
    : client_(client), backend_(std::move(backendName)), maxInFlight_(std::max(1, maxInFlight)),
      log_(std::move(log)) {}

void SlurmExecutor::execute(const std::vector<Scenario>& runs,
                            const std::function<void(std::size_t, const rom::RunResult&)>& onDone) {
  struct Submitted {
    std::size_t index;
    std::string jobId;
    fs::path dir;
  };
  std::vector<Submitted> inFlight;
  std::size_t next = 0;
  auto cancelAll = [&]() {
    for (const auto& s : inFlight) client_.cancel(s.jobId);
  };
  try {
    while (next < runs.size() || !inFlight.empty()) {
      while (next < runs.size() && static_cast<int>(inFlight.size()) < maxInFlight_) {
        const Scenario& s = runs[next];
        const fs::path dir = fs::path(client_.config().sharedDir) / "calibration" / scenarioHash(s);
        fs::create_directories(dir);
        fs::remove(dir / "result.json");
        {
          std::ofstream out(dir / "scenario.json");
          out << scenarioToJsonText(s, false) << "\n";
          if (!out) throw SlurmError("cannot write " + (dir / "scenario.json").string());
        }
        writeJobScript((dir / "job.sh").string(),
                       {client_.annulusBinary(), "run-backend", "--backend", backend_,
                        (dir / "scenario.json").string(), "--out", (dir / "result.json").string()});
        const std::string id = client_.submit((dir / "job.sh").string(), "annulus-calibration",
                                              (dir / "stdout.txt").string(), (dir / "stderr.txt").string());
        if (log_) log_("slurm job " + id + ": run " + std::to_string(next) + " in " + dir.string());
        inFlight.push_back({next, id, dir});
        ++next;
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(client_.config().pollInterval_s));
      for (std::size_t k = 0; k < inFlight.size();) {
        const Submitted& job = inFlight[k];
        const SlurmJobStatus st = client_.status(job.jobId);
        const bool haveResult = fs::exists(job.dir / "result.json");
        const bool finished = st.state == SlurmState::Completed || st.state == SlurmState::Failed ||
                              st.state == SlurmState::Cancelled || st.state == SlurmState::Unknown;
        if (!finished) {
          ++k;
          continue;
        }
        if (st.state == SlurmState::Completed || (st.state == SlurmState::Unknown && haveResult)) {
          if (!haveResult)
            throw SlurmError("slurm job " + job.jobId + " completed but wrote no " + (job.dir / "result.json").string() +
                             ": " + fileTail((job.dir / "stderr.txt").string()));
          std::ifstream in(job.dir / "result.json");
          std::ostringstream text;
          text << in.rdbuf();
          const rom::RunResult r = rom::runResultFromJson(text.str(), (job.dir / "result.json").string());
          const std::size_t index = job.index;
          inFlight.erase(inFlight.begin() + static_cast<std::ptrdiff_t>(k));
          onDone(index, r);
          continue;
        }
        const std::string why = fileTail((job.dir / "stderr.txt").string());
        const std::string what = st.state == SlurmState::Unknown ? "vanished from Slurm (" + st.reason + ")"
                                                                 : "ended " + st.rawState + " (exit " + st.exitCode + ")";
        const Submitted failed = job;
        inFlight.erase(inFlight.begin() + static_cast<std::ptrdiff_t>(k));
        throw SlurmError("slurm job " + failed.jobId + " (run " + std::to_string(failed.index) + ", " +
                         failed.dir.string() + ") " + what + (why.empty() ? "" : ": " + why));
      }
    }
  } catch (...) {
    cancelAll();
    throw;
  }
}

}  // namespace annulus::jobs
