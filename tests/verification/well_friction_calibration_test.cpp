// Friction calibration from surface measurements (docs/torque-drag.md sec. 8): figures made by
// the model itself at known coefficients are recovered (to 1e-6); with seeded Gaussian noise
// the estimates fall within 3 sigma of the truth; with the bit in the casing the open-hole
// coefficient is reported as not identifiable; a truth beyond the bounds stops at the bound.
#include <gtest/gtest.h>

#include <random>

#include "annulus/well/friction_calibration.hpp"
#include "annulus/well/well.hpp"

using namespace annulus;
using well::OperationKind;

namespace {

const std::string kJWell = ANNULUS_SOURCE_DIR "/models/wells/j-well.yaml";

std::vector<well::SurfaceMeasurement> synthetic(const well::Well& w, double cased, double open,
                                                const std::vector<double>& depths,
                                                std::mt19937* rng = nullptr, double sH = 0,
                                                double sT = 0) {
  std::vector<well::SurfaceMeasurement> out;
  const well::Trajectory path(w.survey);
  std::normal_distribution<double> n(0.0, 1.0);
  for (double d : depths) {
    const auto g = well::buildGrid(w, path, d);
    well::Operation op;
    op.casedFriction = cased;
    op.openFriction = open;
    well::SurfaceMeasurement m;
    m.bitDepth_m = d;
    op.kind = OperationKind::PickUp;
    m.pickUpHookload_N = well::solve(g, op, false).hookload_N + (rng ? sH * n(*rng) : 0.0);
    op.kind = OperationKind::SlackOff;
    m.slackOffHookload_N = well::solve(g, op, false).hookload_N + (rng ? sH * n(*rng) : 0.0);
    op.kind = OperationKind::RotatingOffBottom;
    m.rotatingTorque_Nm = well::solve(g, op, false).surfaceTorque_Nm + (rng ? sT * n(*rng) : 0.0);
    out.push_back(m);
  }
  return out;
}

TEST(WellFrictionCalibration, RecoversKnownCoefficientsFromNoiseFreeFigures) {
  const well::Well w = well::loadWellFile(kJWell);
  const auto m = synthetic(w, 0.17, 0.34, {1800, 2400, 3000});
  const auto c = well::calibrateFriction(w, m);
  ASSERT_TRUE(c.casedIdentifiable && c.openIdentifiable);
  EXPECT_NEAR(c.cased, 0.17, 1e-6);
  EXPECT_NEAR(c.open, 0.34, 1e-6);
  EXPECT_LT(c.rmsNormalisedResidual, 1e-6);
  EXPECT_GT(c.openSigma, 0.0);
  EXPECT_LT(c.openSigma, 0.05);
}

TEST(WellFrictionCalibration, NoisyFiguresWithinThreeSigma) {
  const well::Well w = well::loadWellFile(kJWell);
  std::mt19937 rng(20261218);
  const auto m = synthetic(w, 0.22, 0.28, {1600, 2000, 2400, 2800, 3000}, &rng, 5000.0, 500.0);
  well::FrictionCalibrationOptions o;
  o.hookloadSigma_N = 5000.0;
  o.torqueSigma_Nm = 500.0;
  const auto c = well::calibrateFriction(w, m, o);
  EXPECT_LT(std::abs(c.cased - 0.22), 3 * c.casedSigma) << c.cased << " +- " << c.casedSigma;
  EXPECT_LT(std::abs(c.open - 0.28), 3 * c.openSigma) << c.open << " +- " << c.openSigma;
  EXPECT_LT(c.rmsNormalisedResidual, 2.0);
}

TEST(WellFrictionCalibration, OpenHoleNotIdentifiableWithTheBitInTheCasing) {
  const well::Well w = well::loadWellFile(kJWell);  // casing to 1500 m
  const auto c = well::calibrateFriction(w, synthetic(w, 0.25, 0.3, {1200, 1450}));
  EXPECT_TRUE(c.casedIdentifiable);
  EXPECT_FALSE(c.openIdentifiable);
  EXPECT_TRUE(std::isinf(c.openSigma));
  EXPECT_NEAR(c.cased, 0.25, 1e-6);
}

TEST(WellFrictionCalibration, OneHookloadCannotSeparateTheTwo) {
  const well::Well w = well::loadWellFile(kJWell);
  auto m = synthetic(w, 0.2, 0.3, {3000});
  m[0].slackOffHookload_N.reset();
  m[0].rotatingTorque_Nm.reset();
  const auto c = well::calibrateFriction(w, m);
  EXPECT_TRUE(std::isinf(c.casedSigma));
  EXPECT_TRUE(std::isinf(c.openSigma));
  EXPECT_TRUE(std::isfinite(c.cased) && std::isfinite(c.open));
}

TEST(WellFrictionCalibration, TruthBeyondTheBoundsStopsAtTheBound) {
  const well::Well w = well::loadWellFile(kJWell);
  well::FrictionCalibrationOptions o;
  o.upperBound = 0.3;
  const auto c = well::calibrateFriction(w, synthetic(w, 0.2, 0.45, {2400, 3000}), o);
  EXPECT_DOUBLE_EQ(c.open, 0.3);
  EXPECT_TRUE(c.openAtBound);
  bool threw = false;
  try {
    well::calibrateFriction(w, {{5000.0, 1e5, {}, {}}});
  } catch (const InputError& e) {
    threw = e.problems().front().path == "measurements[0].bit_depth_m";
  }
  EXPECT_TRUE(threw);
}

}  // namespace
