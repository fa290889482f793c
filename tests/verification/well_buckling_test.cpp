// Buckling limits against their formulas and a string pushed past them (docs/torque-drag.md
// sec. 3). Tolerances: formulas to 1e-12 relative; the curved-hole form tends to the straight
// one as the curvature vanishes (1e-6 at k = 1e-9 1/m).
#include <gtest/gtest.h>

#include <cmath>

#include "support/well_cases.hpp"

using namespace annulus;
using namespace annulus::test;
using well::BucklingState;
using well::OperationKind;

namespace {

TEST(WellBucklingDawsonPaslay, SinusoidalAndHelicalLimitsMatchFormulas) {
  const double EI = 2.07e11 * kPi * (std::pow(0.127, 4) - std::pow(0.1086, 4)) / 64.0;
  const double w = 250.0, a = deg(70), rc = 0.5 * (0.2159 - 0.127);
  const auto l = well::straightHoleLimits(EI, w, a, rc);
  const double fs = 2.0 * std::sqrt(EI * w * std::sin(a) / rc);
  EXPECT_NEAR(l.sinusoidal_N, fs, 1e-12 * fs);
  EXPECT_NEAR(l.helical_N, 2.0 * std::sqrt(2.0) * std::sqrt(EI * w * std::sin(a) / rc), 1e-12 * fs);
  const auto c0 = well::curvedHoleLimits(EI, w, a, rc, 1e-9);
  EXPECT_NEAR(c0.sinusoidal_N, fs, 1e-6 * fs);
  // A build (compression pressing the string onto the low side) raises the limit.
  const double k = deg(3) / 30.0;
  const auto c = well::curvedHoleLimits(EI, w, a, rc, k);
  const double expected =
      4 * EI * k / rc * (1 + std::sqrt(1 + w * rc * std::sin(a) / (4 * EI * k * k)));
  EXPECT_NEAR(c.sinusoidal_N, expected, 1e-12 * expected);
  EXPECT_GT(c.sinusoidal_N, fs);
  EXPECT_EQ(well::classify(-0.99 * fs, l), BucklingState::None);
  EXPECT_EQ(well::classify(-1.01 * fs, l), BucklingState::Sinusoidal);
  EXPECT_EQ(well::classify(-1.01 * l.helical_N, l), BucklingState::Helical);
  EXPECT_EQ(well::classify(+10.0 * l.helical_N, l), BucklingState::None);  // tension
}

// Vertical hole: the inclined forms vanish; the near-vertical limits (Wu, Juvkam-Wold & Lu 1993)
// 2.55 and 5.55 (E I w^2)^(1/3) hold instead, to 1e-12 relative.
TEST(WellBucklingVerticalWu, VerticalLimitsMatchFormulas) {
  const double EI = 7.3e6, w = 920.0;
  const auto l = well::straightHoleLimits(EI, w, 0.0, 0.03);
  const double c = std::cbrt(EI * w * w);
  EXPECT_NEAR(l.sinusoidal_N, 2.55 * c, 1e-12 * c);
  EXPECT_NEAR(l.helical_N, 5.55 * c, 1e-12 * c);
}

// A horizontal string pushed into the hole (sliding with weight on bit): the compression grows
// from WOB at the bit by mu w per metre upwards. Below the sinusoidal limit nothing is flagged;
// past it the top of the string is flagged from the surface to where the compression equals F_s
// (within one 1 m cell); past the helical limit everywhere, the whole string is helical.
TEST(WellBucklingPushedString, StringPastTheLimitsIsFlagged) {
  const double mu = 0.3, L = 1000.0;
  const well::Well w = simpleWell({{0, 90, 0}, {L, 90, 0}}, mu);
  const auto& c = w.stringComponents[0];
  const double wt = well::buoyedWeight_N_m(c, w.mudDensity_kg_m3);
  const auto l =
      well::straightHoleLimits(well::bendingStiffness_Nm2(c), wt, deg(90), 0.5 * (0.2159 - 0.127));
  ASSERT_LT(0.3 * l.sinusoidal_N + mu * wt * L, l.sinusoidal_N);
  const auto below = solveOp(w, op(OperationKind::Sliding, 0.3 * l.sinusoidal_N));
  EXPECT_TRUE(below.buckled.empty());

  const double wob = 0.8 * l.sinusoidal_N;
  const auto part = solveOp(w, op(OperationKind::Sliding, wob));
  ASSERT_EQ(part.buckled.size(), 1u);
  EXPECT_EQ(part.buckled[0].worst, BucklingState::Sinusoidal);
  EXPECT_NEAR(part.buckled[0].topMd_m, 0.0, 1e-9);
  const double onset_m = L - (l.sinusoidal_N - wob) / (mu * wt);
  EXPECT_NEAR(part.buckled[0].bottomMd_m, onset_m, 1.0);
  EXPECT_NEAR(part.stations.front().sinusoidalLimit_N, l.sinusoidal_N, 1e-9 * l.sinusoidal_N);
  EXPECT_EQ(part.stations.back().buckling, BucklingState::None);

  const auto past = solveOp(w, op(OperationKind::Sliding, 1.01 * l.helical_N));
  ASSERT_EQ(past.buckled.size(), 1u);
  EXPECT_EQ(past.buckled[0].worst, BucklingState::Helical);
  EXPECT_NEAR(past.buckled[0].topMd_m, 0.0, 1e-9);
  EXPECT_NEAR(past.buckled[0].bottomMd_m, L, 1e-9);
  // Pulling out the same string is in tension: nothing buckles.
  EXPECT_TRUE(solveOp(w, op(OperationKind::PickUp)).buckled.empty());
}

}  // namespace
