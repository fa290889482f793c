#pragma once
// Worker pool over the durable job store: a bounded queue (full -> QueueFull, mapped to
// RESOURCE_EXHAUSTED), cancellation tokens the solver polls every step, progress written to the
// store, and recovery of queued / interrupted jobs at start-up.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "jobs/job_store.hpp"

namespace annulus::jobs {

class QueueFull : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JobContext {
  std::function<void(double progress, double eta_s, const std::string& partialJson)> progress;
  std::function<bool()> cancelled;  // poll every solver step
};

struct JobOutcome {
  bool ok = false;
  std::string resultJson;
  std::string error;  // the solver's message when !ok
};

using JobRunner = std::function<JobOutcome(const JobRecord& job, JobContext& ctx)>;

struct QueueOptions {
  int workers = 1;
  int capacity = 16;  // queued (not yet running) jobs
  // Nice value of the worker threads (and of the solver threads they start): prediction traffic
  // on the same machine keeps priority over recomputations. 0 = unchanged.
  int niceness = 10;
  // Seen on every state change (for metrics); called outside the queue's lock.
  std::function<void(const JobRecord&)> onStateChange;
};

class JobQueue {
 public:
  JobQueue(JobStore& store, JobRunner runner, QueueOptions options);
  ~JobQueue();

  // Re-queues interrupted jobs (store.recover()) and starts the workers.
  void start();
  // Stops accepting, tells running jobs to stop, joins the workers. Interrupted jobs stay
  // RUNNING in the store, so the next start() re-queues them: nothing is lost.
  void shutdown();

  // Creates (or, for a reused requestId, returns) the job. Throws QueueFull when full.
  JobRecord submit(const std::string& specJson, const std::string& requestId,
                   bool* created = nullptr);
  // False when the job is unknown or already finished.
  bool cancel(const std::string& id);

  int queued() const;
  int running() const;
  int capacity() const { return options_.capacity; }

 private:
  void workerLoop();
  void notify(const std::string& id);

  JobStore& store_;
  JobRunner runner_;
  QueueOptions options_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::string> pending_;
  std::map<std::string, std::shared_ptr<std::atomic<bool>>> cancelFlags_;  // running jobs
  std::vector<std::thread> threads_;
  std::atomic<bool> stopping_{false};
  bool started_ = false;
};

}  // namespace annulus::jobs
