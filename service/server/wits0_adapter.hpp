#pragma once
// The WITS0 adapter (docs/interfaces.md "WITS0 adapter"): a TCP client to the rig EDR's WITS port
// (reconnecting with backoff) or a listener accepting one EDR at a time. Bytes in are decoded
// by the engine codec, each packet goes through the engine telemetry pipeline (the same one as
// StreamAdvisories), and one advice packet per advisory goes back. This file only moves bytes.
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "annulus/telemetry/wits0.hpp"
#include "server/model_store.hpp"
#include "server/wits0_config.hpp"

namespace annulus::server {

class Metrics;

class Wits0Adapter {
 public:
  // `well`: the server's well (config key `well:`), or null.
  Wits0Adapter(Wits0Config config, ModelStore& store, Metrics& metrics,
               std::shared_ptr<const well::Well> well = nullptr);
  ~Wits0Adapter();  // stops and joins
  Wits0Adapter(const Wits0Adapter&) = delete;
  Wits0Adapter& operator=(const Wits0Adapter&) = delete;

  bool connected() const { return connected_.load(); }
  std::uint64_t reconnects() const { return reconnects_.load(); }
  std::uint64_t packets() const { return packets_.load(); }
  int listenPort() const { return listenPort_.load(); }  // listen mode, once bound

 private:
  void run();
  void serve(int fd);  // one connection until it closes or the adapter stops
  int connectOnce();   // client mode: a connected socket or -1

  Wits0Config config_;
  ModelStore& store_;
  Metrics& metrics_;
  telemetry::Wits0Map map_;
  std::shared_ptr<const well::Well> well_;
  std::optional<telemetry::Pipeline> pipeline_;  // one stream across reconnects
  std::atomic<bool> stop_{false}, connected_{false};
  std::atomic<std::uint64_t> reconnects_{0}, packets_{0};
  std::atomic<int> listenPort_{0};
  int listenFd_ = -1;
  std::thread thread_;
};

}  // namespace annulus::server
