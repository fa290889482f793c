#include "jobs/job_queue.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <exception>

namespace annulus::jobs {

JobQueue::JobQueue(JobStore& store, JobRunner runner, QueueOptions options)
    : store_(store), runner_(std::move(runner)), options_(std::move(options)) {
  if (options_.workers < 1) options_.workers = 1;
  if (options_.capacity < 1) options_.capacity = 1;
}

JobQueue::~JobQueue() { shutdown(); }

void JobQueue::start() {
  std::lock_guard lock(mu_);
  if (started_) return;
  started_ = true;
  for (const std::string& id : store_.recover()) pending_.push_back(id);
  for (int i = 0; i < options_.workers; ++i)
    threads_.emplace_back([this] {
      // Linux: per-thread nice; threads this one creates (the solver's OpenMP team) inherit it.
      if (options_.niceness != 0)
        (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), options_.niceness);
      workerLoop();
    });
}

void JobQueue::shutdown() {
  {
    std::lock_guard lock(mu_);
    if (stopping_) return;
    stopping_ = true;
    for (auto& [id, flag] : cancelFlags_) flag->store(true);
  }
  cv_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

JobRecord JobQueue::submit(const std::string& specJson, const std::string& requestId,
                           bool* created) {
  bool isNew = false;
  JobRecord rec;
  {
    std::lock_guard lock(mu_);
    if (stopping_) throw QueueFull("server is shutting down");
    // An idempotent retry of an existing job is answered even when the queue is full.
    if (auto existing = store_.findByRequestId(requestId)) {
      if (created) *created = false;
      return *existing;
    }
    if (static_cast<int>(pending_.size()) >= options_.capacity)
      throw QueueFull("recomputation queue is full (" + std::to_string(options_.capacity) +
                      " queued); retry later");
    rec = store_.create(specJson, requestId, &isNew);
    if (isNew) pending_.push_back(rec.id);
  }
  if (created) *created = isNew;
  if (isNew) {
    cv_.notify_one();
    notify(rec.id);
  }
  return rec;
}

bool JobQueue::cancel(const std::string& id) {
  bool immediate = false;
  bool ok = false;
  {
    std::lock_guard lock(mu_);
    ok = store_.requestCancel(id, &immediate);
    if (ok && immediate) {
      for (auto it = pending_.begin(); it != pending_.end(); ++it)
        if (*it == id) {
          pending_.erase(it);
          break;
        }
    } else if (ok) {
      auto f = cancelFlags_.find(id);
      if (f != cancelFlags_.end()) f->second->store(true);
    }
  }
  if (ok && immediate) notify(id);
  return ok;
}

int JobQueue::queued() const {
  std::lock_guard lock(mu_);
  return static_cast<int>(pending_.size());
}

int JobQueue::running() const {
  std::lock_guard lock(mu_);
  return static_cast<int>(cancelFlags_.size());
}

void JobQueue::notify(const std::string& id) {
  if (!options_.onStateChange) return;
  if (auto r = store_.get(id)) options_.onStateChange(*r);
}

void JobQueue::workerLoop() {
  for (;;) {
    std::string id;
    std::shared_ptr<std::atomic<bool>> flag;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !pending_.empty(); });
      if (stopping_) return;
      id = pending_.front();
      pending_.pop_front();
      if (!store_.markRunning(id)) continue;  // cancelled meanwhile
      flag = std::make_shared<std::atomic<bool>>(false);
      cancelFlags_[id] = flag;
    }
    notify(id);
    const std::optional<JobRecord> job = store_.get(id);
    JobContext ctx;
    ctx.progress = [&](double p, double eta, const std::string& partial) {
      store_.updateProgress(id, p, eta, partial);
    };
    ctx.cancelled = [flag] { return flag->load(); };
    JobOutcome outcome;
    try {
      outcome = runner_(*job, ctx);
    } catch (const std::exception& e) {
      outcome = {false, "", e.what()};
    } catch (...) {
      outcome = {false, "", "unknown error in the solver"};
    }
    bool shuttingDown = false;
    {
      std::lock_guard lock(mu_);
      cancelFlags_.erase(id);
      shuttingDown = stopping_;
    }
    const std::optional<JobRecord> now = store_.get(id);
    const bool cancelRequested = now && now->cancelRequested;
    if (cancelRequested) {
      store_.finish(id, JobState::Cancelled, "", "cancelled");
    } else if (shuttingDown && !outcome.ok) {
      // Interrupted by shutdown: leave it RUNNING; the next start re-queues it.
      continue;
    } else {
      store_.finish(id, outcome.ok ? JobState::Succeeded : JobState::Failed, outcome.resultJson,
                    outcome.ok ? "" : outcome.error);
    }
    notify(id);
  }
}

}  // namespace annulus::jobs
