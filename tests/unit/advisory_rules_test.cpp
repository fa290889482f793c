// Each field-strategy rule of the study (models/advisory/field-strategies.yaml) fires exactly on
// its conditions: just inside and just outside every threshold.
#include <gtest/gtest.h>

#include <algorithm>

#include "annulus/advisory/rules.hpp"
#include "annulus/core/error.hpp"

using namespace annulus;
using namespace annulus::advisory;

namespace {
const RuleSet& shipped() {
  static const RuleSet rs =
      RuleSet::fromFile(ANNULUS_SOURCE_DIR "/models/advisory/field-strategies.yaml");
  return rs;
}

// A point at which no shipped rule fires: the study's recommended window, soft formation.
OperatingPoint quietPoint() {
  OperatingPoint p;
  p.rotarySpeed_rpm = 400;
  p.feedForce_N = 5000;
  p.flowRate_L_min = 57;
  p.kinematicViscosity_m2_s = 2e-5;
  p.density_kg_m3 = 1100;
  p.frictionCoefficient = 0.15;  // exactly critical: neither < nor > 0.15
  p.formationModulus_Pa = 10e9;
  p.pumpPressure_Pa = 2e6;
  return p;
}

std::vector<std::string> fired(const RuleContext& ctx) {
  std::vector<std::string> ids;
  for (const auto& f : shipped().evaluate(ctx)) ids.push_back(f.rule->id);
  return ids;
}

bool firesOnly(const RuleContext& ctx, const std::string& id) {
  const auto ids = fired(ctx);
  return ids.size() == 1 && ids[0] == id;
}
}  // namespace

TEST(AdvisoryRules, ShippedFileLoadsSevenRulesWithSources) {
  ASSERT_EQ(shipped().rules().size(), 7u);
  for (const auto& r : shipped().rules()) {
    EXPECT_FALSE(r.source.empty()) << r.id;
    EXPECT_NE(r.source.find("Gao et al. 2025"), std::string::npos) << r.id;
  }
}

TEST(AdvisoryRules, QuietPointFiresNothing) {
  RuleContext ctx{quietPoint(), std::nullopt, 0.0};
  EXPECT_TRUE(fired(ctx).empty());
}

TEST(AdvisoryRules, LowOrderModeWatchNeedsRisingPressureInsideRange) {
  RuleContext ctx{quietPoint(), std::nullopt, 2e4};
  EXPECT_TRUE(firesOnly(ctx, "low-order-mode-watch"));
  ctx.pumpPressureRate_Pa_s = 1e4;  // not strictly greater than the threshold
  EXPECT_TRUE(fired(ctx).empty());
  ctx.pumpPressureRate_Pa_s = std::nullopt;  // no trend outside a stream
  EXPECT_TRUE(fired(ctx).empty());
  ctx.pumpPressureRate_Pa_s = 2e4;
  ctx.point.pumpPressure_Pa = 9e6;  // outside 0.5-8 MPa
  EXPECT_TRUE(fired(ctx).empty());
}

TEST(AdvisoryRules, ViscosityWindowEdges) {
  RuleContext ctx{quietPoint(), std::nullopt, 0.0};
  for (double nu : {1e-5, 2.5e-5}) {
    ctx.point.kinematicViscosity_m2_s = nu;
    EXPECT_TRUE(fired(ctx).empty()) << nu;
  }
  ctx.point.kinematicViscosity_m2_s = 0.99e-5;
  EXPECT_TRUE(firesOnly(ctx, "viscosity-window"));
  ctx.point.kinematicViscosity_m2_s = 2.51e-5;
  EXPECT_TRUE(firesOnly(ctx, "viscosity-window"));
}

