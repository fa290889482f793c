#pragma once
// Open-loop load generator for Predict (async gRPC client): requests leave at a fixed rate
// whatever the answers do, and each latency is measured from the request's scheduled send
// time, so a stalled server shows up in the tail instead of slowing the generator down
// (no coordinated omission).
#include <cstdint>
#include <string>

#include "annulus/advisory/types.hpp"

namespace annulus::server {

struct LoadSpec {
  std::string target = "127.0.0.1:50051";
  double rate_per_s = 1000.0;
  double duration_s = 5.0;
  double warmup_s = 0.5;    // sent but not counted
  int channels = 2;         // separate HTTP/2 connections
  double deadline_s = 1.0;  // per call
  std::uint64_t seed = 1;   // operating points vary deterministically around `point`
  OperatingPoint point;     // centre of the sampled points
  double rpmSpread = 0.2;   // +- fraction of rotary speed
  std::string token;        // bearer token sent with each call (a server with --auth all)
};

struct LoadResult {
  std::uint64_t sent = 0, ok = 0, failed = 0;
  double achievedRate_per_s = 0.0;
  double p50_ms = 0.0, p99_ms = 0.0, p999_ms = 0.0, max_ms = 0.0, mean_ms = 0.0;
  std::string firstError;
  std::string summary() const;  // one line
  std::string json() const;
};

LoadResult runPredictLoad(const LoadSpec& spec);

}  // namespace annulus::server
