#include "server/watch_hub.hpp"

namespace annulus::server {

// Every member is guarded by the hub's mutex; gRPC runs the reactions (OnWriteDone, OnCancel,
// OnDone) on its own threads, never inline from StartWrite or Finish.
class WatchHub::Watch final : public grpc::ServerWriteReactor<v1::Recomputation> {
 public:
  Watch(WatchHub& hub, std::string id, std::function<void()> onDone)
      : hub_(hub), id_(std::move(id)), onDone_(std::move(onDone)) {}

  void OnWriteDone(bool ok) override {
    std::lock_guard lock(hub_.mutex_);
    writing_ = false;
    if (!ok) finishLocked(grpc::Status::CANCELLED);
    hub_.notified_ = true;  // the job may have moved on while the write was in flight
    hub_.cv_.notify_all();
  }
  void OnCancel() override {
    std::lock_guard lock(hub_.mutex_);
    finishLocked(grpc::Status::CANCELLED);
  }
  void OnDone() override {
    {
      std::lock_guard lock(hub_.mutex_);
      hub_.watches_.remove(this);
    }
    if (onDone_) onDone_();
    delete this;
  }

  // With the hub's mutex held.
  void finishLocked(const grpc::Status& status) {
    if (finished_) return;
    finished_ = true;
    Finish(status);
  }
  void pollLocked() {
    if (finished_ || writing_) return;
    const std::optional<jobs::JobRecord> r = hub_.store_.get(id_);
    if (!r) return finishLocked({grpc::StatusCode::NOT_FOUND, "recomputation vanished"});
    msg_.Clear();
    hub_.toProto_(*r, &msg_);
    std::string now = msg_.SerializeAsString();
    if (now != last_) {
      last_ = std::move(now);
      writing_ = true;
      StartWrite(&msg_);
      return;
    }
    if (jobs::isTerminal(r->state)) finishLocked(grpc::Status::OK);
  }

 private:
  WatchHub& hub_;
  std::string id_;
  std::function<void()> onDone_;
  v1::Recomputation msg_;
  std::string last_;
  bool writing_ = false, finished_ = false;
};

namespace {
class Refusal final : public grpc::ServerWriteReactor<v1::Recomputation> {
 public:
  explicit Refusal(const grpc::Status& s) { Finish(s); }
  void OnDone() override { delete this; }
};
}  // namespace

WatchHub::WatchHub(jobs::JobStore& store, ToProto toProto, std::chrono::milliseconds period)
    : store_(store), toProto_(std::move(toProto)), period_(period) {
  thread_ = std::thread([this] { loop(); });
}

WatchHub::~WatchHub() { shutdown(); }

grpc::ServerWriteReactor<v1::Recomputation>* WatchHub::open(const std::string& id,
                                                            std::function<void()> onDone) {
  std::lock_guard lock(mutex_);
  if (stopping_) {
    if (onDone) onDone();
    return new Refusal({grpc::StatusCode::UNAVAILABLE, "the server is stopping"});
  }
  auto* w = new Watch(*this, id, std::move(onDone));
  watches_.push_back(w);
  w->pollLocked();  // the first state goes out at once
  return w;
}

void WatchHub::notify() {
  std::lock_guard lock(mutex_);
  notified_ = true;
  cv_.notify_all();
}

void WatchHub::tick() {
  for (Watch* w : watches_) w->pollLocked();
}

void WatchHub::loop() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    cv_.wait_for(lock, period_, [this] { return stopping_ || notified_; });
    if (stopping_) break;
    notified_ = false;
    tick();
  }
}

void WatchHub::shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (!stopping_) {
      stopping_ = true;
      for (Watch* w : watches_)
        w->finishLocked({grpc::StatusCode::UNAVAILABLE, "the server is stopping"});
    }
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

int WatchHub::watching() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(watches_.size());
}

}  // namespace annulus::server
