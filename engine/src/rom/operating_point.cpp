#include "annulus/rom/operating_point.hpp"

#include <algorithm>
#include <cmath>

#include "annulus/core/did_you_mean.hpp"
#include "annulus/core/error.hpp"

namespace annulus::rom {

const std::vector<OperatingPointField>& operatingPointFields() {
  // Admissible ranges: what a drilling rig can physically command or measure, wide on purpose;
  // the calibrated envelope (narrower) is the model's business.
  static const std::vector<OperatingPointField> fields = {
      {"rotary_speed_rpm", "rpm", &OperatingPoint::rotarySpeed_rpm, 0.0, 1e4, false},
      {"feed_force_N", "N", &OperatingPoint::feedForce_N, 0.0, 1e7, false},
      {"flow_rate_L_min", "L/min", &OperatingPoint::flowRate_L_min, 0.0, 1e5, false},
      {"kinematic_viscosity_m2_s", "m2/s", &OperatingPoint::kinematicViscosity_m2_s, 0.0, 1.0, true},
      {"density_kg_m3", "kg/m3", &OperatingPoint::density_kg_m3, 0.0, 5000.0, true},
      {"friction_coefficient", "-", &OperatingPoint::frictionCoefficient, 0.0, 2.0, false},
      {"formation_modulus_Pa", "Pa", &OperatingPoint::formationModulus_Pa, 0.0, 1e12, true},
      {"pump_pressure_Pa", "Pa", &OperatingPoint::pumpPressure_Pa, 0.0, 2e8, false},
  };
  return fields;
}

void validateOperatingPoint(const OperatingPoint& p) {
  ProblemList problems;
  for (const auto& f : operatingPointFields())
    problems.requireRange(f.key, p.*(f.member), f.lo, f.hi, f.unit, f.loExclusive, false);
  problems.throwIfAny();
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
    throw InputError("fluid", "the model's base scenario needs a fluid block (the ROM varies the fluid)");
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
