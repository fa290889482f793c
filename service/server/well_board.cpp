#include "server/well_board.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace annulus::server {

const std::vector<double>& WellBoard::frictions() {
  static const std::vector<double> f = {0.1, 0.2, 0.3, 0.4};
  return f;
}

std::uint64_t WellBoard::show(std::shared_ptr<const well::Well> w) {
  std::lock_guard lock(mutex_);
  const std::uint64_t id = nextId_++;
  shown_ = id;
  if (w != well_) {
    well_ = std::move(w);
    points_.clear();
    broomstick_.clear();
    error_.clear();
    const double bottom_m = std::min(well_->holeBottom_m(), well_->survey.back().md_m);
    std::vector<double> depths;
    for (int i = 1; i <= kDepths; ++i) depths.push_back(bottom_m * i / kDepths);
    try {
      broomstick_ = well::broomstick(*well_, frictions(), depths);
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }
  return id;
}

void WellBoard::record(std::uint64_t id, const telemetry::Advisory& a) {
  if (!a.well || !a.well->measured) return;
  std::lock_guard lock(mutex_);
  if (id != shown_) return;
  points_.push_back({a.well->bitDepth_m, a.well->operation, *a.well->measured});
  if (points_.size() > kMaxPoints) points_.pop_front();
}

std::string WellBoard::json() const {
  std::lock_guard lock(mutex_);
  nlohmann::json j;
  if (!well_) {
    j["well"] = nullptr;
    return j.dump();
  }
  j["well"] = well_->name;
  j["error"] = error_;
  j["frictions"] = frictions();
  const std::size_t nf = frictions().size();
  std::vector<double> depths;
  std::vector<std::vector<double>> pu(nf), so(nf), rot(nf), tq(nf);
  for (std::size_t i = 0; i < broomstick_.size(); ++i) {
    const well::BroomstickPoint& b = broomstick_[i];
    const std::size_t f = i % nf;
    if (f == 0) depths.push_back(b.bitDepth_m);
    pu[f].push_back(b.pickUpHookload_N);
    so[f].push_back(b.slackOffHookload_N);
    rot[f].push_back(b.rotatingHookload_N);
    tq[f].push_back(b.rotatingTorque_Nm);
  }
  j["bit_depth_m"] = depths;
  j["pick_up_hookload_N"] = pu;
  j["slack_off_hookload_N"] = so;
  j["rotating_hookload_N"] = rot;
  j["rotating_torque_Nm"] = tq;
  nlohmann::json pts = nlohmann::json::array();
  for (const Point& p : points_)
    pts.push_back({{"bit_depth_m", p.bitDepth_m}, {"operation", p.operation}, {"value", p.value}});
  j["measured"] = pts;
  return j.dump();
}

}  // namespace annulus::server
