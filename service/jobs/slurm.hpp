#pragma once
// Slurm as a batch backend (docs/design.md "Deployment"): runs are `annulus` processes submitted
// with sbatch, followed with scontrol, cancelled with scancel; inputs and outputs live in a
// directory shared with the compute nodes. One client serves both the calibration executor
// (`annulus calibrate --executor slurm`) and the server's recomputation jobs
// (recomputation_backend: slurm). No gRPC here; the client tools are run as child processes without
// a shell.
#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "annulus/core/process.hpp"
#include "annulus/rom/calibrate.hpp"

namespace annulus::jobs {

class SlurmError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SlurmConfig {
  std::string sharedDir;      // scripts, inputs, outputs; must be visible on the compute nodes
  std::string annulusBinary;  // the `annulus` executable as the nodes see it; empty: this process's
  std::string partition;      // empty: the cluster's default partition
  std::string slurmConf;      // SLURM_CONF for sbatch/scontrol/scancel; empty: the environment's
  std::string timeLimit;      // sbatch --time (e.g. "02:00:00"); empty: the partition's limit
  int cpusPerTask = 1;
  // The most MPI tasks one recomputation gets (sbatch --ntasks); 1: one `annulus simulate` process.
  int maxTasks = 1;
  double pollInterval_s = 0.5;
  std::vector<std::string> extraSbatchArgs;
};

enum class SlurmState { Pending, Running, Completed, Failed, Cancelled, Unknown };
const char* toString(SlurmState s);

struct SlurmJobStatus {
  SlurmState state = SlurmState::Unknown;
  std::string
      rawState;  // JobState as scontrol prints it (PENDING, RUNNING, COMPLETED, TIMEOUT, ...)
  std::string exitCode;  // "0:0"
  std::string reason;
  int restarts = 0;  // times Slurm started the job again (a requeue, a node failure)
};

// The client tools run as child processes without a shell (annulus/core/process.hpp).
using process::CommandResult;
using process::runCommand;
using process::selfExecutable;

class SlurmClient {
 public:
  // Throws InputError naming the setting when the shared directory is missing or not writable,
  // or the client tools are not installed.
  explicit SlurmClient(SlurmConfig config);

  // sbatch of the script file, as one job of `tasks` tasks (--ntasks, when above 1); returns the
  // job id. SlurmError carries sbatch's message.
  std::string submit(const std::string& scriptPath, const std::string& jobName,
                     const std::string& stdoutPath, const std::string& stderrPath,
                     int tasks = 1) const;
  // sbatch --array=0-(tasks-1)%maxConcurrent; returns the array's job id.
  // With ntasksEach > 1 every array task is an allocation of that many tasks (--ntasks).
  std::string submitArray(const std::string& scriptPath, const std::string& jobName, int tasks,
                          int maxConcurrent, const std::string& outputPattern,
                          int ntasksEach = 1) const;
  // scontrol show job; Unknown when Slurm no longer knows the job (purged after MinJobAge). For an
  // array: Pending/Running while any task is, else the state of its tasks.
  SlurmJobStatus status(const std::string& jobId) const;
  void cancel(const std::string& jobId) const;

  const SlurmConfig& config() const { return config_; }
  std::string annulusBinary() const;

 private:
  std::vector<std::string> env() const;
  std::string sbatch(const std::string& scriptPath, const std::string& jobName,
                     const std::vector<std::string>& extra) const;
  SlurmConfig config_;
};

// `argv` as the job script runs it on `tasks` tasks: itself for one, else under
// `srun --mpi=pmix` (OpenMPI's PMIx support), which starts one MPI rank per task of the allocation.
std::vector<std::string> mpiLaunch(int tasks, int cpusPerTask, std::vector<std::string> argv);

// One recomputation as a Slurm job: `annulus simulate` of the scenario into outDir, on `tasks`
// tasks (mpiLaunch). With checkpointWall_s > 0 the run checkpoints every that many seconds of
// wall time, and when Slurm starts the script again (a requeue, a node failure) with a
// checkpoint in outDir/checkpoint/, it continues with `annulus simulate --resume outDir`; a
// checkpoint that cannot be resumed (exit 2: another engine version, a changed scenario, none
// readable) is removed and the run starts again (docs/checkpoints.md).
struct RecomputationJobScript {
  std::string annulus;  // the binary as the nodes see it
  std::string scenarioPath, outDir, fidelity, fluidModel;
  int tasks = 1, cpusPerTask = 1;
  double checkpointWall_s = 0.0;  // 0: no checkpoints
};
std::string recomputationScriptText(const RecomputationJobScript& j);
void writeRecomputationScript(const std::string& path, const RecomputationJobScript& j);

// The tasks of a recomputation: one MPI rank per fluid strip of the preset-applied scenario, at
// most `maxTasks`; 1 for a dry run or one-way coupling (the strips then run in one process).
int recomputationTasks(int strips, bool twoWay, int maxTasks);

// The last `maxBytes` of a file ("" when it does not exist), for error messages.
std::string fileTail(const std::string& path, std::size_t maxBytes = 2000);

// The most MPI tasks `annulus calibrate --executor slurm --slurm-tasks K` gives one run.
inline constexpr int kMaxCalibrationTasks = 256;

// The job script of a calibration array: task i runs the (i+1)-th directory of `runsFile` with
// `annulus run-backend`, under `srun --mpi=pmix --ntasks=K` when tasks K > 1 (the ranks share
// the run's fluid strips), and records its exit code in the run's directory.
std::string calibrationArrayScriptText(const std::string& runsFile, const std::string& annulus,
                                       const std::string& backend, int tasks, int cpusPerTask);

// Calibration runs as a Slurm job array: task i is `annulus run-backend --backend NAME
// scenario.json --out result.json` in sharedDir/calibration/<scenario hash>/, at most `maxInFlight`
// at a time (--array=0-(n-1)%maxInFlight); completion is read from each task's exit_code file.
// With tasks K > 1 every array task is an allocation of K tasks (sbatch --ntasks=K) and the run
// is started on all of them (srun --mpi=pmix): one MPI rank per task, the strips shared as in
// `mpirun -np K annulus simulate`, the same figures as one process.
// The backend is the same code as local execution, so results are the same numbers. A failed job
// cancels the others and throws with the job's own error output.
class SlurmExecutor final : public rom::Executor {
 public:
  SlurmExecutor(const SlurmClient& client, std::string backendName, int maxInFlight,
                std::function<void(const std::string&)> log = {}, int tasks = 1);
  void execute(const std::vector<Scenario>& runs,
               const std::function<void(std::size_t, const rom::RunResult&)>& onDone) override;

 private:
  // Polls the run directories until every task recorded its exit code; throws for a failed task
  // or an array that ended with tasks unrecorded.
  void waitForArray(const std::string& id, const std::vector<std::filesystem::path>& dirs,
                    const std::filesystem::path& arrayDir,
                    const std::function<void(std::size_t, const rom::RunResult&)>& onDone) const;

  const SlurmClient& client_;
  std::string backend_;
  int maxInFlight_;
  std::function<void(const std::string&)> log_;
  int tasks_ = 1;
};

}  // namespace annulus::jobs
