#pragma once
// Child processes, started without a shell (argv as given, nothing re-parsed): the sweep's points,
// the Slurm client tools. Everything a child needs is prepared before fork, and the child calls
// only async-signal-safe functions until exec (a multi-threaded server forks too).
#include <sys/types.h>

#include <string>
#include <vector>

namespace annulus::process {

// Path of the running executable (/proc/self/exe; "annulus" when unreadable).
std::string selfExecutable();

// A child to start: argv[0] is a path or a program looked up on PATH; `env` entries NAME=VALUE
// replace or extend this process's environment. stdin is /dev/null.
struct ChildSpec {
  std::vector<std::string> argv;
  std::vector<std::string> env;
  std::string stdoutPath;  // stdout and stderr go to these files (created or truncated)
  std::string stderrPath;
};

// Starts the child and returns at once. It is sent SIGTERM when the thread that started it
// ends (a killed parent leaves no runs behind). Throws std::runtime_error saying why it could
// not start (program not found, a log file not writable, fork failed).
pid_t startChild(const ChildSpec& spec);

// How a child ended.
struct ChildExit {
  pid_t pid = -1;
  bool exited = false;  // exited normally with exitCode; otherwise killed by `signal`
  int exitCode = -1;
  int signal = 0;
  std::string describe() const;  // "exit 3" | "killed by signal 9"
};
// Waits for any child of this process to end (interruptions retried). Throws std::runtime_error
// when there is none to wait for.
ChildExit waitForAnyChild();

// Output of a child run to its end.
struct CommandResult {
  int exitCode = -1;  // -1: could not be started, or was killed
  std::string out;
  std::string err;
};
// Runs argv to its end with stdout and stderr captured; kills it after `timeout_s` (exitCode -1,
// err says so). A program not on PATH gives exitCode -1 and err "'NAME' is not installed ...".
CommandResult runCommand(const std::vector<std::string>& argv, const std::vector<std::string>& env,
                         double timeout_s);

}  // namespace annulus::process
