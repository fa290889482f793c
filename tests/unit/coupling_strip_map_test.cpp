// Strip <-> node transfer: force conservation and power consistency to round-off (1e-12).
#include <gtest/gtest.h>

#include <cmath>

#include "annulus/core/error.hpp"
#include "annulus/coupling/strip_map.hpp"

using annulus::coupling::StripMap;

namespace {
std::vector<double> uniformNodes(double L, int elements) {
  std::vector<double> z;
  for (int i = 0; i <= elements; ++i) z.push_back(L * i / elements);
  return z;
}
}  // namespace

TEST(StripMap, ConservesForceAndPower) {
  for (auto [elements, strips] : {std::pair{200, 10}, {37, 10}, {10, 37}, {5, 1}}) {
    StripMap map(20.0, strips, uniformNodes(20.0, elements));
    Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(strips, -3.0, 5.0);  // N/m per strip
    const Eigen::VectorXd F = map.toNodes(q);
    double totalStrip = 0;
    for (int k = 0; k < strips; ++k) totalStrip += q(k) * map.stations()[k].length_m();
    EXPECT_NEAR(F.sum(), totalStrip, 1e-12 * (1 + std::abs(totalStrip)));
    Eigen::VectorXd v(elements + 1);
    for (int i = 0; i <= elements; ++i) v(i) = std::sin(0.3 * i) + 0.1 * i;
    const Eigen::VectorXd vs = map.toStrips(v);
    double stripPower = 0;
    for (int k = 0; k < strips; ++k) stripPower += q(k) * map.stations()[k].length_m() * vs(k);
    EXPECT_NEAR(F.dot(v), stripPower, 1e-12 * (1 + std::abs(stripPower)));
  }
}

TEST(StripMap, ReproducesLinearFieldsExactly) {
  StripMap map(20.0, 7, uniformNodes(20.0, 33));
  Eigen::VectorXd u(34);
  for (int i = 0; i <= 33; ++i) u(i) = 2.0 + 0.5 * (20.0 * i / 33);
  const Eigen::VectorXd us = map.toStrips(u);
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(us(k), 2.0 + 0.5 * map.stations()[k].z_m, 1e-12);
}

TEST(StripMap, RejectsBadLayout) {
  EXPECT_THROW(StripMap(20.0, 0, uniformNodes(20.0, 10)), annulus::InputError);
  EXPECT_THROW(StripMap(-1.0, 3, uniformNodes(20.0, 10)), annulus::InputError);
  EXPECT_THROW(StripMap(20.0, 3, {0.0, 5.0, 5.0, 20.0}), annulus::InputError);
}
