#pragma once
// Durable store of recomputation jobs: embedded SQLite in WAL mode under the data directory.
// Every job, its state history and its result are rows; nothing lives only in memory, so a
// kill -9 loses nothing (docs/design.md "Service"; issue: Recomputation jobs).
#include <cstdint>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

struct sqlite3;

namespace annulus::jobs {

enum class JobState { Queued, Running, Succeeded, Failed, Cancelled };
const char* toString(JobState s);
std::optional<JobState> parseJobState(const std::string& s);
bool isTerminal(JobState s);

struct JobRecord {
  std::string id;         // "recomputations/{id}" uses this id
  std::string requestId;  // client's idempotency key (may be empty)
  JobState state = JobState::Queued;
  std::string specJson;     // what to run (scenario, fidelity, model point), as submitted
  std::string resultJson;   // summary when done
  std::string partialJson;  // latest partial figures while running
  std::string error;        // failure reason (the solver's message)
  double progress = 0.0;    // 0..1
  double eta_s = -1.0;      // < 0 unknown
  int attempts = 0;         // times it has been started
  bool cancelRequested = false;
  std::int64_t createdAt_ms = 0, updatedAt_ms = 0, startedAt_ms = 0, finishedAt_ms = 0;
};

struct StateChange {
  JobState state;
  std::int64_t at_ms;
  std::string message;
};

// Thrown when the store cannot be opened or used: the message says which file and why
// (corrupt, locked by another process, not writable), for a clear error at start-up.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class JobStore {
 public:
  // Opens (creating if needed) the database file; checks its integrity and schema.
  explicit JobStore(const std::string& path, int busyTimeout_ms = 2000);
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  // Creates a QUEUED job. With a non-empty requestId already used, returns the existing job
  // instead (idempotent retry) and sets *created = false.
  JobRecord create(const std::string& specJson, const std::string& requestId,
                   bool* created = nullptr);
  std::optional<JobRecord> get(const std::string& id) const;
  std::optional<JobRecord> findByRequestId(const std::string& requestId) const;
  // Newest first; pageToken is opaque (empty for the first page); *nextToken empty at the end.
  std::vector<JobRecord> list(std::optional<JobState> filter, int pageSize,
                              const std::string& pageToken, std::string* nextToken) const;
  std::vector<StateChange> history(const std::string& id) const;
  int count(JobState state) const;

  // QUEUED -> RUNNING (attempts + 1). False if the job is not QUEUED (e.g. cancelled meanwhile).
  bool markRunning(const std::string& id);
  void updateProgress(const std::string& id, double progress, double eta_s,
                      const std::string& partialJson);
  // RUNNING -> terminal. False if it was not running.
  bool finish(const std::string& id, JobState terminal, const std::string& resultJson,
              const std::string& error);
  // QUEUED -> CANCELLED at once; RUNNING -> cancel requested (the worker ends it). False when
  // already terminal. *immediate tells which.
  bool requestCancel(const std::string& id, bool* immediate = nullptr);
  // After a restart: every RUNNING job goes back to QUEUED (its attempt count kept, so the
  // next start counts as a retry); returns the ids of all QUEUED jobs, oldest first.
  std::vector<std::string> recover();
  std::vector<std::string> queuedIds() const;  // oldest first

  const std::string& path() const { return path_; }

 private:
  void exec(const std::string& sql) const;
  void addHistory(const std::string& id, JobState s, const std::string& message);
  std::string path_;
  sqlite3* db_ = nullptr;
  int lockFd_ = -1;
  mutable std::mutex mu_;
};

std::int64_t nowMillis();

}  // namespace annulus::jobs
