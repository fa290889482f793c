// Unit conversions against published values (NIST SP 811, 2008 edition, appendix B.8/B.9),
// relative tolerance 1e-6 (the published tables give 7 significant figures).
#include "annulus/units/units.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "annulus/core/error.hpp"

using namespace annulus;
using namespace annulus::units;

namespace {
void expectRel(double actual, double expected, double rel = 1e-6) {
  EXPECT_NEAR(actual, expected, std::abs(expected) * rel) << "actual " << actual;
}
}  // namespace

TEST(Units, NistPublishedFactors) {
  expectRel(toSI(1.0, "psi", Quantity::Pressure), 6.894757e3);
  expectRel(toSI(1.0, "bar", Quantity::Pressure), 1e5, 1e-15);
  expectRel(toSI(1.0, "ft.lbf", Quantity::Torque), 1.355818);
  expectRel(toSI(1.0, "kft.lbf", Quantity::Torque), 1.355818e3);
  expectRel(toSI(1.0, "lbf", Quantity::Force), 4.448222);
  expectRel(toSI(1.0, "klbf", Quantity::Force), 4.448222e3);
  expectRel(toSI(1.0, "tf", Quantity::Force), 9.80665e3, 1e-15);
  expectRel(toSI(1.0, "kkgf", Quantity::Force), 9.80665e3, 1e-15);
  expectRel(toSI(1.0, "kdaN", Quantity::Force), 1e4, 1e-15);
  expectRel(toSI(1.0, "galUS/min", Quantity::FlowRate), 6.309020e-5);
  expectRel(toSI(1.0, "bbl/min", Quantity::FlowRate), 0.158987294928 / 60.0, 1e-15);
  expectRel(toSI(50.0, "L/min", Quantity::FlowRate), 50e-3 / 60.0, 1e-15);
  expectRel(toSI(1.0, "lbm/galUS", Quantity::Density), 1.198264e2);
  expectRel(toSI(1.0, "g/cm3", Quantity::Density), 1e3, 1e-15);
  expectRel(toSI(1.2, "SG", Quantity::Density), 1200.0, 1e-15);
  expectRel(toSI(1.0, "lbf/100ft2", Quantity::YieldStress), 4.788026e1 / 100.0);
  expectRel(toSI(25.0, "cP", Quantity::DynamicViscosity), 0.025, 1e-15);
  expectRel(toSI(10.0, "cSt", Quantity::KinematicViscosity), 1e-5, 1e-15);
  expectRel(toSI(100.0, "rpm", Quantity::RotarySpeed), 10.471976);
  expectRel(toSI(1.0, "in", Quantity::Length), 0.0254, 1e-15);
  expectRel(toSI(1.0, "ft", Quantity::Length), 0.3048, 1e-15);
  expectRel(toSI(1.0, "ft/h", Quantity::Velocity), 8.466667e-5);
}

TEST(Units, RoundTripEveryUnit) {
  for (Quantity q : {Quantity::RotarySpeed, Quantity::Force, Quantity::Torque, Quantity::FlowRate,
                     Quantity::Density, Quantity::Pressure, Quantity::DynamicViscosity,
                     Quantity::KinematicViscosity, Quantity::Length, Quantity::YieldStress,
                     Quantity::Velocity, Quantity::Mass}) {
    const auto list = unitsOf(q);
    ASSERT_FALSE(list.empty()) << quantityName(q);
    for (const auto& u : list) expectRel(fromSI(toSI(3.7, u, q), u, q), 3.7, 1e-14);
    // The SI unit itself is listed with factor 1.
    EXPECT_DOUBLE_EQ(factorToSI(siUnit(q), q), 1.0) << quantityName(q);
  }
}

TEST(Units, UnknownUnitNamesUnitAndQuantity) {
  try {
    toSI(1.0, "furlong", Quantity::Length, "string.length");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].path, "string.length");
    EXPECT_NE(e.problems()[0].message.find("furlong"), std::string::npos);
    EXPECT_NE(e.problems()[0].message.find("length"), std::string::npos);
    EXPECT_NE(e.problems()[0].message.find("ft"), std::string::npos);  // lists allowed units
  }
}

TEST(Units, MismatchedUnitSaysWhichQuantityItBelongsTo) {
  try {
    toSI(1.0, "psi", Quantity::Torque);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.problems()[0].message.find("pressure unit, not a torque unit"), std::string::npos)
        << e.what();
  }
}

TEST(Units, ChannelTableCoversRequiredMnemonics) {
  for (const char* m : {"RPMA", "TQA", "WOBA", "HKLA", "MFIA", "SPPA", "MDIA", "PV", "YP", "DBTM",
                        "DMEA", "ROPA"}) {
    const Channel* ch = findChannel(m);
    ASSERT_NE(ch, nullptr) << m;
    // Both default units convert for the channel's quantity.
    EXPECT_GT(factorToSI(ch->metricUnit, ch->quantity), 0.0) << m;
    EXPECT_GT(factorToSI(ch->oilfieldUnit, ch->quantity), 0.0) << m;
  }
}

TEST(Units, ChannelConversionAndErrors) {
  EXPECT_NEAR(channelToSI("TQA", 2.0, "kN.m"), 2000.0, 1e-9);
  EXPECT_NEAR(channelToSI("WOBA", 10.0, "klbf"), 44482.216152605, 1e-6);
  EXPECT_NEAR(channelToSI("MDIA", 10.0, "ppg"), 1198.264, 1e-3);
  try {
    channelToSI("XYZQ", 1.0, "rpm", "frame[3]");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.problems()[0].path, "frame[3].mnemonic");
  }
  try {
    channelToSI("RPMA", 1.0, "psi", "frame[3]");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.problems()[0].path, "frame[3].unit");
  }
  try {
    channelToSI("RPMA", std::nan(""), "rpm", "frame[3]");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.problems()[0].path, "frame[3].value");
  }
}
