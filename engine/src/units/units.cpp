// Conversion factors are exact by definition where a definition exists (NIST SP 811, 2008):
// in = 0.0254 m, ft = 0.3048 m, lbf = 4.4482216152605 N, galUS = 3.785411784e-3 m3,
// bbl (US oil barrel, 42 galUS) = 0.158987294928 m3, lbm = 0.45359237 kg, psi = lbf/in2,
// kgf = 9.80665 N. SG (specific gravity) is taken relative to water at 1000 kg/m3, the drilling
// convention (1 SG = 8.345 ppg), stated here because it is a convention, not a definition.
#include "annulus/units/units.hpp"

#include <cmath>

#include "annulus/core/constants.hpp"
#include "annulus/core/error.hpp"

namespace annulus::units {

namespace {

constexpr double kInch_m = 0.0254;
constexpr double kFoot_m = 0.3048;
constexpr double kLbf_N = 4.4482216152605;
constexpr double kGalUS_m3 = 3.785411784e-3;
constexpr double kBbl_m3 = 0.158987294928;
constexpr double kLbm_kg = 0.45359237;
constexpr double kKgf_N = 9.80665;
constexpr double kPsi_Pa = kLbf_N / (kInch_m * kInch_m);

struct UnitDef {
  std::string_view symbol;
  Quantity quantity;
  double factorToSI;
  bool canonical;  // listed in unitsOf(); aliases are accepted but not listed
};

// Long by design: a table of data, one row per unit symbol, read top to bottom.
const std::vector<UnitDef>& table() {
  using Q = Quantity;
  static const std::vector<UnitDef> t = {
      // rotary speed
      {"rad/s", Q::RotarySpeed, 1.0, true},
      {"rpm", Q::RotarySpeed, 2.0 * kPi / 60.0, true},
      {"c/min", Q::RotarySpeed, 2.0 * kPi / 60.0, false},
      {"Hz", Q::RotarySpeed, 2.0 * kPi, true},
      {"c/s", Q::RotarySpeed, 2.0 * kPi, false},
      // force
      {"N", Q::Force, 1.0, true},
      {"kN", Q::Force, 1e3, true},
      {"daN", Q::Force, 10.0, true},
      {"kdaN", Q::Force, 1e4, true},
      {"lbf", Q::Force, kLbf_N, true},
      {"klbf", Q::Force, 1e3 * kLbf_N, true},
      {"kgf", Q::Force, kKgf_N, true},
      {"tf", Q::Force, 1e3 * kKgf_N, true},
      {"kkgf", Q::Force, 1e3 * kKgf_N, true},
      // torque
      {"N.m", Q::Torque, 1.0, true},
      {"N m", Q::Torque, 1.0, false},
      {"Nm", Q::Torque, 1.0, false},
      {"kN.m", Q::Torque, 1e3, true},
      {"kNm", Q::Torque, 1e3, false},
      {"ft.lbf", Q::Torque, kFoot_m * kLbf_N, true},
      {"lbf.ft", Q::Torque, kFoot_m * kLbf_N, false},
      {"ft-lbf", Q::Torque, kFoot_m * kLbf_N, false},
      {"kft.lbf", Q::Torque, 1e3 * kFoot_m * kLbf_N, true},
      {"klbf.ft", Q::Torque, 1e3 * kFoot_m * kLbf_N, false},
      // flow rate
      {"m3/s", Q::FlowRate, 1.0, true},
      {"m3/min", Q::FlowRate, 1.0 / 60.0, true},
      {"m3/h", Q::FlowRate, 1.0 / 3600.0, true},
      {"L/min", Q::FlowRate, 1e-3 / 60.0, true},
      {"l/min", Q::FlowRate, 1e-3 / 60.0, false},
      {"L/s", Q::FlowRate, 1e-3, true},
      {"galUS/min", Q::FlowRate, kGalUS_m3 / 60.0, true},
      {"gpm", Q::FlowRate, kGalUS_m3 / 60.0, false},
      {"bbl/min", Q::FlowRate, kBbl_m3 / 60.0, true},
      // density
      {"kg/m3", Q::Density, 1.0, true},
      {"g/cm3", Q::Density, 1e3, true},
      {"kg/L", Q::Density, 1e3, false},
      {"lbm/galUS", Q::Density, kLbm_kg / kGalUS_m3, true},
      {"ppg", Q::Density, kLbm_kg / kGalUS_m3, false},
      {"lbm/ft3", Q::Density, kLbm_kg / (kFoot_m * kFoot_m * kFoot_m), true},
      {"SG", Q::Density, 1e3, true},
      // pressure
      {"Pa", Q::Pressure, 1.0, true},
      {"kPa", Q::Pressure, 1e3, true},
      {"MPa", Q::Pressure, 1e6, true},
      {"bar", Q::Pressure, 1e5, true},
      {"psi", Q::Pressure, kPsi_Pa, true},
      {"kpsi", Q::Pressure, 1e3 * kPsi_Pa, true},
      // dynamic viscosity
      {"Pa.s", Q::DynamicViscosity, 1.0, true},
      {"mPa.s", Q::DynamicViscosity, 1e-3, true},
      {"cP", Q::DynamicViscosity, 1e-3, true},
      {"P", Q::DynamicViscosity, 0.1, true},
      // kinematic viscosity
      {"m2/s", Q::KinematicViscosity, 1.0, true},
      {"mm2/s", Q::KinematicViscosity, 1e-6, true},
      {"cSt", Q::KinematicViscosity, 1e-6, true},
      {"St", Q::KinematicViscosity, 1e-4, true},
      // length
      {"m", Q::Length, 1.0, true},
      {"mm", Q::Length, 1e-3, true},
      {"cm", Q::Length, 1e-2, true},
      {"km", Q::Length, 1e3, true},
      {"in", Q::Length, kInch_m, true},
      {"ft", Q::Length, kFoot_m, true},
      // yield stress (a pressure-like stress; oilfield lbf/100ft2)
      {"Pa", Q::YieldStress, 1.0, true},
      {"lbf/100ft2", Q::YieldStress, kLbf_N / (100.0 * kFoot_m * kFoot_m), true},
      {"dyne/cm2", Q::YieldStress, 0.1, true},
      // velocity (rate of penetration, annular velocity)
      {"m/s", Q::Velocity, 1.0, true},
      {"m/min", Q::Velocity, 1.0 / 60.0, true},
      {"m/h", Q::Velocity, 1.0 / 3600.0, true},
      {"ft/min", Q::Velocity, kFoot_m / 60.0, true},
      {"ft/h", Q::Velocity, kFoot_m / 3600.0, true},
      // linear mass (pipe weight per length, "lb/ft" in the field)
      {"kg/m", Q::LinearMass, 1.0, true},
      {"lbm/ft", Q::LinearMass, kLbm_kg / kFoot_m, true},
      {"lb/ft", Q::LinearMass, kLbm_kg / kFoot_m, false},
      // plane angle
      {"rad", Q::PlaneAngle, 1.0, true},
      {"dega", Q::PlaneAngle, kPi / 180.0, true},
      {"deg", Q::PlaneAngle, kPi / 180.0, false},
      // dogleg severity (curvature of the well path)
      {"rad/m", Q::DoglegSeverity, 1.0, true},
      {"dega/30m", Q::DoglegSeverity, kPi / 180.0 / 30.0, true},
      {"deg/30m", Q::DoglegSeverity, kPi / 180.0 / 30.0, false},
      {"dega/100ft", Q::DoglegSeverity, kPi / 180.0 / (100.0 * kFoot_m), true},
      {"deg/100ft", Q::DoglegSeverity, kPi / 180.0 / (100.0 * kFoot_m), false},
      // mass (on force channels read as weight, channelToSI)
      {"kg", Q::Mass, 1.0, true},
      {"t", Q::Mass, 1e3, true},
      {"lbm", Q::Mass, kLbm_kg, true},
      {"klbm", Q::Mass, 1e3 * kLbm_kg, true},
  };
  return t;
}

std::string joinedUnits(Quantity q) {
  std::string out;
  for (const auto& u : unitsOf(q)) out += (out.empty() ? "" : ", ") + u;
  return out;
}

}  // namespace

const char* quantityName(Quantity q) {
  switch (q) {
    case Quantity::RotarySpeed:
      return "rotary speed";
    case Quantity::Force:
      return "force";
    case Quantity::Torque:
      return "torque";
    case Quantity::FlowRate:
      return "flow rate";
    case Quantity::Density:
      return "density";
    case Quantity::Pressure:
      return "pressure";
    case Quantity::DynamicViscosity:
      return "dynamic viscosity";
    case Quantity::KinematicViscosity:
      return "kinematic viscosity";
    case Quantity::Length:
      return "length";
    case Quantity::YieldStress:
      return "yield stress";
    case Quantity::Velocity:
      return "velocity";
    case Quantity::LinearMass:
      return "linear mass";
    case Quantity::PlaneAngle:
      return "plane angle";
    case Quantity::DoglegSeverity:
      return "dogleg severity";
    case Quantity::Mass:
      return "mass";
  }
  return "?";
}

const char* siUnit(Quantity q) {
  switch (q) {
    case Quantity::RotarySpeed:
      return "rad/s";
    case Quantity::Force:
      return "N";
    case Quantity::Torque:
      return "N.m";
    case Quantity::FlowRate:
      return "m3/s";
    case Quantity::Density:
      return "kg/m3";
    case Quantity::Pressure:
      return "Pa";
    case Quantity::DynamicViscosity:
      return "Pa.s";
    case Quantity::KinematicViscosity:
      return "m2/s";
    case Quantity::Length:
      return "m";
    case Quantity::YieldStress:
      return "Pa";
    case Quantity::Velocity:
      return "m/s";
    case Quantity::LinearMass:
      return "kg/m";
    case Quantity::PlaneAngle:
      return "rad";
    case Quantity::DoglegSeverity:
      return "rad/m";
    case Quantity::Mass:
      return "kg";
  }
  return "?";
}

std::vector<std::string> unitsOf(Quantity q) {
  std::vector<std::string> out;
  for (const auto& u : table())
    if (u.quantity == q && u.canonical) out.emplace_back(u.symbol);
  return out;
}

double factorToSI(std::string_view unit, Quantity q, const std::string& path) {
  const UnitDef* other = nullptr;
  for (const auto& u : table()) {
    if (u.symbol != unit) continue;
    if (u.quantity == q) return u.factorToSI;
    if (!other) other = &u;
  }
  std::string msg = "unit '" + std::string(unit) + "' ";
  if (other)
    msg += std::string("is a ") + quantityName(other->quantity) + " unit, not a " +
           quantityName(q) + " unit";
  else
    msg += std::string("is not a known ") + quantityName(q) + " unit";
  msg += "; allowed: " + joinedUnits(q);
  throw InputError(path, msg);
}

double toSI(double value, std::string_view unit, Quantity q, const std::string& path) {
  return value * factorToSI(unit, q, path);
}

double fromSI(double valueSI, std::string_view unit, Quantity q, const std::string& path) {
  return valueSI / factorToSI(unit, q, path);
}

const std::vector<Channel>& channels() {
  using Q = Quantity;
  // WITS record 1 (time-based drilling) mnemonics, as WITSML log curves use them.
  static const std::vector<Channel> c = {
      {"RPMA", "rotary speed (surface, average)", Q::RotarySpeed, "rpm", "rpm"},
      {"TQA", "rotary torque (surface, average)", Q::Torque, "kN.m", "kft.lbf"},
      {"WOBA", "weight on bit (average)", Q::Force, "kN", "klbf"},
      {"HKLA", "hookload (average)", Q::Force, "kN", "klbf"},
      {"MFIA", "mud flow in (average)", Q::FlowRate, "L/min", "galUS/min"},
      {"SPPA", "standpipe pressure (average)", Q::Pressure, "kPa", "psi"},
      {"MDIA", "mud density in (average)", Q::Density, "kg/m3", "lbm/galUS"},
      {"PV", "plastic viscosity", Q::DynamicViscosity, "mPa.s", "cP"},
      {"YP", "yield point", Q::YieldStress, "Pa", "lbf/100ft2"},
      {"DBTM", "bit depth (measured)", Q::Length, "m", "ft"},
      {"BPOS", "block position", Q::Length, "m", "ft"},
      {"DMEA", "hole depth (measured)", Q::Length, "m", "ft"},
      {"ROPA", "rate of penetration (average)", Q::Velocity, "m/h", "ft/h"},
  };
  return c;
}

const Channel* findChannel(std::string_view mnemonic) {
  for (const auto& ch : channels())
    if (ch.mnemonic == mnemonic) return &ch;
  return nullptr;
}

double channelToSI(std::string_view mnemonic, double value, std::string_view unit,
                   const std::string& path) {
  const Channel* ch = findChannel(mnemonic);
  if (!ch) {
    std::string known;
    for (const auto& c : channels()) known += (known.empty() ? "" : ", ") + std::string(c.mnemonic);
    throw InputError(path + ".mnemonic",
                     "mnemonic '" + std::string(mnemonic) + "' is not known; known: " + known);
  }
  if (!std::isfinite(value))
    throw InputError(path + ".value", "value " + formatNumber(value) + " for " +
                                          std::string(mnemonic) + " is not a finite number");
  if (ch->quantity == Quantity::Force) {
    for (const auto& u : table())
      if (u.quantity == Quantity::Mass && u.symbol == unit)
        return value * u.factorToSI * kStandardGravity_m_s2;
  }
  return toSI(value, unit, ch->quantity, path + ".unit");
}

}  // namespace annulus::units
