// Convergence of the soft-string sweep with the integration step and with the survey spacing
// (docs/torque-drag.md sec. 5).
#include <gtest/gtest.h>

#include <cmath>

#include "support/well_cases.hpp"

using namespace annulus;
using namespace annulus::test;
using well::OperationKind;

namespace {

// A J-well with a build, a 3-D turn and a long tangent; weight and tension both matter.
well::Well jWell() {
  return simpleWell({{0, 0, 0}, {800, 0, 0}, {1400, 60, 10}, {1700, 75, 40}, {3000, 75, 40}}, 0.25);
}

// The 1 m default step: the surface figures agree with a 1/16 m sweep to 1e-7 relative (measured
// 6e-13 pick-up, 8e-9 slack-off, 6e-8 rotating torque), and a 10x finer step cuts the error at
// least 10x. Where tension and weight cancel inside a build (N = 0, a kink in N(F)) the sweep
// drops from fourth to about second order; pick-up, which never crosses N = 0 here, keeps RK4's
// order (a 30 m step is within 1e-8).
TEST(WellConvergenceStep, SurfaceFiguresConvergeWithTheIntegrationStep) {
  const well::Well w = jWell();
  for (OperationKind k :
       {OperationKind::PickUp, OperationKind::SlackOff, OperationKind::RotatingOffBottom}) {
    const bool torque = k == OperationKind::RotatingOffBottom;
    auto value = [&](double h) {
      const auto r = solveOp(w, op(k), h);
      return torque ? r.surfaceTorque_Nm : r.hookload_N;
    };
    const double ref = value(1.0 / 16.0);
    auto err = [&](double h) { return std::abs(value(h) - ref) / std::abs(ref); };
    EXPECT_LT(err(1.0), 1e-7) << well::toString(k);
    EXPECT_LT(err(1.0), 0.1 * err(10.0)) << well::toString(k);
    if (k == OperationKind::PickUp) {
      EXPECT_LT(err(30.0), 1e-8);
    }
  }
}

// A smooth path that minimum curvature does not reproduce exactly: the build rate grows
// linearly with MD (inclination quadratic in MD). Surveyed every 90, 30, 10 and 3.33 m, the
// hookload converges as the survey gets denser; the error falls at least 5x per 3x refinement
// (second order would give 9x).
TEST(WellConvergenceSurveySpacing, HookloadConvergesWithSurveySpacing) {
  auto surveyed = [](double spacing_m) {
    std::vector<StationDeg> s;
    const double L = 1800.0;
    const int n = static_cast<int>(std::round(L / spacing_m));
    for (int i = 0; i <= n; ++i) {
      const double md = L * i / n;
      s.push_back({md, 90.0 * (md / L) * (md / L), 20.0 * md / L});
    }
    return simpleWell(s, 0.3);
  };
  const double ref = solveOp(surveyed(0.5), op(OperationKind::PickUp), 0.5).hookload_N;
  std::vector<double> err;
  for (double sp : {90.0, 30.0, 10.0, 10.0 / 3.0})
    err.push_back(std::abs(solveOp(surveyed(sp), op(OperationKind::PickUp)).hookload_N - ref) /
                  ref);
  for (std::size_t i = 0; i + 1 < err.size(); ++i)
    EXPECT_GT(err[i] / err[i + 1], 5.0) << "spacing step " << i;
  EXPECT_LT(err.back(), 1e-4);
}

}  // namespace
