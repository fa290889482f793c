#include "annulus/core/process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "annulus/core/error.hpp"

extern char** environ;

namespace annulus::process {
namespace {

// argv[0] as a path: itself when it has a '/', else the first executable of that name on PATH.
std::optional<std::string> resolveProgram(const std::string& program) {
  if (program.find('/') != std::string::npos) return program;
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/bin:/bin");
  std::string d;
  while (std::getline(dirs, d, ':'))
    if (!d.empty() && access((d + "/" + program).c_str(), X_OK) == 0) return d + "/" + program;
  return std::nullopt;
}

std::string nameOf(const std::string& entry) { return entry.substr(0, entry.find('=')); }

// This process's environment with `overrides` (NAME=VALUE) replacing or extending it.
std::vector<std::string> mergedEnvironment(const std::vector<std::string>& overrides) {
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) {
    const std::string entry(*e);
    const bool replaced =
        std::any_of(overrides.begin(), overrides.end(),
                    [&](const std::string& o) { return nameOf(o) == nameOf(entry); });
    if (!replaced) env.push_back(entry);
  }
  env.insert(env.end(), overrides.begin(), overrides.end());
  return env;
}

// fork + exec with the three standard descriptors given; -1 (errno set) when fork fails.
pid_t spawn(const std::string& program, const std::vector<std::string>& argv,
            const std::vector<std::string>& env, int inFd, int outFd, int errFd) {
  std::vector<char*> args, envp;
  args.push_back(const_cast<char*>(program.c_str()));
  for (std::size_t i = 1; i < argv.size(); ++i) args.push_back(const_cast<char*>(argv[i].c_str()));
  args.push_back(nullptr);
  for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  const std::string failed = "error: cannot execute " + program + "\n";
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // the parent died before prctl took effect
    dup2(inFd, STDIN_FILENO);
    dup2(outFd, STDOUT_FILENO);
    dup2(errFd, STDERR_FILENO);
    execve(args[0], args.data(), envp.data());
    (void)!write(STDERR_FILENO, failed.data(), failed.size());
    _exit(127);
  }
  return pid;
}

void closeAll(std::initializer_list<int> fds) {
  for (int fd : fds)
    if (fd >= 0) close(fd);
}

}  // namespace

std::string selfExecutable() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("annulus") : p.string();
}

pid_t startChild(const ChildSpec& spec) {
  if (spec.argv.empty()) throw std::runtime_error("no command to start");
  const auto program = resolveProgram(spec.argv[0]);
  if (!program) throw std::runtime_error("'" + spec.argv[0] + "' is not found on PATH");
  const std::vector<std::string> env = mergedEnvironment(spec.env);
  const int outFd = open(spec.stdoutPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int errFd = open(spec.stderrPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int inFd = open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (outFd < 0 || errFd < 0 || inFd < 0) {
    const std::string why = std::strerror(errno);
    closeAll({outFd, errFd, inFd});
    throw std::runtime_error("cannot open " + spec.stdoutPath + " and " + spec.stderrPath + ": " +
                             why);
  }
  const pid_t pid = spawn(*program, spec.argv, env, inFd, outFd, errFd);
  const int forkErrno = errno;
  closeAll({outFd, errFd, inFd});
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(forkErrno));
  return pid;
}

std::string ChildExit::describe() const {
  return exited ? "exit " + std::to_string(exitCode) : "killed by signal " + std::to_string(signal);
}

ChildExit waitForAnyChild() {
  int status = 0;
  pid_t pid = -1;
  while ((pid = waitpid(-1, &status, 0)) < 0)
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  ChildExit e;
  e.pid = pid;
  e.exited = WIFEXITED(status);
  e.exitCode = e.exited ? WEXITSTATUS(status) : -1;
  e.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  return e;
}

namespace {

// Reads both pipes until they close or the deadline passes; false when it passed.
bool drainPipes(int outFd, int errFd, double timeout_s, CommandResult& r) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  pollfd fds[2] = {{outFd, POLLIN, 0}, {errFd, POLLIN, 0}};
  int open = 2;
  char buf[4096];
  while (open > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    const int n = poll(fds, 2, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (n < 0 && errno != EINTR) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t got = read(fds[i].fd, buf, sizeof buf);
      if (got > 0) {
        (i == 0 ? r.out : r.err).append(buf, static_cast<std::size_t>(got));
      } else if (got == 0 || (errno != EINTR && errno != EAGAIN)) {
        fds[i].fd = -1;
        --open;
      }
    }
  }
  return true;
}

}  // namespace

CommandResult runCommand(const std::vector<std::string>& argv, const std::vector<std::string>& env,
                         double timeout_s) {
  CommandResult r;
  if (argv.empty()) {
    r.err = "no command";
    return r;
  }
  const auto program = resolveProgram(argv[0]);
  if (!program) {
    r.err = "'" + argv[0] + "' is not installed (not found on PATH)";
    return r;
  }
  int outPipe[2] = {-1, -1}, errPipe[2] = {-1, -1};
  const int inFd = open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (inFd < 0 || pipe2(outPipe, O_CLOEXEC) != 0 || pipe2(errPipe, O_CLOEXEC) != 0) {
    r.err = std::string("pipe: ") + std::strerror(errno);
    closeAll({inFd, outPipe[0], outPipe[1], errPipe[0], errPipe[1]});
    return r;
  }
  const pid_t pid = spawn(*program, argv, mergedEnvironment(env), inFd, outPipe[1], errPipe[1]);
  const int forkErrno = errno;
  closeAll({inFd, outPipe[1], errPipe[1]});
  if (pid < 0) {
    closeAll({outPipe[0], errPipe[0]});
    r.err = std::string("fork: ") + std::strerror(forkErrno);
    return r;
  }
  const bool finished = drainPipes(outPipe[0], errPipe[0], timeout_s, r);
  closeAll({outPipe[0], errPipe[0]});
  if (!finished) kill(pid, SIGKILL);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!finished) {
    r.exitCode = -1;
    r.err +=
        "\n" + argv[0] + " did not finish within " + formatNumber(timeout_s) + " s and was killed";
  } else {
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  return r;
}

}  // namespace annulus::process
