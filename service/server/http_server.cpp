#include "server/http_server.hpp"

#include <CivetServer.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <prometheus/text_serializer.h>
#include <sys/socket.h>
#include <unistd.h>

#include <functional>
#include <stdexcept>
#include <vector>

namespace annulus::server {

class MetricsHttpServer::Handler : public CivetHandler {
 public:
  Handler(std::string contentType, std::function<std::string()> body)
      : contentType_(std::move(contentType)), body_(std::move(body)) {}
  bool handleGet(CivetServer*, mg_connection* conn) override {
    const std::string body = body_();
    mg_printf(conn,
              "HTTP/1.1 200 OK\r\nContent-Type: %s\r\nContent-Length: %zu\r\n"
              "Cache-Control: no-store\r\nConnection: close\r\n\r\n",
              contentType_.c_str(), body.size());
    mg_write(conn, body.data(), body.size());
    return true;
  }

 private:
  std::string contentType_;
  std::function<std::string()> body_;
};

MetricsHttpServer::MetricsHttpServer(const std::string& address,
                                     std::shared_ptr<prometheus::Registry> registry,
                                     double samplePeriod_s, const WellBoard* wells)
    : address_(address), registry_(std::move(registry)), history_(registry_) {
  metricsHandler_ = std::make_unique<Handler>("text/plain; version=0.0.4; charset=utf-8", [this] {
    prometheus::TextSerializer serializer;
    return serializer.Serialize(registry_->Collect());
  });
  pageHandler_ =
      std::make_unique<Handler>("text/html; charset=utf-8", [] { return dashboardHtml(); });
  apiHandler_ = std::make_unique<Handler>("application/json", [this] { return history_.json(); });
  wellHandler_ = std::make_unique<Handler>("application/json", [wells] {
    return wells ? wells->json() : std::string("{\"well\":null}");
  });
  recomputationsHandler_ = std::make_unique<Handler>("application/json", [this] {
    std::lock_guard lock(sourceMutex_);
    return recomputationSource_ ? recomputationSource_()
                                : std::string(R"({"running":[],"queued":[],"queued_total":0})");
  });
  // Each worker serves one connection at a time, and a client that sends half a request holds
  // its worker until the read times out: enough workers that a few such clients leave the port
  // answering, and a short timeout so that they let go (CivetWeb's default is 30 s).
  const std::vector<std::string> options = {
      "listening_ports",    address,
      "num_threads",        std::to_string(kWorkers),
      "request_timeout_ms", std::to_string(kRequestTimeout_ms),
      "enable_keep_alive",  "no"};
  try {
    civet_ = std::make_unique<CivetServer>(options);
  } catch (const CivetException& e) {
    throw std::runtime_error("metrics http server: cannot listen on " + address + ": " + e.what());
  }
  civet_->addHandler("/metrics", metricsHandler_.get());
  civet_->addHandler("/api/dashboard", apiHandler_.get());
  civet_->addHandler("/api/well", wellHandler_.get());
  civet_->addHandler("/api/recomputations", recomputationsHandler_.get());
  civet_->addHandler("/", pageHandler_.get());
  const std::vector<int> ports = civet_->getListeningPorts();
  port_ = ports.empty() ? 0 : ports.front();
  history_.sample();
  sampler_ = std::thread([this, samplePeriod_s] {
    std::unique_lock lock(stopMutex_);
    while (!stopCv_.wait_for(lock, std::chrono::duration<double>(samplePeriod_s),
                             [this] { return stopping_; })) {
      lock.unlock();
      history_.sample();
      lock.lock();
    }
  });
}

void MetricsHttpServer::setRecomputationSource(std::function<std::string()> source) {
  std::lock_guard lock(sourceMutex_);
  recomputationSource_ = std::move(source);
}

namespace {
// CivetWeb's master thread polls its listening socket in 2 s quanta and only then sees the stop
// flag; a connection wakes it at once, so that shutdown (and every test) does not wait 2 s.
void knock(const std::string& address, int port) {
  std::string host = address.substr(0, address.rfind(':'));
  if (host.empty() || host == "0.0.0.0" ||
      host.find_first_not_of("0123456789.") != std::string::npos)
    host = "127.0.0.1";
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) == 1)
    (void)connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  close(fd);
}
}  // namespace

MetricsHttpServer::~MetricsHttpServer() {
  {
    std::lock_guard lock(stopMutex_);
    stopping_ = true;
  }
  stopCv_.notify_all();
  sampler_.join();
  std::atomic<bool> closed{false};
  std::thread waker([&] {
    while (!closed) {
      knock(address_, port_);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  civet_.reset();
  closed = true;
  waker.join();
}

}  // namespace annulus::server
