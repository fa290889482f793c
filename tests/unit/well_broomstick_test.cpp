// Broomstick sweep, depth ranges and the measured-points CSV (annulus/well/broomstick.hpp).
#include <gtest/gtest.h>

#include "annulus/well/broomstick.hpp"
#include "support/well_cases.hpp"

using namespace annulus;
using namespace annulus::test;

namespace {

std::string firstPath(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.problems().front().path;
  }
  return "(no error)";
}

}  // namespace

// The interleaved sweep is the same arithmetic as one operation at a time: equal to round-off.
TEST(WellBroomstick, MatchesSingleOperationsAtEachDepth) {
  well::Well w = simpleWell({{0, 0, 0}, {500, 0, 0}, {1100, 60, 30}, {2000, 60, 30}}, 0.3);
  const auto pts = well::broomstick(w, {0.15, 0.35}, {1000.0, 2000.0});
  ASSERT_EQ(pts.size(), 4u);
  for (const auto& p : pts) {
    w.bitDepth_m = p.bitDepth_m;
    const well::Trajectory path(w.survey);
    const auto g = well::buildGrid(w, path, p.bitDepth_m);
    well::Operation op;
    op.friction = p.friction;
    op.kind = well::OperationKind::PickUp;
    EXPECT_DOUBLE_EQ(p.pickUpHookload_N, well::solve(g, op).hookload_N);
    op.kind = well::OperationKind::SlackOff;
    EXPECT_DOUBLE_EQ(p.slackOffHookload_N, well::solve(g, op).hookload_N);
    op.kind = well::OperationKind::RotatingOffBottom;
    EXPECT_DOUBLE_EQ(p.rotatingTorque_Nm, well::solve(g, op).surfaceTorque_Nm);
    EXPECT_GT(p.pickUpHookload_N, p.rotatingHookload_N);
    EXPECT_LT(p.slackOffHookload_N, p.rotatingHookload_N);
  }
  // A shallower bit: the top pipe is shortened; less string, less weight.
  EXPECT_LT(pts[0].rotatingHookload_N, pts[2].rotatingHookload_N);
}

TEST(WellBroomstick, DepthRangeIsInclusiveAndChecked) {
  const auto d = well::depthRange(100, 500, 100);
  ASSERT_EQ(d.size(), 5u);
  EXPECT_DOUBLE_EQ(d.back(), 500.0);
  EXPECT_EQ(firstPath([] { well::depthRange(100, 500, 0); }), "depths");
  EXPECT_EQ(firstPath([] { well::depthRange(500, 100, 10); }), "depths");
}

TEST(WellMeasuredCsv, ParsesOptionalCellsAndNamesBadOnes) {
  const auto m = well::parseMeasuredCsv(
      "bit_depth_m,pick_up_hookload_N,rotating_torque_Nm\n1000,5e5,\n1500,,12000\n", "m.csv");
  ASSERT_EQ(m.size(), 2u);
  EXPECT_DOUBLE_EQ(*m[0].pickUpHookload_N, 5e5);
  EXPECT_FALSE(m[0].rotatingTorque_Nm.has_value());
  EXPECT_DOUBLE_EQ(*m[1].rotatingTorque_Nm, 12000.0);
  EXPECT_EQ(firstPath([] { well::parseMeasuredCsv("bit_depth_m,hook\n1,2\n", "m.csv"); }),
            "m.csv:1.hook");
  EXPECT_EQ(
      firstPath([] { well::parseMeasuredCsv("bit_depth_m,pick_up_hookload_N\n1,x\n", "m.csv"); }),
      "m.csv:2.pick_up_hookload_N");
  EXPECT_EQ(firstPath([] { well::parseMeasuredCsv("pick_up_hookload_N\n1\n", "m.csv"); }),
            "m.csv:1");
}
