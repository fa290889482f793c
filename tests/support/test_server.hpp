#pragma once
// The in-process test server's setup shared by the gRPC integration tests: its config (loopback
// ports chosen by the kernel, a fresh data directory, the analytic fixture model, open calls),
// channels and deadlines, the BadRequest field violations of a failed status, and an HTTP GET on
// the metrics port.
#include <arpa/inet.h>
#include <grpcpp/grpcpp.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "server/server.hpp"
#include "support/test_helpers.hpp"

namespace annulus::test {

// A TEST FIXTURE calibrated on an analytic case (not the shipped model).
inline std::string fixtureModelPath() {
  return std::string(ANNULUS_SOURCE_DIR) + "/tests/fixtures/analytic-model.json";
}

// A server on 127.0.0.1:0 (gRPC and metrics), data in dataDir, serving `model` (none when empty),
// with the field-strategy rules and open calls: the token checks have tests of their own (and the
// default is secure).
inline server::ServerConfig testServerConfig(const std::string& dataDir,
                                             const std::string& model = fixtureModelPath()) {
  server::ServerConfig c;
  c.listenAddress = "127.0.0.1:0";
  c.metricsAddress = "127.0.0.1:0";
  c.modelPath = model;
  c.dataDir = dataDir;
  c.rulesPath = std::string(ANNULUS_SOURCE_DIR) + "/models/advisory/field-strategies.yaml";
  c.auth = server::AuthMode::None;
  return c;
}

inline std::shared_ptr<grpc::Channel> channelTo(const server::Server& s) {
  return grpc::CreateChannel(s.grpcTarget(), grpc::InsecureChannelCredentials());
}

inline void withDeadline(grpc::ClientContext& ctx, double seconds) {
  ctx.set_deadline(std::chrono::system_clock::now() +
                   std::chrono::milliseconds(static_cast<int>(seconds * 1000)));
}

// The field violations of a failed status (google.rpc.BadRequest in grpc-status-details-bin).
inline std::vector<google::rpc::BadRequest::FieldViolation> fieldViolations(const grpc::Status& s) {
  std::vector<google::rpc::BadRequest::FieldViolation> out;
  google::rpc::Status details;
  if (!details.ParseFromString(s.error_details())) return out;
  for (const auto& any : details.details()) {
    google::rpc::BadRequest br;
    if (any.UnpackTo(&br))
      for (const auto& v : br.field_violations()) out.push_back(v);
  }
  return out;
}

inline std::vector<std::string> violatedFields(const grpc::Status& s) {
  std::vector<std::string> fields;
  for (const auto& v : fieldViolations(s)) fields.push_back(v.field());
  return fields;
}

inline bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// A TCP connection to a loopback port with a 5 s receive timeout; -1 when refused.
inline int connectLoopback(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Minimal HTTP/1.1 GET on loopback; returns the body ("" on failure).
inline std::string httpGet(int port, const std::string& path) {
  const int fd = connectLoopback(port);
  if (fd < 0) return {};
  const std::string req =
      "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  (void)!write(fd, req.data(), req.size());
  std::string resp;
  char buf[65536];
  for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;)
    resp.append(buf, static_cast<std::size_t>(n));
  close(fd);
  const auto split = resp.find("\r\n\r\n");
  return split == std::string::npos ? std::string{} : resp.substr(split + 4);
}

}  // namespace annulus::test
