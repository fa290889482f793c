#pragma once
// The one units module: Energistics unit symbols -> SI, by quantity, and the WITS/WITSML channel
// mnemonic table. Everything inside annulus is SI; conversions happen only at the edges, through
// here.
#include <string>
#include <string_view>
#include <vector>

namespace annulus::units {

enum class Quantity {
  RotarySpeed,         // SI: rad/s
  Force,               // N
  Torque,              // N.m
  FlowRate,            // m3/s
  Density,             // kg/m3
  Pressure,            // Pa
  DynamicViscosity,    // Pa.s
  KinematicViscosity,  // m2/s
  Length,              // m
  YieldStress,         // Pa
  Velocity,            // m/s
  LinearMass,          // kg/m (pipe weight per length: lbm/ft)
  PlaneAngle,          // rad
  DoglegSeverity,      // rad/m (curvature: dega/30m, dega/100ft)
  Mass,                // kg (read as weight on force channels, see channelToSI)
};

// Standard acceleration of gravity (CGPM 1901, exact): a mass unit on a force channel (hookload
// or WOB in t, kg, klbm, as rigs report them) means the weight of that mass, m g0.
inline constexpr double kStandardGravity_m_s2 = 9.80665;

const char* quantityName(Quantity q);  // "rotary speed", "force", ...
const char* siUnit(Quantity q);        // "rad/s", "N", ...

// value [unit] -> SI. Throws InputError at `path` when the unit is unknown or belongs to another
// quantity (the message names the unit, the quantity and the allowed symbols).
double toSI(double value, std::string_view unit, Quantity q, const std::string& path = "unit");
double fromSI(double valueSI, std::string_view unit, Quantity q, const std::string& path = "unit");
// The factor f with SI = f * value (all supported units are linear).
double factorToSI(std::string_view unit, Quantity q, const std::string& path = "unit");
// Canonical symbols accepted for q (aliases not listed).
std::vector<std::string> unitsOf(Quantity q);

// A WITS/WITSML channel (mnemonic as in WITS record 1 / WITSML log curves).
struct Channel {
  std::string_view mnemonic;     // "RPMA"
  std::string_view description;  // "rotary speed, surface average"
  Quantity quantity;
  std::string_view metricUnit;    // default unit on metric rigs
  std::string_view oilfieldUnit;  // default unit on oilfield-unit rigs
};

const std::vector<Channel>& channels();
// nullptr when unknown.
const Channel* findChannel(std::string_view mnemonic);
// Converts a telemetry value of `mnemonic` given in `unit` to SI; InputError names
// "<path>.mnemonic" or "<path>.unit" when either is wrong. On a force channel a mass unit
// (t, kg, klbm, lbm) is read as the weight of that mass: value x factor x kStandardGravity_m_s2.
double channelToSI(std::string_view mnemonic, double value, std::string_view unit,
                   const std::string& path = "telemetry");

}  // namespace annulus::units
