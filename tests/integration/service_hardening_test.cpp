// The service against hostile and careless clients: each test is one request that used to do
// harm (a status of megabytes, a file's contents in an error, a reload stuck on a FIFO, a thread
// per watch, a run of a trillion steps, the metrics port held by half a request, a malformed body
// answered UNIMPLEMENTED, NaN from a tiny viscosity, ...). In-process server on loopback; the
// model is the test fixture tests/fixtures/analytic-model.json (not the shipped model).
#include <arpa/inet.h>
#include <fcntl.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "annulus/v1/advisory.grpc.pb.h"
#include "annulus/v1/recomputation.grpc.pb.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "server/auth.hpp"
#include "server/bad_request.hpp"
#include "server/server.hpp"
#include "support/test_helpers.hpp"
#include "support/test_server.hpp"

namespace fs = std::filesystem;
namespace v1 = annulus::v1;
using annulus::server::AuthMode;
using annulus::server::Server;
using annulus::server::ServerConfig;
using Clock = std::chrono::steady_clock;

namespace {

using annulus::test::connectLoopback;
using annulus::test::httpGet;

const std::string kFixtureModel = annulus::test::fixtureModelPath();

fs::path freshDir(const std::string& name) {
  return annulus::test::freshDir("annulus-hardening", name);
}

ServerConfig config(const std::string& name) {
  ServerConfig c = annulus::test::testServerConfig(freshDir(name).string());
  c.metricsAddress = "";
  return c;
}

std::shared_ptr<grpc::Channel> channel(const Server& s) { return annulus::test::channelTo(s); }

// Whether the Prometheus text has a sample `name{...} value` whose labels include every one of
// `labels` (std::regex is avoided: GCC 12 warns inside it under the sanitizers, and -Werror).
bool hasSample(const std::string& text, const std::string& name,
               const std::vector<std::string>& labels, const std::string& value) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(name + "{", 0) != 0) continue;
    const auto close = line.find('}');
    if (close == std::string::npos || line.substr(close + 1) != " " + value) continue;
    const std::string set = line.substr(0, close);
    bool all = true;
    for (const std::string& l : labels) all = all && set.find(l) != std::string::npos;
    if (all) return true;
  }
  return false;
}

void withDeadline(grpc::ClientContext& ctx, double seconds = 10.0) {
  annulus::test::withDeadline(ctx, seconds);
}

std::vector<google::rpc::BadRequest::FieldViolation> violations(const grpc::Status& s) {
  return annulus::test::fieldViolations(s);
}

grpc::Status reload(const Server& s, const std::string& path, const std::string& token = "") {
  auto stub = v1::AdvisoryService::NewStub(channel(s));
  v1::ReloadModelRequest req;
  req.set_path(path);
  v1::ReloadModelResponse resp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  if (!token.empty()) ctx.AddMetadata("authorization", "Bearer " + token);
  return stub->ReloadModel(&ctx, req, &resp);
}

grpc::Status predict(const Server& s, const v1::OperatingPoint& p, const std::string& token = "") {
  auto stub = v1::AdvisoryService::NewStub(channel(s));
  v1::PredictRequest req;
  *req.mutable_point() = p;
  v1::PredictResponse resp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  if (!token.empty()) ctx.AddMetadata("authorization", "Bearer " + token);
  return stub->Predict(&ctx, req, &resp);
}

v1::OperatingPoint rpmOnly(double rpm = 600) {
  v1::OperatingPoint p;
  p.set_rotary_speed_rpm(rpm);
  return p;
}

// One raw-bytes unary call (the body is sent as is, not serialised from a message).
grpc::Status rawCall(const Server& s, const std::string& method, const std::string& bytes) {
  grpc::GenericStub generic(channel(s));
  grpc::Slice slice(bytes);
  grpc::ByteBuffer in(&slice, 1), out;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  grpc::Status st;
  generic.UnaryCall(&ctx, method, grpc::StubOptions(), &in, &out, [&](grpc::Status s2) {
    std::lock_guard lock(mu);
    st = s2;
    done = true;
    cv.notify_one();
  });
  std::unique_lock lock(mu);
  cv.wait(lock, [&] { return done; });
  return st;
}

int threadCount() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
  return -1;
}

std::string dryScenario(double endTime_s, int elements) {
  return annulus::test::dryScenario(ANNULUS_SOURCE_DIR, endTime_s, elements);
}

