#pragma once
// Per-client limits on long-lived calls (telemetry streams, recomputation watches): one client
// must not take every slot of the server. A client is its address without the port, as gRPC
// reports the peer ("ipv4:127.0.0.1:53122" -> "ipv4:127.0.0.1").
#include <map>
#include <mutex>
#include <string>
#include <unordered_map>

namespace annulus::server {

std::string clientOf(const std::string& peer);

class ClientLimiter {
 public:
  enum class Kind { Stream, Watch };
  struct Limits {
    int streamsPerClient = 8;
    int watchesPerClient = 16;
    int watchesTotal = 256;
  };
  explicit ClientLimiter(Limits limits) : limits_(limits) {}

  // Takes a slot of `kind` for the call identified by `call` (its server context) from `peer`;
  // false when the client, or the server as a whole, is at its limit. The slot is given back by
  // release(call) when the call ends (server/interceptors.hpp calls it for every call).
  bool acquire(const void* call, Kind kind, const std::string& peer);
  void release(const void* call);
  int inUse(Kind kind) const;

 private:
  struct Slot {
    Kind kind;
    std::string client;
  };
  Limits limits_;
  mutable std::mutex mutex_;
  std::unordered_map<const void*, Slot> slots_;
  std::map<std::pair<int, std::string>, int> perClient_;
  int total_[2] = {0, 0};
};

}  // namespace annulus::server
