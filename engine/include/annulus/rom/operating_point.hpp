#pragma once
// The operating point's fields by their public key (snake_case with the unit), their physical
// validity range, and the mapping between an OperatingPoint and a Scenario's blocks.
#include <string>
#include <string_view>
#include <vector>

#include "annulus/core/error.hpp"
#include "annulus/model/operating_point.hpp"
#include "annulus/scenario/scenario.hpp"

namespace annulus::rom {

struct OperatingPointField {
  const char* key;   // "rotary_speed_rpm"
  const char* unit;  // "rpm"
  double OperatingPoint::*member;
  double lo;  // physically admissible range (not the calibrated envelope)
  double hi;
  bool loExclusive;
};

// The eight inputs, in a fixed order (the artifact's envelope uses the same order).
const std::vector<OperatingPointField>& operatingPointFields();

// Throws InputError naming each bad field (non-finite, negative, unphysical).
void validateOperatingPoint(const OperatingPoint& p);
// Records each bad field as `prefix` + key (e.g. "point.rotary_speed_rpm") in `problems`.
void checkOperatingPoint(const OperatingPoint& p, const std::string& prefix, ProblemList& problems);
// "[0, 10000] rpm": the admissible range of one field, as error messages quote it.
std::string describeRange(const OperatingPointField& f);

// Sets one field by key; an unknown key is an InputError with a did-you-mean suggestion.
void setOperatingPointField(OperatingPoint& p, std::string_view key, double value);
double getOperatingPointField(const OperatingPoint& p, std::string_view key);
int operatingPointFieldIndex(std::string_view key);  // -1 when unknown
std::string closestOperatingPointKey(std::string_view key);

// The operating point carried by a scenario and a scenario moved to another operating point
// (geometry, materials, resolution kept). The base scenario must have a fluid block; the
// rheology becomes Newtonian with the point's kinematic viscosity.
OperatingPoint operatingPointOf(const Scenario& s);
Scenario applyOperatingPoint(const Scenario& base, const OperatingPoint& p);

}  // namespace annulus::rom
