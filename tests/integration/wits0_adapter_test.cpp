// The WITS0 adapter against a fake EDR over loopback TCP: record 01 packets from a drilling
// sequence, header lines, garbage, packets split across writes, a packet cut short, and a dropped
// connection. The adapter reconnects, loses no complete packet, and its advice packets parse.
#include "server/wits0_adapter.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <prometheus/text_serializer.h>
#include <sys/socket.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "annulus/telemetry/wits0.hpp"
#include "server/metrics.hpp"
#include "server/model_store.hpp"
#include "server/server.hpp"

namespace annulus::server {
namespace {

const std::string kModel = std::string(ANNULUS_SOURCE_DIR) + "/models/slimhole-76mm/model.json";

std::string record01(int i) {
  char b[512];
  std::snprintf(b, sizeof b,
                "&&\r\n0108%.2f\r\n0110%.2f\r\n011225.0\r\n01144000\r\n01164.0\r\n01180.012\r\n"
                "0120%d\r\n01212000\r\n013050\r\n!!\r\n",
                1500.0 + 0.01 * i, 1500.0 + 0.01 * i, 300 + (i % 3));
  return b;
}

bool sendAll(int fd, const std::string& s) {
  return ::send(fd, s.data(), s.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(s.size());
}

// Reads advice packets from fd until `want` arrived or the deadline passes.
int readAdvice(int fd, telemetry::Wits0Decoder& d, int want,
               std::vector<telemetry::Wits0Packet>& got) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  char buf[4096];
  while (static_cast<int>(got.size()) < want && std::chrono::steady_clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    for (auto& pk : d.feed(std::string_view(buf, static_cast<std::size_t>(n)))) got.push_back(pk);
  }
  return static_cast<int>(got.size());
}

int listenLoopback(int& port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::listen(fd, 4);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  port = ntohs(a.sin_port);
  return fd;
}

TEST(Wits0Adapter, ReconnectsLosesNoCompletePacketAndAnswersEachWithAdvice) {
  ModelStore store;
  store.load(kModel);
  Metrics metrics;
  int port = 0;
  const int lfd = listenLoopback(port);
  std::vector<telemetry::Wits0Packet> advice;
  std::atomic<int> sent{0};
  std::thread edr([&] {
    telemetry::Wits0Decoder d;
    // Connection 1: headers, 30 packets (every third split across two writes), garbage, a
    // packet cut short; then the EDR drops the link.
    int c = ::accept(lfd, nullptr, nullptr);
    sendAll(c, "FAKE-EDR WITS0 v1\r\nstreaming record 01\r\n");
    for (int i = 0; i < 30; ++i) {
      const std::string p = record01(i);
      if (i % 3 == 0) {
        sendAll(c, p.substr(0, 17));
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        sendAll(c, p.substr(17));
      } else {
        sendAll(c, p);
      }
      if (i == 10) sendAll(c, "\x02garbage between packets\r\n&&\r\n01xx\r\n");
      ++sent;
    }
    readAdvice(c, d, 30, advice);
    sendAll(c, "&&\r\n0108 1500\r\n");  // cut short by the drop
    ::close(c);
    // Connection 2 after the adapter reconnects: 30 more.
    c = ::accept(lfd, nullptr, nullptr);
    for (int i = 30; i < 60; ++i) sendAll(c, record01(i)), ++sent;
    readAdvice(c, d, 60, advice);
    ::close(c);
  });
  Wits0Config cfg;
  cfg.enabled = true;
  cfg.address = "127.0.0.1:" + std::to_string(port);
  cfg.reconnectMin_s = 0.05;
  {
    Wits0Adapter adapter(cfg, store, metrics);
    edr.join();
    EXPECT_EQ(sent.load(), 60);
    EXPECT_EQ(adapter.packets(), 60u);  // the garbage-led "&&" and the cut packet never complete
    EXPECT_GE(adapter.reconnects(), 1u);
  }
  ::close(lfd);
  ASSERT_EQ(advice.size(), 60u);
  for (const auto& p : advice) {
    ASSERT_GE(p.items.size(), 4u);
    EXPECT_EQ(p.items[0].code, 141);
    EXPECT_GT(std::stod(p.items[0].value), 0.0);  // predicted torque, kN.m
  }
  bool friction = false;  // after a steady window of 10 drilling frames
  for (const auto& p : advice)
    for (const auto& it : p.items) friction |= it.code == 143;
  EXPECT_TRUE(friction);
}

TEST(Wits0Adapter, ListensForAnEdrAndSendsFirstWhenAsked) {
  ModelStore store;
  store.load(kModel);
  Metrics metrics;
  Wits0Config cfg;
  cfg.enabled = true;
  cfg.mode = "listen";
  cfg.address = "127.0.0.1:0";
  cfg.sendAfterReceive = true;
  Wits0Adapter adapter(cfg, store, metrics);
  ASSERT_GT(adapter.listenPort(), 0);
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(adapter.listenPort()));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  telemetry::Wits0Decoder d;
  std::vector<telemetry::Wits0Packet> got;
  ASSERT_EQ(readAdvice(fd, d, 1, got), 1);  // the adapter speaks first
  EXPECT_TRUE(got[0].items.empty());
  for (int i = 0; i < 5; ++i) sendAll(fd, record01(i));
  EXPECT_EQ(readAdvice(fd, d, 6, got), 6);
  ::close(fd);
}

TEST(Wits0Adapter, TheServerStartsItFromTheWits0ConfigSection) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("wits0-serve-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "annulus.yaml") << "listen: 127.0.0.1:0\nmetrics: ''\nmodel: " << kModel
                                      << "\ndata_dir: " << (dir / "data").string()
                                      << "\nwits0: {mode: listen, address: '127.0.0.1:0'}\n";
  Server server(loadServerConfig((dir / "annulus.yaml").string()));
  ASSERT_NE(server.wits0(), nullptr);
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(server.wits0()->listenPort()));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  for (int i = 0; i < 3; ++i) sendAll(fd, record01(i));
  telemetry::Wits0Decoder d;
  std::vector<telemetry::Wits0Packet> got;
  EXPECT_EQ(readAdvice(fd, d, 3, got), 3);
  ::close(fd);
  const std::string text =
      prometheus::TextSerializer().Serialize(server.metrics().registry()->Collect());
  EXPECT_NE(text.find("annulus_telemetry_frames_total{source=\"wits0\"} 3"), std::string::npos);
  EXPECT_NE(text.find("annulus_rig_state{state=\"ROTARY_DRILLING\"}"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Wits0Adapter, ConfigSectionIsCheckedByKey) {
  ProblemList problems;
  const Wits0Config c = parseWits0Config(
      YAML::Load(
          "{mode: listen, address: '0.0.0.0:5000', units: us, send_after_receive: true,"
          " advice: {record: 1, items: {'0141': predicted_torque, '0145': recommended_rpm}}}"),
      problems);
  EXPECT_TRUE(problems.empty());
  EXPECT_EQ(c.mode, "listen");
  EXPECT_EQ(c.units, telemetry::Wits0Units::Us);
  EXPECT_EQ(c.advice.size(), 2u);
  ProblemList bad;
  parseWits0Config(YAML::Load("{mode: serial, units: imperial, colour: red,"
                              " advice: {items: {'0241': predicted_torque, '0142': nope}}}"),
                   bad);
  std::string all;
  for (const auto& p : bad.problems()) all += p.path + " ";
  for (const char* k : {"wits0.mode", "wits0.units", "wits0.colour", "wits0.advice.items.0241",
                        "wits0.advice.items.0142"})
    EXPECT_NE(all.find(k), std::string::npos) << k << " in " << all;
}

}  // namespace
}  // namespace annulus::server
