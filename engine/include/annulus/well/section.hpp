#pragma once
// The slim-hole section inside the well (docs/torque-drag.md sec. 7): where the hole and the
// string match a calibrated model's geometry over the model's length at the bit, that interval's
// friction torque and contact force come from the surrogate (with its sigma); the rest of the
// string is soft-string. Surface torque = soft-string above + section + bit.
#include <optional>
#include <string>

#include "annulus/advisory/types.hpp"
#include "annulus/well/torque_drag.hpp"

namespace annulus {
class Advisor;
}

namespace annulus::well {

// The geometry a model was calibrated on (its base scenario).
struct SectionGeometry {
  double holeDiameter_m = 0.0;
  double outerDiameter_m = 0.0;
  double innerDiameter_m = 0.0;
  double length_m = 0.0;
  double inclination_deg = 90.0;
};
SectionGeometry sectionGeometryOf(const Advisor& advisor);

struct SectionMatchOptions {
  double diameterTolerance_m = 1e-3;  // hole and pipe diameters
  double inclinationTolerance_deg = 5.0;
};

struct SectionInterval {
  double topMd_m = 0.0, bottomMd_m = 0.0;
};

// The interval of the model's length ending at the bit, when hole, pipe and inclination match
// over all of it (checked every 0.5 m); otherwise nothing, and *why says what did not match.
std::optional<SectionInterval> findSection(const Well& w, const Trajectory& path,
                                           const SectionGeometry& g,
                                           const SectionMatchOptions& o = {},
                                           std::string* why = nullptr);

struct SectionTorque {
  bool fromSurrogate = false;
  std::string note;  // which model, or why the soft-string was used throughout
  SectionInterval interval;
  std::string modelName, modelVersion;
  Estimate frictionTorque_Nm, contactForce_N;
  OperatingPoint point;  // what the surrogate was asked
};

struct WellTorque {
  double surfaceTorque_Nm = 0.0;
  double surfaceTorqueSigma_Nm = 0.0;  // the section's sigma (the soft-string carries none)
  double softStringTorque_Nm = 0.0;    // the soft-string part (above the section)
  double bitTorque_Nm = 0.0;
  SectionTorque section;
  OperationResult operation;  // the profiles, torque from the surrogate inside the section
};

// What the surrogate is asked besides the well's own figures: the model's base scenario's flow
// rate, viscosity, formation modulus and pump pressure.
OperatingPoint sectionConditions(const Advisor& advisor);

// Rotating off bottom or drilling (kind) with the section from the surrogate where it matches.
// The surrogate's operating point: the well's rpm, WOB as feed force (0 off bottom), mud density
// and the friction coefficient of the hole at the bit; flow rate, viscosity, formation modulus
// and pump pressure from `conditions`. InputError naming operations.rotary_speed_rpm when it is
// 0 and the section matches.
WellTorque torqueWithSection(const Well& w, const Advisor& advisor, OperationKind kind,
                             const OperatingPoint& conditions, const TorqueDragOptions& o = {},
                             const SectionMatchOptions& match = {});

}  // namespace annulus::well
