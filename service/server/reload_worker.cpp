#include "server/reload_worker.hpp"

namespace annulus::server {

ReloadWorker::ReloadWorker(std::size_t capacity) : capacity_(capacity) {
  thread_ = std::thread([this] { loop(); });
}

ReloadWorker::~ReloadWorker() { shutdown(); }

bool ReloadWorker::post(Task task) {
  std::lock_guard lock(mutex_);
  if (stopping_ || tasks_.size() >= capacity_) return false;
  tasks_.push_back(std::move(task));
  cv_.notify_one();
  return true;
}

void ReloadWorker::loop() {
  for (;;) {
    Task task;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stopping_ || !tasks_.empty(); });
      if (stopping_) return;
      task = std::move(tasks_.front());
      tasks_.pop_front();
    }
    task.run();
  }
}

void ReloadWorker::shutdown() {
  std::deque<Task> left;
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
    left.swap(tasks_);
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  for (Task& t : left)
    if (t.abandon) t.abandon();
}

}  // namespace annulus::server
