#pragma once
// The dashboard's broomstick (docs/service.md "Dashboard"): the latest telemetry stream that has
// a well, its pick-up / slack-off / rotating hookload and rotating torque against bit depth for a
// few friction coefficients (the engine's broomstick), and the surface figures the stream
// measured, served as JSON at /api/well. Thread-safe.
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "annulus/telemetry/pipeline.hpp"
#include "annulus/well/broomstick.hpp"

namespace annulus::server {

class WellBoard {
 public:
  static constexpr std::size_t kMaxPoints = 2000;  // measured points kept (the newest)
  static constexpr int kDepths = 25;               // broomstick depths, to the hole bottom
  // The friction coefficients of the broomstick's lines.
  static const std::vector<double>& frictions();

  // A stream with this well was configured: the board shows it from now on (its broomstick is
  // computed here, once per well). Returns the stream's board id.
  std::uint64_t show(std::shared_ptr<const well::Well> w);
  // An emitted advisory of stream `id`: its measured surface figure, if the board shows it.
  void record(std::uint64_t id, const telemetry::Advisory& a);
  std::string json() const;

 private:
  struct Point {
    double bitDepth_m;
    std::string operation;
    double value;  // N (hookload, block weight excluded) or N m (surface torque)
  };
  mutable std::mutex mutex_;
  std::uint64_t nextId_ = 1, shown_ = 0;
  std::shared_ptr<const well::Well> well_;
  std::vector<well::BroomstickPoint> broomstick_;
  std::string error_;  // why the broomstick could not be computed
  std::deque<Point> points_;
};

}  // namespace annulus::server
