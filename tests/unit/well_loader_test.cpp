// The well file loader: a shipped well loads in field units; every bad entry is an InputError
// naming its key path (docs/interfaces.md "Well file").
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "annulus/well/trajectory.hpp"
#include "annulus/well/well.hpp"

using namespace annulus;

namespace {

const std::string kJWell = ANNULUS_SOURCE_DIR "/models/wells/j-well.yaml";

const char* kBase = R"(well:
  name: t
  survey_md_inc_azi:
    - [0, 0, 0]
    - [500, 0, 0]
    - [800, 30, 90]
    - [1200, 30, 90]
  hole_sections:
    - {bottom_md_m: 600, inner_diameter_m: 0.22, friction_coefficient: 0.2, cased: true}
    - {bottom_md_m: 1200, inner_diameter_m: 0.2159, friction_coefficient: 0.3}
  string_components:
    - {name: pipe, length_m: 1200, outer_diameter_m: 0.127, inner_diameter_m: 0.1086}
  mud_density_kg_m3: 1200
)";

std::vector<InputProblem> problemsOf(const std::string& yaml) {
  try {
    well::loadWellText(yaml);
  } catch (const InputError& e) {
    return e.problems();
  }
  return {};
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

// True when some problem has exactly this path and its message contains fragment.
bool has(const std::string& yaml, const std::string& path, const std::string& fragment) {
  const auto ps = problemsOf(yaml);
  for (const auto& p : ps)
    if (p.path == path && p.message.find(fragment) != std::string::npos) return true;
  for (const auto& p : ps) ADD_FAILURE() << "got: " << p.path << ": " << p.message;
  if (ps.empty()) ADD_FAILURE() << "no problem reported";
  return false;
}

}  // namespace

