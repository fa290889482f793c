#include "server/loadgen.hpp"

#include <grpcpp/grpcpp.h>
#include <sys/prctl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>
#include <vector>

#include "annulus/v1/advisory.grpc.pb.h"
#include "server/validation.hpp"

namespace annulus::server {
namespace {

using Clock = std::chrono::steady_clock;

struct Call {
  grpc::ClientContext ctx;
  v1::PredictRequest req;
  v1::PredictResponse resp;
  grpc::Status status;
  std::unique_ptr<grpc::ClientAsyncResponseReader<v1::PredictResponse>> reader;
  Clock::time_point scheduled;
  bool counted = false;
};

double percentile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k =
      std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

std::string LoadResult::summary() const {
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "sent %llu ok %llu failed %llu rate %.0f/s latency ms p50 %.3f p99 %.3f p99.9 %.3f max %.3f",
      static_cast<unsigned long long>(sent), static_cast<unsigned long long>(ok),
      static_cast<unsigned long long>(failed), achievedRate_per_s, p50_ms, p99_ms, p999_ms, max_ms);
  return buf;
}

std::string LoadResult::json() const {
  return nlohmann::json{{"sent", sent},       {"ok", ok},
                        {"failed", failed},   {"achieved_rate_per_s", achievedRate_per_s},
                        {"p50_ms", p50_ms},   {"p99_ms", p99_ms},
                        {"p999_ms", p999_ms}, {"max_ms", max_ms},
                        {"mean_ms", mean_ms}, {"first_error", firstError}}
      .dump();
}

namespace {

// One stub a channel; distinct channel args give each channel its own connection.
std::vector<std::unique_ptr<v1::AdvisoryService::Stub>> loadStubs(const LoadSpec& spec) {
  std::vector<std::unique_ptr<v1::AdvisoryService::Stub>> stubs;
  for (int i = 0; i < std::max(1, spec.channels); ++i) {
    grpc::ChannelArguments args;
    args.SetInt("annulus.loadgen.channel", i);  // distinct args -> a connection per channel
    stubs.push_back(v1::AdvisoryService::NewStub(
        grpc::CreateCustomChannel(spec.target, grpc::InsecureChannelCredentials(), args)));
  }
  return stubs;
}

// The answered calls, one at a time off the completion queue until it is shut down.
void collectAnswers(grpc::CompletionQueue& cq, LoadResult& result,
                    std::vector<double>& latencies_ms, std::atomic<std::uint64_t>& outstanding) {
  void* tag = nullptr;
  bool ok = false;
  while (cq.Next(&tag, &ok)) {
    auto* call = static_cast<Call*>(tag);
    const double ms =
        std::chrono::duration<double, std::milli>(Clock::now() - call->scheduled).count();
    if (call->counted) {
      if (call->status.ok()) {
        ++result.ok;
        latencies_ms.push_back(ms);
      } else {
        ++result.failed;
        if (result.firstError.empty())
          result.firstError =
              std::to_string(call->status.error_code()) + " " + call->status.error_message();
      }
    }
    delete call;
    --outstanding;
  }
}

void summariseLatencies(std::vector<double>& latencies_ms, LoadResult& result) {
  if (latencies_ms.empty()) return;
  double sum = 0;
  for (double v : latencies_ms) sum += v;
  result.mean_ms = sum / static_cast<double>(latencies_ms.size());
  result.max_ms = *std::max_element(latencies_ms.begin(), latencies_ms.end());
  result.p50_ms = percentile(latencies_ms, 0.50);
  result.p99_ms = percentile(latencies_ms, 0.99);
  result.p999_ms = percentile(latencies_ms, 0.999);
}

}  // namespace

LoadResult runPredictLoad(const LoadSpec& spec) {
  const auto stubs = loadStubs(spec);
  grpc::CompletionQueue cq;
  std::vector<double> latencies_ms;
  const auto total =
      static_cast<std::uint64_t>(spec.rate_per_s * (spec.warmup_s + spec.duration_s));
  latencies_ms.reserve(total);
  LoadResult result;
  std::atomic<std::uint64_t> outstanding{0};
  std::thread poller([&] { collectAnswers(cq, result, latencies_ms, outstanding); });

  // 1 us timer slack (default 50 us): the sleeps between sends land on schedule.
  prctl(PR_SET_TIMERSLACK, 1000UL, 0UL, 0UL, 0UL);
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> u(-spec.rpmSpread, spec.rpmSpread);
  const auto start = Clock::now();
  const auto period = std::chrono::duration<double>(1.0 / spec.rate_per_s);
  const auto warmupEnd = start + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(spec.warmup_s));
  for (std::uint64_t i = 0; i < total; ++i) {
    const auto when =
        start + std::chrono::duration_cast<Clock::duration>(period * static_cast<double>(i));
    // No spinning: on a small machine the generator must leave the cores to the server.
    std::this_thread::sleep_until(when);
    auto* call = new Call;
    call->scheduled = when;
    call->counted = when >= warmupEnd;
    OperatingPoint p = spec.point;
    p.rotarySpeed_rpm = spec.point.rotarySpeed_rpm * (1.0 + u(rng));
    toProto(p, call->req.mutable_point());
    call->ctx.set_deadline(std::chrono::system_clock::now() +
                           std::chrono::duration_cast<std::chrono::system_clock::duration>(
                               std::chrono::duration<double>(spec.deadline_s)));
    auto& stub = *stubs[i % stubs.size()];
    if (!spec.token.empty()) call->ctx.AddMetadata("authorization", "Bearer " + spec.token);
    call->reader = stub.PrepareAsyncPredict(&call->ctx, call->req, &cq);
    if (call->counted) ++result.sent;
    ++outstanding;
    call->reader->StartCall();
    call->reader->Finish(&call->resp, &call->status, call);  // the poller frees `call`
  }
  const auto sendEnd = Clock::now();
  while (outstanding.load() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  cq.Shutdown();
  poller.join();

  const double sendSpan_s = std::chrono::duration<double>(sendEnd - warmupEnd).count();
  result.achievedRate_per_s = sendSpan_s > 0 ? static_cast<double>(result.sent) / sendSpan_s : 0.0;
  summariseLatencies(latencies_ms, result);
  return result;
}

}  // namespace annulus::server
