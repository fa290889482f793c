#pragma once
// Model reloads run here, on one thread of their own, never on a gRPC thread: reading and
// validating a model file takes milliseconds to seconds, and a gRPC thread held that long stalls
// Predict, health checks and new connections. At most `capacity` reloads wait; more are refused.
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>

namespace annulus::server {

class ReloadWorker {
 public:
  struct Task {
    std::function<void()> run;      // on the worker thread
    std::function<void()> abandon;  // instead of run, when the worker stops first
  };
  explicit ReloadWorker(std::size_t capacity = 4);
  ~ReloadWorker();
  ReloadWorker(const ReloadWorker&) = delete;
  ReloadWorker& operator=(const ReloadWorker&) = delete;

  // False when `capacity` tasks already wait or the worker has stopped.
  bool post(Task task);
  // Lets the task that runs finish, abandons those that wait, joins the thread. Idempotent.
  void shutdown();

 private:
  void loop();
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Task> tasks_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace annulus::server