TEST(WellLoader, LoadsTheShippedJWellInFieldUnits) {
  const well::Well w = well::loadWellFile(kJWell);
  EXPECT_EQ(w.name, "j-well");
  ASSERT_EQ(w.survey.size(), 4u);
  EXPECT_NEAR(w.survey[2].inclination_rad, 60.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(w.holeSections[1].innerDiameter_m, 8.5 * 0.0254, 1e-12);
  EXPECT_TRUE(w.holeSections[0].cased);
  EXPECT_FALSE(w.holeSections[1].cased);
  EXPECT_NEAR(w.mudDensity_kg_m3, 10 * 0.45359237 / 3.785411784e-3, 1e-9);
  EXPECT_NEAR(*w.stringComponents[0].linearMass_kg_m, 91 * 0.45359237 / 0.3048, 1e-9);
  EXPECT_NEAR(w.operations.weightOnBit_N, 20e3 * 4.4482216152605, 1e-6);
  EXPECT_NEAR(w.operations.bitTorque_Nm, 3e3 * 0.3048 * 4.4482216152605, 1e-6);
  EXPECT_DOUBLE_EQ(w.bitDepth_m, 3000.0);
  EXPECT_DOUBLE_EQ(w.stringLength_m(), 3000.0);
}

TEST(WellLoader, DefaultsAreRecordedAndBitDepthIsTheStringLength) {
  const well::Well w = well::loadWellText(kBase);
  EXPECT_DOUBLE_EQ(w.bitDepth_m, 1200.0);
  EXPECT_FALSE(w.holeSections[1].cased);
  bool seen = false;
  for (const auto& d : w.appliedDefaults) seen |= d.find("cased = false") != std::string::npos;
  EXPECT_TRUE(seen);
}

TEST(WellLoader, SurveyNotIncreasingInMdNamesTheStation) {
  EXPECT_TRUE(has(replaced(kBase, "[800, 30, 90]", "[500, 30, 90]"),
                  "well.survey_md_inc_azi[2].md_m", "must increase"));
}

TEST(WellLoader, InclinationOutsideZeroTo180NamesTheStation) {
  EXPECT_TRUE(has(replaced(kBase, "[800, 30, 90]", "[800, 190, 90]"),
                  "well.survey_md_inc_azi[2].inclination_deg", "[0, 180]"));
  EXPECT_TRUE(has(replaced(kBase, "[800, 30, 90]", "[800, 30]"), "well.survey_md_inc_azi[2]",
                  "expected [MD m, inclination deg, azimuth deg]"));
}

TEST(WellLoader, StringLongerThanTheHoleIsRejected) {
  EXPECT_TRUE(has(replaced(kBase, "length_m: 1200", "length_m: 1300"), "well.string_components",
                  "string longer than the hole"));
  EXPECT_TRUE(has(std::string(kBase) + "  bit_depth_m: 1100\n", "well.bit_depth_m",
                  "differs from the string length"));
}

TEST(WellLoader, GapsAndOverlapsInHoleSectionsNameTheSection) {
  EXPECT_TRUE(has(replaced(kBase, "{bottom_md_m: 1200,", "{top_md_m: 650, bottom_md_m: 1200,"),
                  "well.hole_sections[1].top_md_m", "gap"));
  EXPECT_TRUE(has(replaced(kBase, "{bottom_md_m: 1200,", "{top_md_m: 550, bottom_md_m: 1200,"),
                  "well.hole_sections[1].top_md_m", "overlap"));
  EXPECT_TRUE(has(replaced(kBase, "{bottom_md_m: 1200,", "{bottom_md_m: 600,"),
                  "well.hole_sections[1].bottom_md_m", "overlap"));
}

TEST(WellLoader, UnknownKeysGetADidYouMean) {
  EXPECT_TRUE(has(replaced(kBase, "friction_coefficient: 0.3", "friction_coeficient: 0.3"),
                  "well.hole_sections[1].friction_coeficient",
                  "did you mean 'friction_coefficient'"));
  EXPECT_TRUE(has(replaced(kBase, "mud_density_kg_m3", "mud_densty_kg_m3"), "well.mud_densty_kg_m3",
                  "did you mean 'mud_density_kg_m3'"));
}

TEST(WellLoader, WrongUnitsAndRangesNameTheKey) {
  EXPECT_TRUE(has(replaced(kBase, "outer_diameter_m: 0.127", "outer_diameter_m: 5 psi"),
                  "well.string_components[0].outer_diameter_m", "not a length unit"));
  EXPECT_TRUE(has(replaced(kBase, "outer_diameter_m: 0.127", "outer_diameter_m: 0.25"),
                  "well.string_components[0].outer_diameter_m", "does not fit"));
  EXPECT_TRUE(has(replaced(kBase, "mud_density_kg_m3: 1200", "mud_density_kg_m3: 9000"),
                  "well.mud_density_kg_m3", "out of range"));
  EXPECT_TRUE(has(replaced(kBase, "friction_coefficient: 0.3", "friction_coefficient: .nan"),
                  "well.hole_sections[1].friction_coefficient", "not a finite number"));
  EXPECT_TRUE(has(replaced(kBase, "[1200, 30, 90]", "[1100, 30, 90]"),
                  "well.hole_sections[1].bottom_md_m", "below the last survey station"));
}

TEST(WellLoader, SurveyTakesFieldUnits) {
  const well::Well w =
      well::loadWellText(replaced(kBase, "[1200, 30, 90]", "[3937.0079 ft, 30, 90]"));
  EXPECT_NEAR(w.survey.back().md_m, 1200.0, 1e-3);
}

TEST(WellTrajectory, MinimumCurvaturePositionAndDoglegOfABuild) {
  // Build 0 -> 90 deg over 300 m in the north plane: radius R = 300 / (pi/2); the end sits at
  // R north and R down from the kick-off.
  const well::Trajectory t({{0, 0, 0}, {100, 0, 0}, {400, M_PI / 2, 0}});
  const double R = 300.0 / (M_PI / 2);
  const auto end = t.at(400.0);
  EXPECT_NEAR(end.position_m[0], R, 1e-9);
  EXPECT_NEAR(end.position_m[1], 0.0, 1e-9);
  EXPECT_NEAR(end.position_m[2], 100.0 + R, 1e-9);
  const auto mid = t.at(250.0);
  EXPECT_NEAR(mid.inclination_rad, M_PI / 4, 1e-12);
  EXPECT_NEAR(mid.position_m[2], 100.0 + R * std::sin(M_PI / 4), 1e-9);
  EXPECT_NEAR(mid.doglegSeverity_rad_m, 1.0 / R, 1e-12);
  EXPECT_NEAR(t.at(50.0).doglegSeverity_rad_m, 0.0, 1e-15);
}
