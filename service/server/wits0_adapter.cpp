#include "server/wits0_adapter.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>

#include "annulus/core/error.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"
#include "server/metrics.hpp"
#include "server/telemetry_metrics.hpp"

namespace annulus::server {

namespace {

std::pair<std::string, std::string> splitAddress(const std::string& a) {
  const auto c = a.rfind(':');
  if (c == std::string::npos) throw InputError("wits0.address", "'" + a + "' is not host:port");
  return {a.substr(0, c), a.substr(c + 1)};
}

std::int64_t nowUnix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

bool sendAll(int fd, const std::string& s) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
    if (n <= 0) return false;
    off += static_cast<std::size_t>(n);
  }
  return true;
}

telemetry::Wits0Map loadMap(const Wits0Config& c) {
  if (c.map == "default") return telemetry::defaultWits0Map(c.units);
  std::ifstream in(c.map);
  if (!in) throw InputError("wits0.map", "cannot read '" + c.map + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return telemetry::wits0MapFromText(ss.str(), c.units, c.map);
}

}  // namespace

Wits0Adapter::Wits0Adapter(Wits0Config config, ModelStore& store, Metrics& metrics,
                           std::shared_ptr<const well::Well> well)
    : config_(std::move(config)),
      store_(store),
      metrics_(metrics),
      map_(loadMap(config_)),
      well_(std::move(well)) {
  const auto [host, port] = splitAddress(config_.address);
  if (config_.mode == "listen") {
    listenFd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    const int one = 1;
    ::setsockopt(listenFd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(std::stoi(port)));
    if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1 ||
        ::bind(listenFd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::listen(listenFd_, 1) != 0) {
      ::close(listenFd_);
      throw std::runtime_error("wits0: cannot listen on " + config_.address + ": " +
                               std::strerror(errno));
    }
    socklen_t len = sizeof a;
    ::getsockname(listenFd_, reinterpret_cast<sockaddr*>(&a), &len);
    listenPort_ = ntohs(a.sin_port);
  }
  thread_ = std::thread([this] { run(); });
}

Wits0Adapter::~Wits0Adapter() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (listenFd_ >= 0) ::close(listenFd_);
}

int Wits0Adapter::connectOnce() {
  const auto [host, port] = splitAddress(config_.address);
  addrinfo hints{}, *res = nullptr;
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  if (::getaddrinfo(host.c_str(), port.c_str(), &hints, &res) != 0) return -1;
  int fd = -1;
  for (addrinfo* r = res; r && fd < 0; r = r->ai_next) {
    fd = ::socket(r->ai_family, r->ai_socktype, r->ai_protocol);
    if (fd >= 0 && ::connect(fd, r->ai_addr, r->ai_addrlen) != 0) ::close(fd), fd = -1;
  }
  ::freeaddrinfo(res);
  return fd;
}

// The pipeline lives across reconnects: a dropped link is a gap in the same stream.
void Wits0Adapter::run() {
  double backoff_s = config_.reconnectMin_s;
  bool first = true;
  while (!stop_) {
    int fd = -1;
    if (config_.mode == "listen") {
      pollfd p{listenFd_, POLLIN, 0};
      if (::poll(&p, 1, 100) > 0) fd = ::accept(listenFd_, nullptr, nullptr);
    } else {
      fd = connectOnce();
      if (fd < 0) {
        const auto until = std::chrono::steady_clock::now() +
                           std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(backoff_s));
        while (!stop_ && std::chrono::steady_clock::now() < until)
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        backoff_s = std::min(config_.reconnectMax_s, 2.0 * backoff_s);
        continue;
      }
    }
    if (fd < 0) continue;
    if (!first) ++reconnects_;
    first = false;
    backoff_s = config_.reconnectMin_s;
    connected_ = true;
    serve(fd);
    connected_ = false;
    ::close(fd);
  }
}

void Wits0Adapter::serve(int fd) {
  prometheus::Counter& frames = metrics_.telemetryFrames.Add({{"source", "wits0"}});
  RigStateTracker rigState(metrics_.telemetry);
  telemetry::Wits0Decoder decoder;
  if (config_.sendAfterReceive && !sendAll(fd, telemetry::encodeWits0({}))) return;
  char buf[4096];
  while (!stop_) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 100);
    if (r == 0) continue;
    const ssize_t n = r > 0 ? ::recv(fd, buf, sizeof buf, 0) : -1;
    if (n <= 0) return;  // closed or failed: reconnect
    for (const telemetry::Wits0Packet& packet :
         decoder.feed(std::string_view(buf, static_cast<std::size_t>(n)))) {
      ++packets_;
      frames.Increment();
      const auto model = store_.current();
      if (!model) continue;
      if (!pipeline_) {
        // Inputs no channel carries come from the model's base scenario.
        telemetry::StreamSettings settings;
        settings.base = rom::operatingPointOf(model->advisor->model().data().baseScenario);
        settings.well = well_;
        pipeline_.emplace(telemetry::defaultTelemetryConfig(), settings);
      }
      const telemetry::Advisory a =
          pipeline_->process(telemetry::toFrame(packet, map_, nowUnix_ms()), *model->advisor);
      rigState.update(a.rigState);
      metrics_.telemetry.record(a);
      if (a.emitted && !sendAll(fd, telemetry::encodeAdvice(a, config_.advice, config_.units)))
        return;
    }
  }
}

}  // namespace annulus::server
