#pragma once
// WatchRecomputation streams on one shared notifier thread: it reads each watched job from the
// store every `period` (or at once when notified of a change) and writes the ones that changed.
// A watch costs a few hundred bytes, not an OS thread; 2,000 idle watches cost no CPU beyond
// 2,000 store reads per period.
#include <grpcpp/support/server_callback.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <list>
#include <mutex>
#include <string>
#include <thread>

#include "annulus/v1/recomputation.pb.h"
#include "jobs/job_store.hpp"

namespace annulus::server {

class WatchHub {
 public:
  using ToProto = std::function<void(const jobs::JobRecord&, v1::Recomputation*)>;
  WatchHub(jobs::JobStore& store, ToProto toProto,
           std::chrono::milliseconds period = std::chrono::milliseconds(200));
  ~WatchHub();
  WatchHub(const WatchHub&) = delete;
  WatchHub& operator=(const WatchHub&) = delete;

  // A reactor that writes job `id` on each change until it ends (then OK), the client goes away,
  // or the hub shuts down (then UNAVAILABLE). `onDone` runs once the call is over.
  grpc::ServerWriteReactor<v1::Recomputation>* open(const std::string& id,
                                                    std::function<void()> onDone);
  // Wakes the notifier now (a job changed).
  void notify();
  // Ends every watch with UNAVAILABLE and stops the thread; later opens are refused. Idempotent.
  void shutdown();
  int watching() const;

 private:
  class Watch;
  void loop();
  void tick();  // with mutex_ held

  jobs::JobStore& store_;
  ToProto toProto_;
  std::chrono::milliseconds period_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::list<Watch*> watches_;
  bool stopping_ = false, notified_ = false;
  std::thread thread_;
};

}  // namespace annulus::server