grpc::Status submit(const Server& s, const std::string& yaml, v1::Recomputation* out,
                    const std::string& fidelity = "as_given") {
  auto stub = v1::RecomputationService::NewStub(channel(s));
  v1::SubmitRecomputationRequest req;
  req.mutable_recomputation()->set_scenario_yaml(yaml);
  req.mutable_recomputation()->set_fidelity(fidelity);
  grpc::ClientContext ctx;
  withDeadline(ctx);
  return stub->SubmitRecomputation(&ctx, req, out);
}

}  // namespace

// 1. 30,000 bad setpoints made ~1.7 MB of trailers (a client's limit is 8 KiB: it saw
// RESOURCE_EXHAUSTED). Now: INVALID_ARGUMENT with 20 violations, "and 29980 more", a few KiB.
TEST(ServiceHardening, ErrorDetailsAreBoundedWhateverTheRequestHolds) {
  Server server(config("amplify"));
  auto stub = v1::AdvisoryService::NewStub(channel(server));
  v1::RecommendRequest req;
  *req.mutable_point() = rpmOnly();
  for (int i = 0; i < 30000; ++i) req.add_controllable()->set_setpoint(std::string(8, 'x'));
  v1::RecommendResponse resp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  const grpc::Status st = stub->Recommend(&ctx, req, &resp);
  ASSERT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
      << st.error_message().substr(0, 200);
  const auto v = violations(st);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].field(), "controllable");
  EXPECT_NE(v[0].description().find("30000 entries; at most 16"), std::string::npos);
  EXPECT_LT(st.error_details().size(), 8000u);
}

// The cap itself: however many problems an edge collects, the status carries 20 of them,
// shortened, and says how many more there were.
TEST(ServiceHardening, AStatusCarriesAtMostTwentyShortenedViolations) {
  std::vector<annulus::InputProblem> problems;
  for (int i = 0; i < 5000; ++i)
    problems.push_back({"frame.channels[" + std::to_string(i) + "]." + std::string(500, 'k'),
                        "unknown mnemonic '" + std::string(5000, 'v') + "'\n"});
  const grpc::Status st =
      annulus::server::statusWithViolations(grpc::StatusCode::INVALID_ARGUMENT, "", problems);
  const auto v = violations(st);
  ASSERT_GE(v.size(), 10u);
  ASSERT_LE(v.size(), 21u);
  EXPECT_LE(v[0].field().size(), 103u);
  EXPECT_LE(v[0].description().size(), 163u);
  EXPECT_EQ(v[0].description().find('\n'), std::string::npos);
  EXPECT_NE(v.back().description().find("and " + std::to_string(5000 - (v.size() - 1)) + " more"),
            std::string::npos);
  // Both copies of the message, the details base64-encoded as they travel: under 8 KiB.
  EXPECT_LT(st.error_details().size() * 4 / 3 + st.error_message().size(), 8000u);
  EXPECT_LE(st.error_message().size(), 1027u);
  // A short list is carried whole.
  const grpc::Status few = annulus::server::statusWithViolations(
      grpc::StatusCode::INVALID_ARGUMENT, "", {{"a.b", "bad"}, {"c", "worse"}});
  EXPECT_EQ(violations(few).size(), 2u);
  EXPECT_EQ(few.error_message(), "a.b: bad; c: worse");
}

