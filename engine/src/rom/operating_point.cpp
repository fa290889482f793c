#include "annulus/rom/operating_point.hpp"

#include <algorithm>
#include <cmath>

#include "annulus/core/did_you_mean.hpp"
#include "annulus/core/error.hpp"

namespace annulus::rom {

const std::vector<OperatingPointField>& operatingPointFields() {
  // Admissible ranges: what a drilling rig can physically command or measure, wide on purpose;
  // the calibrated envelope (narrower) is the model's business. The one table of these ranges:
  // the RPC edge, the CLI, the telemetry path and the model loader all read it.
  // Lower bounds are the smallest values the model's features stay finite for: the Reynolds and
  // Taylor numbers divide by the viscosity and the contact stiffness scales with the formation
  // modulus, so a viscosity of 1e-200 m2/s or a modulus of 1e-300 Pa gives non-finite features
  // rather than a prediction. 1e-7 m2/s is below any drilling fluid (water 1e-6, mercury 1.1e-7),
  // 1 kg/m3 below any (air 1.2), 1e6 Pa below any formation (soft clay 1e7).
  static const std::vector<OperatingPointField> fields = {
      {"rotary_speed_rpm", "rpm", &OperatingPoint::rotarySpeed_rpm, 0.0, 1e4, false},
      {"feed_force_N", "N", &OperatingPoint::feedForce_N, 0.0, 1e7, false},
      {"flow_rate_L_min", "L/min", &OperatingPoint::flowRate_L_min, 0.0, 1e5, false},
      {"kinematic_viscosity_m2_s", "m2/s", &OperatingPoint::kinematicViscosity_m2_s, 1e-7, 1.0,
       false},
      {"density_kg_m3", "kg/m3", &OperatingPoint::density_kg_m3, 1.0, 5000.0, false},
      {"friction_coefficient", "-", &OperatingPoint::frictionCoefficient, 0.0, 2.0, false},
      {"formation_modulus_Pa", "Pa", &OperatingPoint::formationModulus_Pa, 1e6, 1e12, false},
      {"pump_pressure_Pa", "Pa", &OperatingPoint::pumpPressure_Pa, 0.0, 2e8, false},
  };
  return fields;
}

void checkOperatingPoint(const OperatingPoint& p, const std::string& prefix,
                         ProblemList& problems) {
  for (const auto& f : operatingPointFields())
    problems.requireRange(prefix + f.key, p.*(f.member), f.lo, f.hi, f.unit, f.loExclusive, false);
}

void validateOperatingPoint(const OperatingPoint& p) {
  ProblemList problems;
  checkOperatingPoint(p, "", problems);
  problems.throwIfAny();
}

std::string describeRange(const OperatingPointField& f) {
  // Built with append: GCC 12 reports a false -Wrestrict on chained operator+ here.
  std::string s = f.loExclusive ? "(" : "[";
  s.append(formatNumber(f.lo)).append(", ").append(formatNumber(f.hi)).append("] ").append(f.unit);
  return s;
}

int operatingPointFieldIndex(std::string_view key) {
  const auto& fields = operatingPointFields();
  for (std::size_t i = 0; i < fields.size(); ++i)
    if (key == fields[i].key) return static_cast<int>(i);
  return -1;
}

std::string closestOperatingPointKey(std::string_view key) {
  std::vector<std::string> keys;
  for (const auto& f : operatingPointFields()) keys.emplace_back(f.key);
  return closestMatch(key, keys);
}

void setOperatingPointField(OperatingPoint& p, std::string_view key, double value) {
  const int i = operatingPointFieldIndex(key);
  if (i < 0)
    throw InputError(std::string(key), "unknown operating-point key; did you mean '" +
                                           closestOperatingPointKey(key) + "'?");
  p.*(operatingPointFields()[i].member) = value;
}

double getOperatingPointField(const OperatingPoint& p, std::string_view key) {
  const int i = operatingPointFieldIndex(key);
  if (i < 0)
    throw InputError(std::string(key), "unknown operating-point key; did you mean '" +
                                           closestOperatingPointKey(key) + "'?");
  return p.*(operatingPointFields()[i].member);
}

OperatingPoint operatingPointOf(const Scenario& s) {
  OperatingPoint p;
  p.rotarySpeed_rpm = s.operation.rotarySpeed_rpm;
  p.feedForce_N = s.operation.feedForce_N;
  p.pumpPressure_Pa = s.operation.pumpPressure_Pa;
  p.frictionCoefficient = s.contact.frictionCoefficient;
  p.formationModulus_Pa = s.well.formation.youngsModulus_Pa;
  if (s.fluid) {
    p.flowRate_L_min = s.fluid->flowRate_L_min;
    p.density_kg_m3 = s.fluid->density_kg_m3;
    p.kinematicViscosity_m2_s = s.fluid->rheology.kinematicViscosity_m2_s;
  }
  return p;
}

Scenario applyOperatingPoint(const Scenario& base, const OperatingPoint& p) {
  if (!base.fluid)
    throw InputError("fluid",
                     "the model's base scenario needs a fluid block (the ROM varies the fluid)");
  Scenario s = base;
  s.operation.rotarySpeed_rpm = p.rotarySpeed_rpm;
  s.operation.feedForce_N = p.feedForce_N;
  s.operation.pumpPressure_Pa = p.pumpPressure_Pa;
  s.contact.frictionCoefficient = p.frictionCoefficient;
  s.well.formation.youngsModulus_Pa = p.formationModulus_Pa;
  s.fluid->flowRate_L_min = p.flowRate_L_min;
  s.fluid->density_kg_m3 = p.density_kg_m3;
  s.fluid->rheology = RheologySpec{};
  s.fluid->rheology.model = RheologyModel::Newtonian;
  s.fluid->rheology.kinematicViscosity_m2_s = p.kinematicViscosity_m2_s;
  return s;
}

}  // namespace annulus::rom
