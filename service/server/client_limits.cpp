#include "server/client_limits.hpp"

namespace annulus::server {

std::string clientOf(const std::string& peer) {
  // "ipv4:1.2.3.4:port", "ipv6:[::1]:port", "unix:/path": drop what follows the last ':' when it
  // is a port number.
  const auto colon = peer.rfind(':');
  if (colon == std::string::npos || colon + 1 >= peer.size()) return peer;
  for (std::size_t i = colon + 1; i < peer.size(); ++i)
    if (peer[i] < '0' || peer[i] > '9') return peer;
  return peer.substr(0, colon);
}

bool ClientLimiter::acquire(const void* call, Kind kind, const std::string& peer) {
  const std::string client = clientOf(peer);
  const int k = static_cast<int>(kind);
  const int perClientLimit =
      kind == Kind::Stream ? limits_.streamsPerClient : limits_.watchesPerClient;
  std::lock_guard lock(mutex_);
  int& mine = perClient_[{k, client}];
  if (mine >= perClientLimit || (kind == Kind::Watch && total_[k] >= limits_.watchesTotal)) {
    if (mine == 0) perClient_.erase({k, client});
    return false;
  }
  ++mine;
  ++total_[k];
  slots_[call] = {kind, client};
  return true;
}

void ClientLimiter::release(const void* call) {
  std::lock_guard lock(mutex_);
  const auto it = slots_.find(call);
  if (it == slots_.end()) return;
  const int k = static_cast<int>(it->second.kind);
  const auto pc = perClient_.find({k, it->second.client});
  if (pc != perClient_.end() && --pc->second <= 0) perClient_.erase(pc);
  --total_[k];
  slots_.erase(it);
}

int ClientLimiter::inUse(Kind kind) const {
  std::lock_guard lock(mutex_);
  return total_[static_cast<int>(kind)];
}

}  // namespace annulus::server
