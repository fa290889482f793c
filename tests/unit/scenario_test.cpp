#include "annulus/scenario/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "annulus/geometry/derived.hpp"

using namespace annulus;

namespace {
std::string readFile(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
const std::string kBenchmark = ANNULUS_SOURCE_DIR "/models/scenarios/paper-benchmark.yaml";

std::vector<InputProblem> problemsOf(const std::string& yaml) {
  try {
    loadScenarioText(yaml);
  } catch (const InputError& e) {
    return e.problems();
  }
  return {};
}

bool hasProblem(const std::vector<InputProblem>& ps, const std::string& path,
                const std::string& fragment) {
  for (const auto& p : ps)
    if (p.path == path && p.message.find(fragment) != std::string::npos) return true;
  return false;
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}
}  // namespace

TEST(Scenario, LoadsPaperBenchmark) {
  const Scenario s = loadScenarioFile(kBenchmark);
  EXPECT_EQ(s.name, "paper-benchmark");
  ASSERT_TRUE(s.fluid.has_value());
  EXPECT_DOUBLE_EQ(s.fluid->flowRate_L_min, 50.0);
  EXPECT_DOUBLE_EQ(s.fluid->rheology.kinematicViscosity_m2_s, 1e-6);
  EXPECT_EQ(s.string.elements, 200);
  EXPECT_EQ(s.boundary.topLateral, LateralSupport::Centred);
  EXPECT_DOUBLE_EQ(s.contact.frictionCoefficient, 0.3621);
  // Defaults applied are recorded so they can be printed.
  bool seenSeal = false;
  for (const auto& d : s.appliedDefaults) seenSeal |= d.rfind("operation.seal_torque_Nm", 0) == 0;
  EXPECT_TRUE(seenSeal);
}

TEST(Scenario, LoadsLabRig) {
  const Scenario s = loadScenarioFile(ANNULUS_SOURCE_DIR "/models/scenarios/lab-rig.yaml");
  EXPECT_DOUBLE_EQ(s.string.length_m, 5.65);
  EXPECT_DOUBLE_EQ(s.operation.sealTorque_Nm, 0.46);
}

// Reference pipe of docs/physics.md sec. 1/3/7, values to the printed digits.
TEST(Derived, ReferencePipeMatchesPhysicsSheet) {
  Scenario s = loadScenarioFile(kBenchmark);
  DerivedQuantities d = derive(s);
  EXPECT_NEAR(d.contact.equivalentRadius_m, 0.5396, 0.00005);  // R0 = 539.6 mm
  EXPECT_NEAR(d.section.radialClearance_m, 0.0025, 1e-12);
  EXPECT_NEAR(d.section.steelMassPerLength_kg_m, 8.14, 0.005);
  EXPECT_NEAR(d.section.bendingStiffness_Nm2, 1.164e5, 0.0005e5);
  ASSERT_TRUE(d.fluid);
  EXPECT_NEAR(d.fluid->internalMassPerLength_kg_m, 2.92, 0.005);
  EXPECT_NEAR(d.fluid->confinementCoefficient, 14.72, 0.005);
  EXPECT_NEAR(d.fluid->annularAddedMassPerLength_kg_m, 58.3, 0.05);
  // Couette Reynolds ~ 7,000 at 800 rpm for water (docs/physics.md sec. 9): omega R2 c / nu.
  const double omega800 = 800 * 2 * kPi / 60;
  EXPECT_NEAR(omega800 * 0.0355 * 0.0025 / 1e-6, d.fluid->couetteReynolds * 800 / 600, 1e-6);
  EXPECT_TRUE(d.fluid->taylorVorticesExpected);
  // Buoyed weight with 1200 kg/m3 inside and outside: 67.6 N/m (sheet uses g = 9.81).
  s.fluid->density_kg_m3 = 1200;
  d = derive(s);
  EXPECT_NEAR(d.buoyedWeightPerLength_N_m, 67.6, 0.1);
  // Soft-string torque, dry, 20 m, mu 0.36: 15-19 N m band of the sheet.
  s.fluid.reset();
  s.contact.frictionCoefficient = 0.36;
  d = derive(s);
  EXPECT_NEAR(d.softStringTorque_Nm, 0.36 * 8.1383 * kGravity_m_s2 * 20 * 0.0355, 1e-3);
  EXPECT_GT(d.slidingSoftStringTorque_Nm, 15.0);
  EXPECT_LT(d.slidingSoftStringTorque_Nm, 19.5);
}

TEST(ScenarioErrors, NegativeDiameterNamesKeyValueAndRange) {
  auto ps = problemsOf(
      replaced(readFile(kBenchmark), "outer_diameter_m: 0.071", "outer_diameter_m: -0.071"));
  ASSERT_TRUE(hasProblem(ps, "string.outer_diameter_m", "-0.071")) << ps.size();
  EXPECT_TRUE(hasProblem(ps, "string.outer_diameter_m", "allowed (0, 2] m"));
}

TEST(ScenarioErrors, TypoKeyGetsDidYouMean) {
  auto ps = problemsOf(replaced(readFile(kBenchmark), "rotary_speed_rpm", "rotary_sped_rpm"));
  EXPECT_TRUE(hasProblem(ps, "operation.rotary_sped_rpm", "did you mean 'rotary_speed_rpm'"));
  // The real key is then missing, and that is reported too.
  EXPECT_TRUE(hasProblem(ps, "operation.rotary_speed_rpm", "required key is missing"));
}

TEST(ScenarioErrors, WrongTypeNamesKey) {
  auto ps = problemsOf(replaced(readFile(kBenchmark), "elements: 200", "elements: many"));
  EXPECT_TRUE(hasProblem(ps, "string.elements", "expected an integer"));
  ps = problemsOf(replaced(readFile(kBenchmark), "length_m: 20.0", "length_m: [1, 2]"));
  EXPECT_TRUE(hasProblem(ps, "string.length_m", "expected a number, got a list"));
}

TEST(ScenarioErrors, EveryProblemReportedAtOnce) {
  std::string y = readFile(kBenchmark);
  y = replaced(y, "hole_diameter_m: 0.076", "hole_diameter_m: .nan");
  y = replaced(y, "friction_coefficient: 0.3621", "friction_coefficient: 7");
  y = replaced(y, "model: newtonian", "model: ketchup");
  auto ps = problemsOf(y);
  EXPECT_TRUE(hasProblem(ps, "well.hole_diameter_m", "not a finite number"));
  EXPECT_TRUE(hasProblem(ps, "contact.friction_coefficient", "allowed [0, 2]"));
  EXPECT_TRUE(hasProblem(ps, "fluid.rheology.model", "allowed newtonian | power_law"));
  EXPECT_GE(ps.size(), 3u);
}

TEST(ScenarioErrors, CrossFieldChecks) {
  auto ps = problemsOf(
      replaced(readFile(kBenchmark), "outer_diameter_m: 0.071", "outer_diameter_m: 0.08"));
  EXPECT_TRUE(hasProblem(ps, "string.outer_diameter_m", "smaller than well.hole_diameter_m"));
  ps = problemsOf(
      replaced(readFile(kBenchmark), "particle_spacing_m: 0.0003", "particle_spacing_m: 0.004"));
  EXPECT_TRUE(hasProblem(ps, "fluid.particle_spacing_m", "fewer than 2 particles"));
}

TEST(ScenarioErrors, RheologyKeysBelongToTheirModel) {
  auto ps = problemsOf(replaced(readFile(kBenchmark),
                                "model: newtonian, kinematic_viscosity_m2_s: 1.0e-6",
                                "model: power_law, kinematic_viscosity_m2_s: 1.0e-6"));
  EXPECT_TRUE(hasProblem(ps, "fluid.rheology.kinematic_viscosity_m2_s", "unknown key"));
  EXPECT_TRUE(hasProblem(ps, "fluid.rheology.consistency_index_Pa_sn", "required key is missing"));
}

TEST(ScenarioErrors, NotYamlOrNotAMapping) {
  EXPECT_THROW(loadScenarioText("a: [1, 2"), InputError);
  EXPECT_THROW(loadScenarioText("- 1\n- 2\n"), InputError);
  EXPECT_THROW(loadScenarioFile("/nonexistent/scenario.yaml"), InputError);
}

TEST(Scenario, HashIsStableAndSensitive) {
  const Scenario a = loadScenarioFile(kBenchmark);
  const Scenario b = loadScenarioText(readFile(kBenchmark));
  EXPECT_EQ(scenarioHash(a), scenarioHash(b));
  EXPECT_EQ(scenarioHash(a).size(), 16u);
  const Scenario c = loadScenarioText(
      replaced(readFile(kBenchmark), "rotary_speed_rpm: 600", "rotary_speed_rpm: 601"));
  EXPECT_NE(scenarioHash(a), scenarioHash(c));
}

TEST(Scenario, FieldUnitsConvertAtTheEdge) {
  std::string y = readFile(kBenchmark);
  y = replaced(y, "hole_diameter_m: 0.076", "hole_diameter_m: 3 in");
  y = replaced(y, "density_kg_m3: 1000", "density_kg_m3: 10 ppg");
  y = replaced(y, "flow_rate_L_min: 50", "flow_rate_L_min: 13.2 galUS/min");
  y = replaced(y, "pump_pressure_Pa: 0.5e6", "pump_pressure_Pa: 5 bar");
  y = replaced(y, "feed_force_N: 10000", "feed_force_N: 2 klbf");
  const Scenario s = loadScenarioText(y);
  EXPECT_NEAR(s.well.holeDiameter_m, 0.0762, 1e-12);
  EXPECT_NEAR(s.fluid->density_kg_m3, 1198.264, 1e-3);
  EXPECT_NEAR(s.fluid->flowRate_L_min, 13.2 * 3.785411784, 1e-9);
  EXPECT_NEAR(s.operation.pumpPressure_Pa, 5e5, 1e-6);
  EXPECT_NEAR(s.operation.feedForce_N, 8896.443230521, 1e-6);
  // A unit of the wrong quantity is an error naming the key.
  auto ps = problemsOf(replaced(readFile(kBenchmark), "length_m: 20.0", "length_m: 20 psi"));
  EXPECT_TRUE(hasProblem(ps, "string.length_m", "pressure unit, not a length unit"));
}