// 2. ReloadModel used to send back what the JSON parser last read and the validator's values,
// and "cannot open" vs "not valid JSON" told whether any path on the server existed.
TEST(ServiceHardening, ReloadErrorsNameThePathAndTheReasonNeverTheContents) {
  const fs::path models = freshDir("leak-models");
  ServerConfig c = config("leak");
  c.modelsDir = models.string();
  Server server(c);
  std::ofstream(models / "secret.json") << "SECRET-CONTENT-1234 and more";
  std::ofstream(models / "values.json") << R"({"schema_version": "SECRET-VALUE-5678", "name": 1})";
  const fs::path outside = freshDir("leak-outside");
  std::ofstream(outside / "exists.json") << "{}";
  auto text = [](const grpc::Status& s) {
    std::string all = s.error_message();
    for (const auto& v : violations(s)) all += "|" + v.field() + "|" + v.description();
    return all;
  };
  const grpc::Status notJson = reload(server, (models / "secret.json").string());
  EXPECT_EQ(notJson.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(text(notJson).find("not valid JSON"), std::string::npos) << text(notJson);
  EXPECT_NE(text(notJson).find((models / "secret.json").string()), std::string::npos);
  EXPECT_EQ(text(notJson).find("SECRET"), std::string::npos) << text(notJson);
  const grpc::Status values = reload(server, (models / "values.json").string());
  EXPECT_EQ(values.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(text(values).find("SECRET"), std::string::npos) << text(values);
  EXPECT_NE(text(values).find("not a valid annulus model artifact"), std::string::npos);
  // Outside the models directory, existing or not, the answer is the same.
  const std::vector<std::string> outsidePaths = {
      "/etc/passwd", "/etc/no-such-file", (outside / "exists.json").string(),
      (models / ".." / outside.filename() / "exists.json").string()};
  for (const std::string& p : outsidePaths) {
    const grpc::Status s = reload(server, p);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << p;
    EXPECT_NE(text(s).find("outside the models directory"), std::string::npos)
        << p << ": " << text(s);
    EXPECT_EQ(text(s).find("root:"), std::string::npos);
  }
  // A symbolic link inside that points out is outside too.
  fs::create_symlink("/etc/passwd", models / "link.json");
  EXPECT_NE(
      text(reload(server, (models / "link.json").string())).find("outside the models directory"),
      std::string::npos);
  EXPECT_EQ(server.models().current()->info.path, kFixtureModel);
}

// 3. A FIFO in the models directory used to block a gRPC thread until someone wrote to it (and
// Predict with it); a huge file was read to the end. Now: refused at once, by class.
TEST(ServiceHardening, ReloadRefusesFifosDevicesAndOversizedFilesAtOnce) {
  const fs::path models = freshDir("fifo-models");
  ServerConfig c = config("fifo");
  c.modelsDir = models.string();
  Server server(c);
  ASSERT_EQ(mkfifo((models / "pipe.json").c_str(), 0600), 0);
  const auto t0 = Clock::now();
  std::vector<std::thread> reloads;
  std::vector<grpc::Status> results(2);
  for (int i = 0; i < 2; ++i)
    reloads.emplace_back([&, i] { results[i] = reload(server, (models / "pipe.json").string()); });
  for (auto& t : reloads) t.join();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 2.0);
  for (const auto& r : results) {
    EXPECT_EQ(r.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(r.error_message().find("not a regular file"), std::string::npos) << r.error_message();
  }
  EXPECT_TRUE(predict(server, rpmOnly()).ok());
  // The fixture itself, copied in, loads.
  fs::copy_file(kFixtureModel, models / "ok.json");
  EXPECT_TRUE(reload(server, (models / "ok.json").string()).ok());
  // A server with a 4 KiB cap (and no start-up model, which is capped too).
  c.maxModelBytes = 4096;
  c.modelPath.clear();
  c.dataDir = freshDir("fifo-small").string();
  Server small(c);
  std::ofstream(models / "big.json") << std::string(5000, ' ');
  const grpc::Status big = reload(small, (models / "big.json").string());
  EXPECT_NE(big.error_message().find("larger than the 4096-byte limit"), std::string::npos)
      << big.error_message();
  EXPECT_NE(
      reload(small, (models / "missing.json").string()).error_message().find("does not exist"),
      std::string::npos);
}

// 4 + 5. Watches used to hold an OS thread each (2,000 watches, 2,020 threads) and leaked them
// into a shutdown that hung. Now one notifier thread, a per-client limit, and a shutdown that
// ends open watches and telemetry streams at once.
TEST(ServiceHardening, WatchesShareOneThreadAreLimitedPerClientAndEndOnShutdown) {
  ServerConfig c = config("watch");
  c.maxWatchesPerClient = 12;
  c.maxStreamsPerClient = 2;
  auto server = std::make_unique<Server>(c);
  v1::Recomputation blocker;
  ASSERT_TRUE(submit(*server, dryScenario(4.9, 400), &blocker).ok());
  auto stub = v1::RecomputationService::NewStub(channel(*server));
  const int threadsBefore = threadCount();
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<std::unique_ptr<grpc::ClientReader<v1::Recomputation>>> readers;
  for (int i = 0; i < 12; ++i) {
    contexts.push_back(std::make_unique<grpc::ClientContext>());
    withDeadline(*contexts.back(), 60);
    v1::WatchRecomputationRequest req;
    req.set_name(blocker.name());
    readers.push_back(stub->WatchRecomputation(contexts.back().get(), req));
    v1::Recomputation first;
    ASSERT_TRUE(readers.back()->Read(&first)) << i;
  }
  // The server's threads did not grow with the watches (the client's own are few and fixed).
  EXPECT_LT(threadCount() - threadsBefore, 8)
      << "threads " << threadsBefore << " -> " << threadCount();
  {
    grpc::ClientContext ctx;
    withDeadline(ctx);
    v1::WatchRecomputationRequest req;
    req.set_name(blocker.name());
    auto extra = stub->WatchRecomputation(&ctx, req);
    v1::Recomputation m;
    EXPECT_FALSE(extra->Read(&m));
    EXPECT_EQ(extra->Finish().error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  }
  // Telemetry streams: two are admitted, the third is refused. The server admits a stream when it
  // handles the call, and three calls opened at once may be handled in any order (under load the
  // third came first and the test waited on a refused first stream), so each of the first two
  // answers a frame before the next is opened.
  auto adv = v1::AdvisoryService::NewStub(channel(*server));
  std::vector<std::unique_ptr<grpc::ClientContext>> sctx;
  std::vector<std::unique_ptr<grpc::ClientReaderWriter<v1::StreamAdvisoriesRequest, v1::Advisory>>>
      streams;
  v1::Advisory a;
  for (int i = 0; i < 3; ++i) {
    sctx.push_back(std::make_unique<grpc::ClientContext>());
    withDeadline(*sctx.back(), 60);
    streams.push_back(adv->StreamAdvisories(sctx.back().get()));
    if (i == 2) break;
    v1::StreamAdvisoriesRequest cfg;
    cfg.mutable_config()->set_interval_s(0.25);
    ASSERT_TRUE(streams.back()->Write(cfg)) << i;
    v1::StreamAdvisoriesRequest frame;
    frame.mutable_frame()->set_time_unix_ms(1'700'000'000'000);
    auto* rpm = frame.mutable_frame()->add_channels();
    rpm->set_mnemonic("RPMA");
    rpm->set_value(500);
    rpm->set_unit("rpm");
    ASSERT_TRUE(streams.back()->Write(frame)) << i;
    ASSERT_TRUE(streams.back()->Read(&a)) << "stream " << i << " was not answered";
  }
  EXPECT_FALSE(streams[2]->Read(&a));
  EXPECT_EQ(streams[2]->Finish().error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  // Shutdown with 12 watches and 2 streams open, and a run going: quick, and every call ends.
  const auto t0 = Clock::now();
  server->shutdown(std::chrono::seconds(3));
  const double shutdown_s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_LT(shutdown_s, 2.0);
  for (auto& r : readers) {
    v1::Recomputation m;
    while (r->Read(&m)) {
    }
    EXPECT_EQ(r->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);
  }
  for (int i = 0; i < 2; ++i) {
    streams[i]->WritesDone();
    while (streams[i]->Read(&a)) {
    }
    (void)streams[i]->Finish();
  }
  std::cout << "shutdown with 12 watches and 2 streams open: " << shutdown_s << " s\n";
}

// 6. time_step_s 1e-12 with fidelity as_given held the only worker at 0 %; output_interval_s
// 1e-9 was accepted. Both are refused by name now.
TEST(ServiceHardening, SubmitCountsTheTimeStepAndTheOutputIntervalInTheCost) {
  Server server(config("cost"));
  std::string tiny = dryScenario(0.5, 20);
  tiny.replace(tiny.find("output_interval_s:"), 0, "time_step_s: 1.0e-12\n  ");
  v1::Recomputation job;
  grpc::Status st = submit(server, tiny, &job);
  ASSERT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << st.error_message();
  EXPECT_NE(st.error_message().find("scenario.simulation.time_step_s"), std::string::npos)
      << st.error_message();
  std::string rows = dryScenario(0.5, 20);
  const auto at = rows.find("output_interval_s:");
  rows.replace(at, rows.find('\n', at) - at, "output_interval_s: 1.0e-9");
  st = submit(server, rows, &job);
  ASSERT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << st.error_message();
  EXPECT_NE(st.error_message().find("scenario.simulation.output_interval_s"), std::string::npos)
      << st.error_message();
  // A reasonable step is accepted.
  std::string fine = dryScenario(0.05, 20);
  fine.replace(fine.find("output_interval_s:"), 0, "time_step_s: 1.0e-5\n  ");
  EXPECT_TRUE(submit(server, fine, &job).ok());
}

// 7. Two half-sent requests shut the metrics port for 30 s (two HTTP workers). Now more workers
// answer meanwhile and a short read timeout lets the half-open ones go.
TEST(ServiceHardening, HalfOpenHttpRequestsDoNotBlockTheMetricsPort) {
  ServerConfig c = config("http");
  c.metricsAddress = "127.0.0.1:0";
  c.dashboardSamplePeriod_s = 0.2;
  Server server(c);
  std::vector<int> halfOpen;
  for (int i = 0; i < 6; ++i) {
    const int fd = connectLoopback(server.metricsPort());
    ASSERT_GE(fd, 0);
    const std::string part = "GET / HTTP/1.1\r\n";
    ASSERT_EQ(write(fd, part.data(), part.size()), static_cast<ssize_t>(part.size()));
    halfOpen.push_back(fd);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto t0 = Clock::now();
  const std::string metrics = httpGet(server.metricsPort(), "/metrics");
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 1.0);
  EXPECT_NE(metrics.find("grpc_server_started_total"), std::string::npos);
  // The half-open connections are closed by the server within its timeout (2 s), not 30 s.
  const auto t1 = Clock::now();
  for (int fd : halfOpen) {
    char buf[512];
    while (read(fd, buf, sizeof buf) > 0) {
    }
    close(fd);
  }
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t1).count(), 4.5);
}

// 8. A body that is not protobuf ("0a", "ff") was UNIMPLEMENTED with no message and missing
// from grpc_server_*; an invalid UTF-8 string logged a libprotobuf ERROR line per call.
TEST(ServiceHardening, MalformedBodiesAreInvalidArgumentCountedAndNotLogged) {
  ServerConfig c = config("malformed");
  c.metricsAddress = "127.0.0.1:0";
  Server server(c);
  // stderr into a file for the duration of the calls.
  const fs::path log = freshDir("malformed-log") / "stderr.txt";
  fflush(stderr);
  const int saved = dup(2);
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  dup2(fd, 2);
  std::vector<grpc::Status> results;
  const std::vector<std::string> bodies = {std::string("\x0a"), std::string("\xff"),
                                           std::string("\x0a\x02\xff\xfe", 4)};
  for (const std::string& body : bodies) {
    results.push_back(rawCall(server, "/annulus.v1.AdvisoryService/Predict", body));
    results.push_back(rawCall(server, "/annulus.v1.AdvisoryService/GetModel", body));
    results.push_back(rawCall(server, "/annulus.v1.RecomputationService/GetRecomputation", body));
  }
  fflush(stderr);
  dup2(saved, 2);
  close(saved);
  close(fd);
  for (const auto& st : results) {
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << st.error_message();
    EXPECT_NE(st.error_message().find("not a valid protobuf"), std::string::npos)
        << st.error_message();
  }
  EXPECT_EQ(annulus::test::readFile(log).find("libprotobuf ERROR"), std::string::npos)
      << annulus::test::readFile(log);
  const std::string metrics = httpGet(server.metricsPort(), "/metrics");
  for (const std::string method : {"Predict", "GetModel", "GetRecomputation"}) {
    EXPECT_TRUE(hasSample(metrics, "grpc_server_handled_total",
                          {"grpc_code=\"InvalidArgument\"", "grpc_method=\"" + method + "\""}, "3"))
        << method;
  }
}

// 9. kinematic_viscosity_m2_s 1e-200 was "in range" and gave INTERNAL (a non-finite deviation);
// the lower bounds are now the smallest values the model stays finite for, refused by name.
TEST(ServiceHardening, TinyViscosityDensityAndModulusAreRefusedByName) {
  Server server(config("lower"));
  const std::vector<std::pair<std::string, void (v1::OperatingPoint::*)(double)>> fields = {
      {"kinematic_viscosity_m2_s", &v1::OperatingPoint::set_kinematic_viscosity_m2_s},
      {"density_kg_m3", &v1::OperatingPoint::set_density_kg_m3},
      {"formation_modulus_Pa", &v1::OperatingPoint::set_formation_modulus_pa}};
  for (const auto& [name, setter] : fields) {
    for (double tiny : {1e-200, 1e-300, 5e-324}) {
      v1::OperatingPoint p = rpmOnly();
      (p.*setter)(tiny);
      const grpc::Status st = predict(server, p);
      ASSERT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << name << " " << tiny;
      const auto v = violations(st);
      ASSERT_FALSE(v.empty());
      EXPECT_EQ(v[0].field(), "point." + name);
      EXPECT_NE(v[0].description().find("allowed ["), std::string::npos) << v[0].description();
    }
  }
  // At the bounds themselves the answer is a finite prediction.
  v1::OperatingPoint edge = rpmOnly();
  edge.set_kinematic_viscosity_m2_s(1e-7);
  edge.set_density_kg_m3(1.0);
  edge.set_formation_modulus_pa(1e6);
  const grpc::Status st = predict(server, edge);
  EXPECT_TRUE(st.ok()) << st.error_message();
}

// 10. Recommend{point{rotary_speed_rpm: 600}} failed on "current.flow_rate_L_min ... (0, 20000]":
// a name the request does not have and a range the documented default (0) lies outside.
TEST(ServiceHardening, RecommendWithOnlyTheRotarySpeedAnswersAndNamesRequestFields) {
  Server server(config("recommend"));
  auto stub = v1::AdvisoryService::NewStub(channel(server));
  {
    v1::RecommendRequest req;
    *req.mutable_point() = rpmOnly();
    v1::RecommendResponse resp;
    grpc::ClientContext ctx;
    withDeadline(ctx);
    const grpc::Status st = stub->Recommend(&ctx, req, &resp);
    EXPECT_TRUE(st.ok()) << st.error_message();
  }
  {
    // Held at the current flow (0, the default) while the speed moves: accepted too.
    v1::RecommendRequest req;
    *req.mutable_point() = rpmOnly();
    auto* b = req.add_controllable();
    b->set_setpoint("rotary_speed_rpm");
    b->set_min(100);
    b->set_max(700);
    v1::RecommendResponse resp;
    grpc::ClientContext ctx;
    withDeadline(ctx);
    const grpc::Status st = stub->Recommend(&ctx, req, &resp);
    EXPECT_TRUE(st.ok()) << st.error_message();
  }
  {
    v1::RecommendRequest req;
    *req.mutable_point() = rpmOnly();
    req.mutable_point()->set_kinematic_viscosity_m2_s(2.0);
    v1::RecommendResponse resp;
    grpc::ClientContext ctx;
    withDeadline(ctx);
    const grpc::Status st = stub->Recommend(&ctx, req, &resp);
    ASSERT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(st.error_message().find("current."), std::string::npos) << st.error_message();
    EXPECT_NE(st.error_message().find("point.kinematic_viscosity_m2_s"), std::string::npos)
        << st.error_message();
  }
}

// 11. `serve --token-file` with a CRLF line ending kept the CR: every token was PERMISSION_DENIED.
TEST(ServiceHardening, ServeTokenFileWithCrlfAcceptsTheToken) {
  const fs::path dir = freshDir("crlf");
  std::ofstream(dir / "token.txt", std::ios::binary) << "crlf-token-42\r\n";
  fs::copy_file(kFixtureModel, dir / "model.json");
  const fs::path ready = dir / "ready.json";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string dataDir = (dir / "var").string(), token = (dir / "token.txt").string(),
                      model = (dir / "model.json").string();
    execl(ANNULUS_CLI, ANNULUS_CLI, "serve", "--model", model.c_str(), "--listen", "127.0.0.1:0",
          "--no-metrics", "--data-dir", dataDir.c_str(), "--token-file", token.c_str(),
          "--ready-file", ready.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 200 && !fs::exists(ready); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::string text = annulus::test::readFile(ready);
  const auto at = text.find("\"grpc_port\":");
  ASSERT_NE(at, std::string::npos) << text;
  auto stub = v1::AdvisoryService::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(std::stoi(text.substr(at + 12))),
                          grpc::InsecureChannelCredentials()));
  v1::ReloadModelRequest req;
  v1::ReloadModelResponse resp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  ctx.AddMetadata("authorization", "Bearer crlf-token-42");
  const grpc::Status st = stub->ReloadModel(&ctx, req, &resp);
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(st.ok()) << st.error_code() << " " << st.error_message();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

// 12. annulus_recomputations showed each state twice (FAILED and failed, the lowercase ones
// always 0), the dashboard read the zeros, the help said "no job system", and the
// RecomputationService had no grpc_server_* series.
TEST(ServiceHardening, RecomputationMetricsHaveOneSpellingAndTheDashboardReadsThem) {
  ServerConfig c = config("metrics");
  c.metricsAddress = "127.0.0.1:0";
  c.dashboardSamplePeriod_s = 0.1;
  Server server(c);
  v1::Recomputation blocker, queued;
  ASSERT_TRUE(submit(server, dryScenario(4.9, 400), &blocker).ok());
  ASSERT_TRUE(submit(server, dryScenario(0.05, 20), &queued).ok());
  auto stub = v1::RecomputationService::NewStub(channel(server));
  for (int i = 0; i < 100; ++i) {
    grpc::ClientContext ctx;
    withDeadline(ctx);
    v1::GetRecomputationRequest g;
    g.set_name(blocker.name());
    v1::Recomputation r;
    ASSERT_TRUE(stub->GetRecomputation(&ctx, g, &r).ok());
    if (r.state() == v1::RECOMPUTATION_STATE_RUNNING) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  const std::string metrics = httpGet(server.metricsPort(), "/metrics");
  EXPECT_NE(metrics.find("annulus_recomputations{state=\"running\"} 1"), std::string::npos)
      << metrics;
  EXPECT_NE(metrics.find("annulus_recomputations{state=\"queued\"} 1"), std::string::npos);
  EXPECT_EQ(metrics.find("state=\"RUNNING\""), std::string::npos);
  EXPECT_EQ(metrics.find("state=\"QUEUED\""), std::string::npos);
  EXPECT_EQ(metrics.find("no job system"), std::string::npos);
  for (const std::string m : {"SubmitRecomputation", "GetRecomputation"})
    EXPECT_NE(metrics.find("grpc_method=\"" + m + "\""), std::string::npos) << m;
  const std::string dash = httpGet(server.metricsPort(), "/api/dashboard");
  // The running count's series ends at 1 (the blocker).
  const std::string key = "\"recomputations_running\":[";
  const auto at = dash.find(key);
  ASSERT_NE(at, std::string::npos) << dash.substr(0, 400);
  const std::string series = dash.substr(at + key.size(), dash.find(']', at) - (at + key.size()));
  EXPECT_TRUE(series.ends_with("1") || series.ends_with("1.0")) << dash.substr(0, 400);
  for (const auto& name : {blocker.name(), queued.name()}) {
    grpc::ClientContext ctx;
    withDeadline(ctx);
    v1::CancelRecomputationRequest cr;
    cr.set_name(name);
    v1::Recomputation r;
    EXPECT_TRUE(stub->CancelRecomputation(&ctx, cr, &r).ok());
  }
}

// 13. GetRecomputation / ListRecomputations never filled the documented `point`.
TEST(ServiceHardening, RecomputationsCarryTheirOperatingPoint) {
  ServerConfig c = config("point");
  c.recomputationQueueCapacity = 4;
  Server server(c);
  auto stub = v1::RecomputationService::NewStub(channel(server));
  v1::SubmitRecomputationRequest req;
  *req.mutable_recomputation()->mutable_point() = rpmOnly(432);
  req.mutable_recomputation()->mutable_point()->set_friction_coefficient(0.27);
  req.mutable_recomputation()->set_fidelity("calibration");
  req.mutable_recomputation()->set_fluid_model("added-mass");
  v1::Recomputation job;
  {
    grpc::ClientContext ctx;
    withDeadline(ctx);
    const grpc::Status st = stub->SubmitRecomputation(&ctx, req, &job);
    ASSERT_TRUE(st.ok()) << st.error_message();
  }
  grpc::ClientContext gctx;
  withDeadline(gctx);
  v1::GetRecomputationRequest g;
  g.set_name(job.name());
  v1::Recomputation got;
  ASSERT_TRUE(stub->GetRecomputation(&gctx, g, &got).ok());
  ASSERT_TRUE(got.has_point());
  EXPECT_DOUBLE_EQ(got.point().rotary_speed_rpm(), 432);
  EXPECT_DOUBLE_EQ(got.point().friction_coefficient(), 0.27);
  grpc::ClientContext lctx;
  withDeadline(lctx);
  v1::ListRecomputationsResponse list;
  ASSERT_TRUE(stub->ListRecomputations(&lctx, v1::ListRecomputationsRequest{}, &list).ok());
  ASSERT_EQ(list.recomputations_size(), 1);
  EXPECT_DOUBLE_EQ(list.recomputations(0).point().rotary_speed_rpm(), 432);
  grpc::ClientContext cctx;
  withDeadline(cctx);
  v1::CancelRecomputationRequest cr;
  cr.set_name(job.name());
  v1::Recomputation r;
  EXPECT_TRUE(stub->CancelRecomputation(&cctx, cr, &r).ok());
}

// Secure by default: no token configured -> one is created in the data directory (0600) and the
// mutating calls need it; --auth all makes every annulus call need it, health stays open.
TEST(ServiceHardening, MutatingCallsNeedTheGeneratedTokenByDefault) {
  ServerConfig c = config("secure");
  c.auth = AuthMode::Mutating;  // the default
  const std::string dataDir = c.dataDir;
  std::string token;
  {
    Server server(c);
    ASSERT_EQ(server.tokenFile(), dataDir + "/token");
    EXPECT_TRUE(server.tokenCreated());
    struct stat st {};
    ASSERT_EQ(stat(server.tokenFile().c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0600u);
    token = annulus::server::readTokenFile(server.tokenFile(), "token");
    EXPECT_EQ(token.size(), 64u);
    EXPECT_EQ(token, server.token());
    EXPECT_EQ(reload(server, "").error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(reload(server, "", "wrong").error_code(), grpc::StatusCode::PERMISSION_DENIED);
    const grpc::Status ok = reload(server, "", token);
    EXPECT_TRUE(ok.ok()) << ok.error_message();
    EXPECT_TRUE(predict(server, rpmOnly()).ok());  // reads stay open
    v1::Recomputation job;
    EXPECT_EQ(submit(server, dryScenario(0.05, 20), &job).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
  }
  // The next start keeps the token.
  c.auth = AuthMode::All;
  Server again(c);
  EXPECT_FALSE(again.tokenCreated());
  EXPECT_EQ(again.token(), token);
  EXPECT_EQ(predict(again, rpmOnly()).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(predict(again, rpmOnly(), token).ok());
  auto health = grpc::health::v1::Health::NewStub(channel(again));
  grpc::ClientContext hctx;
  withDeadline(hctx);
  grpc::health::v1::HealthCheckResponse hr;
  EXPECT_TRUE(health->Check(&hctx, grpc::health::v1::HealthCheckRequest{}, &hr).ok());
  auto adv = v1::AdvisoryService::NewStub(channel(again));
  grpc::ClientContext sctx;
  withDeadline(sctx);
  auto stream = adv->StreamAdvisories(&sctx);
  v1::Advisory a;
  EXPECT_FALSE(stream->Read(&a));
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);
}

// The config file's keys of access and limits, and its token_file read as --token-file is.
TEST(ServiceHardening, ConfigFileSetsAuthModelsDirAndLimits) {
  const fs::path dir = freshDir("config");
  std::ofstream(dir / "token", std::ios::binary) << "cfg-token\r\n";
  std::ofstream(dir / "ok.yaml") << "auth: all\nmodels_dir: /srv/models\nmax_model_bytes: 1000\n"
                                    "max_streams_per_client: 3\nmax_watches_per_client: 4\n"
                                    "max_watches: 5\ntoken_file: "
                                 << (dir / "token").string() << "\n";
  const ServerConfig c = annulus::server::loadServerConfig((dir / "ok.yaml").string());
  EXPECT_EQ(c.auth, AuthMode::All);
  EXPECT_EQ(c.modelsDir, "/srv/models");
  EXPECT_EQ(c.maxModelBytes, 1000u);
  EXPECT_EQ(c.maxStreamsPerClient, 3);
  EXPECT_EQ(c.maxWatchesPerClient, 4);
  EXPECT_EQ(c.maxWatches, 5);
  EXPECT_EQ(c.bearerToken, "cfg-token");
  std::ofstream(dir / "bad.yaml") << "auth: sometimes\nmax_watches: 0\n";
  try {
    (void)annulus::server::loadServerConfig((dir / "bad.yaml").string());
    FAIL() << "a bad config was accepted";
  } catch (const annulus::InputError& e) {
    std::vector<std::string> paths;
    for (const auto& p : e.problems()) paths.push_back(p.path);
    EXPECT_EQ(paths, (std::vector<std::string>{"auth", "max_watches"}));
  }
}
