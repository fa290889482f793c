// The field units the well file uses: linear mass, plane angle, dogleg severity.
#include <gtest/gtest.h>

#include <cmath>

#include "annulus/core/error.hpp"
#include "annulus/units/units.hpp"

using namespace annulus::units;

TEST(WellUnits, LinearMassAngleAndDoglegConvertExactly) {
  EXPECT_NEAR(toSI(1.0, "lbm/ft", Quantity::LinearMass), 0.45359237 / 0.3048, 1e-15);
  EXPECT_NEAR(toSI(19.5, "lb/ft", Quantity::LinearMass), 19.5 * 0.45359237 / 0.3048, 1e-13);
  EXPECT_NEAR(toSI(180.0, "dega", Quantity::PlaneAngle), M_PI, 1e-15);
  EXPECT_NEAR(toSI(3.0, "deg/100ft", Quantity::DoglegSeverity), 3.0 * M_PI / 180 / 30.48, 1e-15);
  EXPECT_NEAR(fromSI(M_PI / 180 / 30.0, "dega/30m", Quantity::DoglegSeverity), 1.0, 1e-12);
  EXPECT_THROW(toSI(1.0, "ppg", Quantity::LinearMass), annulus::InputError);
}