TEST(AdvisoryRules, FlowRateWindowEdges) {
  RuleContext ctx{quietPoint(), std::nullopt, 0.0};
  ctx.point.flowRate_L_min = 55;
  EXPECT_TRUE(fired(ctx).empty());
  ctx.point.flowRate_L_min = 50;
  EXPECT_TRUE(firesOnly(ctx, "flow-rate-window"));
  ctx.point.flowRate_L_min = 61;
  EXPECT_TRUE(firesOnly(ctx, "flow-rate-window"));
}

TEST(AdvisoryRules, FrictionBelowAndAboveCritical) {
  RuleContext ctx{quietPoint(), std::nullopt, 0.0};
  ctx.point.frictionCoefficient = 0.149;
  EXPECT_TRUE(firesOnly(ctx, "low-friction-lower-viscosity"));
  ctx.point.frictionCoefficient = 0.151;
  EXPECT_TRUE(firesOnly(ctx, "high-friction-drag-reducer"));
}

TEST(AdvisoryRules, HardFormationAbove20GPa) {
  RuleContext ctx{quietPoint(), std::nullopt, 0.0};
  ctx.point.formationModulus_Pa = 20e9;
  EXPECT_TRUE(fired(ctx).empty());
  ctx.point.formationModulus_Pa = 20.1e9;
  EXPECT_TRUE(firesOnly(ctx, "hard-formation"));
  const auto f = shipped().evaluate(ctx);
  ASSERT_EQ(f.size(), 1u);
  ASSERT_EQ(f[0].matched.size(), 1u);
  EXPECT_NE(f[0].matched[0].find("formation_modulus_Pa > 2e+10 (is 2.01e+10)"), std::string::npos)
      << f[0].matched[0];
}

TEST(AdvisoryRules, HighDensityAbove1200) {
  RuleContext ctx{quietPoint(), std::nullopt, 0.0};
  ctx.point.density_kg_m3 = 1200;
  EXPECT_TRUE(fired(ctx).empty());
  ctx.point.density_kg_m3 = 1300;
  EXPECT_TRUE(firesOnly(ctx, "high-density-annular-pressure"));
}

TEST(AdvisoryRules, BenchmarkPointFiresTheExpectedSet) {
  // The study's benchmark: nu 1e-6, 50 L/min, mu 0.3621, E 52 GPa, 1000 kg/m3.
  OperatingPoint p;
  p.rotarySpeed_rpm = 600;
  p.flowRate_L_min = 50;
  p.kinematicViscosity_m2_s = 1e-6;
  p.density_kg_m3 = 1000;
  p.frictionCoefficient = 0.3621;
  p.formationModulus_Pa = 52e9;
  p.pumpPressure_Pa = 0.5e6;
  RuleContext ctx{p, std::nullopt, std::nullopt};
  auto ids = fired(ctx);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::string>{"flow-rate-window", "hard-formation",
                                           "high-friction-drag-reducer", "viscosity-window"}));
}

TEST(AdvisoryRules, BadRuleFilesAreRejectedNamingTheField) {
  auto problemsOf = [](const std::string& y) {
    try {
      RuleSet::fromText(y);
    } catch (const InputError& e) {
      return e.problems();
    }
    return std::vector<InputProblem>{};
  };
  auto ps = problemsOf(R"(schema_version: 1
rules:
  - id: a
    title: t
    severity: loud
    when: [{var: rpm, op: "~", value: 1}]
    action: x
    rationale: y
    source: z
    colour: red
)");
  std::vector<std::string> paths;
  for (const auto& p : ps) paths.push_back(p.path);
  EXPECT_NE(std::find(paths.begin(), paths.end(), "rules[0].severity"), paths.end());
  EXPECT_NE(std::find(paths.begin(), paths.end(), "rules[0].when[0].var"), paths.end());
  EXPECT_NE(std::find(paths.begin(), paths.end(), "rules[0].when[0].op"), paths.end());
  EXPECT_NE(std::find(paths.begin(), paths.end(), "rules[0].colour"), paths.end());
  EXPECT_THROW(RuleSet::fromText("schema_version: 2\nrules: []\n"), InputError);
}
