#pragma once
// The whole well: survey, hole sections, drill string and operating parameters (docs/interfaces.md
// "Well file"; docs/torque-drag.md). SI inside, the unit in every field name.
#include <optional>
#include <string>
#include <vector>

#include "annulus/core/error.hpp"

namespace annulus::well {

struct SurveyStation {
  double md_m = 0.0;
  double inclination_rad = 0.0;  // from the downward vertical
  double azimuth_rad = 0.0;      // from north, clockwise seen from above
};

// One hole section, from the previous section's bottom (the surface for the first) to bottomMd_m.
struct HoleSection {
  double topMd_m = 0.0;
  double bottomMd_m = 0.0;
  double innerDiameter_m = 0.0;
  double frictionCoefficient = 0.0;
  bool cased = false;
};

// One string component; the list runs from the bit up.
struct StringComponent {
  std::string name;
  double length_m = 0.0;
  double outerDiameter_m = 0.0;
  double innerDiameter_m = 0.0;
  double materialDensity_kg_m3 = 7850.0;
  double youngsModulus_Pa = 2.07e11;
  std::optional<double> linearMass_kg_m;  // with tool joints; default: steel area x density
  // Radius that carries the rotating friction (tool joint); default: the outer radius.
  std::optional<double> torqueRadius_m;
};

struct WellOperations {
  double weightOnBit_N = 0.0;
  double bitTorque_Nm = 0.0;
  double tripSpeed_m_s = 0.0;  // combined tripping + rotation: > 0 pulling out, < 0 running in
  double rotarySpeed_rpm = 0.0;
};

struct Well {
  std::string name;
  std::vector<SurveyStation> survey;
  std::vector<HoleSection> holeSections;
  std::vector<StringComponent> stringComponents;  // from the bit up
  double mudDensity_kg_m3 = 1000.0;
  double bitDepth_m = 0.0;
  WellOperations operations;
  std::vector<std::string> appliedDefaults;  // "well.mud_density_kg_m3 = 1000 kg/m3", ...

  double holeBottom_m() const {
    return holeSections.empty() ? 0.0 : holeSections.back().bottomMd_m;
  }
  double stringLength_m() const;
  // The hole section at md (the deeper one at a boundary); md must be within the hole.
  const HoleSection& sectionAt(double md_m) const;
};

// Buoyed weight per metre of a component in the well's mud (docs/physics.md sec. 10):
// linear mass x g0 x (1 - mud density / material density).
double buoyedWeight_N_m(const StringComponent& c, double mudDensity_kg_m3);
double linearMass_kg_m(const StringComponent& c);
// Bending stiffness E I of the pipe body.
double bendingStiffness_Nm2(const StringComponent& c);

// Loads and validates a well file; InputError naming every bad entry ("well.survey_md_inc_azi[3]
// .md_m", "well.hole_sections[1].bottom_md_m", ...), with the value and the allowed range.
Well loadWellText(const std::string& yamlText, const std::string& sourceName = "well");
Well loadWellFile(const std::string& path);

}  // namespace annulus::well
