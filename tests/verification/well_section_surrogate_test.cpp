// The surrogate's section inside the soft-string well (docs/torque-drag.md sec. 7): a well made
// only of the model's 20 m section gives the surrogate's torque exactly (to the last bit); in a
// longer well the surface torque is the soft-string above plus the section; a hole that does not
// match leaves the soft-string throughout.
#include <gtest/gtest.h>

#include "annulus/advisory/advisor.hpp"
#include "annulus/well/section.hpp"
#include "support/well_cases.hpp"

using namespace annulus;
using namespace annulus::test;
using well::OperationKind;

namespace {

const std::string kModel = ANNULUS_SOURCE_DIR "/models/slimhole-76mm/model.json";

well::Well slimWell(std::vector<StationDeg> survey, double openHole_m = 0.076) {
  well::Well w = simpleWell(survey, 0.3621, 1000.0);
  const double end_m = w.survey.back().md_m;
  w.holeSections.clear();
  if (end_m > 20.0) w.holeSections.push_back({0.0, end_m - 20.0, 0.1016, 0.2, true});
  w.holeSections.push_back({std::max(0.0, end_m - 20.0), end_m, openHole_m, 0.3621, false});
  auto& c = w.stringComponents[0];
  c.outerDiameter_m = 0.071;
  c.innerDiameter_m = 0.061;
  c.youngsModulus_Pa = 205e9;
  w.operations.rotarySpeed_rpm = 600;
  return w;
}

OperatingPoint conditions() {
  OperatingPoint p;
  p.flowRate_L_min = 50;
  p.kinematicViscosity_m2_s = 1e-6;
  p.formationModulus_Pa = 52e9;
  p.pumpPressure_Pa = 0.5e6;
  return p;
}

TEST(WellSectionSurrogate, TwentyMetreSectionAloneGivesTheSurrogateTorqueExactly) {
  const auto advisor = Advisor::fromFile(kModel);
  const well::Well w = slimWell({{0, 90, 0}, {20, 90, 0}});
  const auto r =
      well::torqueWithSection(w, *advisor, OperationKind::RotatingOffBottom, conditions());
  ASSERT_TRUE(r.section.fromSurrogate) << r.section.note;
  const Prediction p = advisor->predict(r.section.point);
  EXPECT_EQ(r.surfaceTorque_Nm, p.frictionTorque_Nm.mean);
  EXPECT_EQ(r.surfaceTorqueSigma_Nm, p.frictionTorque_Nm.std);
  EXPECT_GT(p.frictionTorque_Nm.mean, 0.0);
  EXPECT_DOUBLE_EQ(r.section.interval.topMd_m, 0.0);
  EXPECT_DOUBLE_EQ(r.section.interval.bottomMd_m, 20.0);
  EXPECT_DOUBLE_EQ(r.section.point.rotarySpeed_rpm, 600.0);
  EXPECT_DOUBLE_EQ(r.section.point.frictionCoefficient, 0.3621);
}

TEST(WellSectionSurrogate, LongerWellAddsSoftStringAboveAndBitTorque) {
  const auto advisor = Advisor::fromFile(kModel);
  well::Well w = slimWell({{0, 0, 0}, {300, 0, 0}, {750, 90, 0}, {770, 90, 0}});
  w.operations.weightOnBit_N = 5000;
  w.operations.bitTorque_Nm = 80;
  const auto r = well::torqueWithSection(w, *advisor, OperationKind::Drilling, conditions());
  ASSERT_TRUE(r.section.fromSurrogate) << r.section.note;
  EXPECT_DOUBLE_EQ(r.section.interval.topMd_m, 750.0);
  // The soft-string part equals a soft-string sweep whose string stops torquing at 750 m.
  const well::Trajectory path(w.survey);
  well::TorqueDragOptions o;
  o.extraBreakpoints_m = {750.0};
  well::Operation op = well::operationFor(OperationKind::Drilling, w.operations);
  op.torqueInterval = well::Operation::TorqueInterval{750.0, 770.0, 0.0};
  const double above = well::solve(well::buildGrid(w, path, 770.0, o), op).surfaceTorque_Nm - 80;
  EXPECT_NEAR(r.softStringTorque_Nm, above, 1e-9 * above);
  EXPECT_NEAR(r.surfaceTorque_Nm, above + r.section.frictionTorque_Nm.mean + 80.0, 1e-9 * above);
  EXPECT_DOUBLE_EQ(r.section.point.feedForce_N, 5000.0);
}

TEST(WellSectionSurrogate, MismatchedHoleStaysSoftString) {
  const auto advisor = Advisor::fromFile(kModel);
  const well::Well w = slimWell({{0, 90, 0}, {20, 90, 0}}, 0.0889);
  const auto r =
      well::torqueWithSection(w, *advisor, OperationKind::RotatingOffBottom, conditions());
  EXPECT_FALSE(r.section.fromSurrogate);
  EXPECT_NE(r.section.note.find("hole diameter"), std::string::npos) << r.section.note;
  const double soft = solveOp(w, op(OperationKind::RotatingOffBottom)).surfaceTorque_Nm;
  EXPECT_DOUBLE_EQ(r.surfaceTorque_Nm, soft);
}

}  // namespace
