// Verification of the beam model against closed forms (docs/physics.md sec. 7): static cantilever,
// bending frequencies (pinned-pinned, cantilever), axial-load effect, torsional frequencies.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "annulus/geometry/derived.hpp"
#include "annulus/run/physics_from_scenario.hpp"
#include "annulus/structure/modal.hpp"
#include "annulus/structure/solver.hpp"

namespace annulus::structure {
namespace {

// The study's reference pipe (71/61 mm steel), from the shipped scenario.
struct ReferencePipe {
  Scenario scenario;
  DerivedQuantities derived;
  BeamSection section;
  ReferencePipe() {
    scenario = loadScenarioFile(std::string(ANNULUS_SOURCE_DIR) +
                                "/models/scenarios/paper-benchmark.yaml");
    scenario.fluid.reset();
    scenario.operation.feedForce_N = 0;
    derived = derive(scenario);
    section = pipeSectionFromScenario(scenario, derived);
    section.axialForce_N = 0;
  }
};

using Kind = DofConstraint::Kind;

void fix(StructureModel& m, int node, std::initializer_list<int> dofs) {
  for (int d : dofs) m.constraints.push_back({node, d, Kind::Fixed, 0.0});
}

// Every other lateral frequency: each bending frequency appears once per plane (x-z, y-z).
std::vector<double> lateralFrequencies(const std::vector<Mode>& modes) {
  std::vector<double> f;
  for (const Mode& m : modes)
    if (m.kind == ModeKind::Lateral) f.push_back(m.frequency_Hz);
  std::vector<double> out;
  for (std::size_t i = 0; i + 1 < f.size(); i += 2) {
    EXPECT_NEAR(f[i], f[i + 1], 1e-6 * f[i])
        << "the two bending planes must give the same frequency";
    out.push_back(f[i]);
  }
  return out;
}

TEST(StructureVerification, CantileverStaticTipDeflectionPL3over3EI) {
  const ReferencePipe p;
  const double L = 5.0, P = 1000.0;
  StructureModel m = makeUniformChain(20, L, p.section);
  fix(m, 0, {kX, kY, kZ, kSlopeX, kSlopeY, kPhi});
  StructureSolver s(m, SolverOptions{});
  Eigen::VectorXd f = Eigen::VectorXd::Zero(m.dofs());
  f(6 * m.bitNode() + kY) = -P;
  s.setExternalNodalLoads(f);
  ASSERT_TRUE(s.settleStatic());
  const double exact = P * L * L * L / (3.0 * p.section.bendingStiffness_Nm2);
  const double tip = -s.positions()(6 * m.bitNode() + kY);
  const double tolerance = 0.005;  // 0.5 %
  EXPECT_LT(std::abs(tip - exact) / exact, tolerance) << "tip " << tip << " exact " << exact;
  std::printf("[measured] cantilever tip %.9g m, PL^3/3EI %.9g m, rel. error %.2e\n", tip, exact,
              std::abs(tip - exact) / exact);
}

TEST(StructureVerification, PinnedPinnedBendingFrequenciesModes1to4_40Elements) {
  const ReferencePipe p;
  const double L = 20.0;
  StructureModel m = makeUniformChain(40, L, p.section);
  fix(m, 0, {kX, kY, kZ, kPhi});
  fix(m, m.bitNode(), {kX, kY});
  ModalOptions o;
  o.modes = 12;
  const std::vector<double> f = lateralFrequencies(computeModes(m, o));
  ASSERT_GE(f.size(), 4u);
  const double EI = p.section.bendingStiffness_Nm2, mu = p.section.massPerLength_kg_m;
  const double tolerance = 0.005;  // 0.5 %
  for (int n = 1; n <= 4; ++n) {
    const double exact = n * n * kPi / (2 * L * L) * std::sqrt(EI / mu);
    EXPECT_LT(std::abs(f[n - 1] - exact) / exact, tolerance)
        << "mode " << n << ": " << f[n - 1] << " vs " << exact;
    std::printf("[measured] pinned-pinned mode %d: %.6f Hz vs %.6f Hz, rel. error %.2e\n", n,
                f[n - 1], exact, std::abs(f[n - 1] - exact) / exact);
  }
}

TEST(StructureVerification, CantileverBendingFrequenciesModes1to4_40Elements) {
  const ReferencePipe p;
  const double L = 20.0;
  StructureModel m = makeUniformChain(40, L, p.section);
  fix(m, 0, {kX, kY, kZ, kSlopeX, kSlopeY, kPhi});
  ModalOptions o;
  o.modes = 12;
  const std::vector<double> f = lateralFrequencies(computeModes(m, o));
  ASSERT_GE(f.size(), 4u);
  const double EI = p.section.bendingStiffness_Nm2, mu = p.section.massPerLength_kg_m;
  const double betaL[4] = {1.875104069, 4.694091133, 7.854757438,
                           10.99554073};  // roots of cos cosh = -1
  const double tolerance = 0.005;         // 0.5 %
  for (int n = 1; n <= 4; ++n) {
    const double exact = betaL[n - 1] * betaL[n - 1] / (2 * kPi * L * L) * std::sqrt(EI / mu);
    EXPECT_LT(std::abs(f[n - 1] - exact) / exact, tolerance)
        << "mode " << n << ": " << f[n - 1] << " vs " << exact;
    std::printf("[measured] cantilever mode %d: %.6f Hz vs %.6f Hz, rel. error %.2e\n", n, f[n - 1],
                exact, std::abs(f[n - 1] - exact) / exact);
  }
}

void checkAxialLoad(double loadOverCritical) {
  const ReferencePipe p;
  const double L = 20.0;
  const double EI = p.section.bendingStiffness_Nm2, mu = p.section.massPerLength_kg_m;
  const double pCr = kPi * kPi * EI / (L * L);
  BeamSection sec = p.section;
  sec.axialForce_N = loadOverCritical * pCr;  // tension positive
  StructureModel m = makeUniformChain(40, L, sec);
  fix(m, 0, {kX, kY, kZ, kPhi});
  fix(m, m.bitNode(), {kX, kY});
  ModalOptions o;
  o.modes = 12;
  const std::vector<double> f = lateralFrequencies(computeModes(m, o));
  ASSERT_GE(f.size(), 4u);
  const double tolerance = 0.005;  // 0.5 %
  for (int n = 1; n <= 4; ++n) {
    const double f0 = n * n * kPi / (2 * L * L) * std::sqrt(EI / mu);
    const double exact = f0 * std::sqrt(1 + sec.axialForce_N * L * L / (n * n * kPi * kPi * EI));
    EXPECT_LT(std::abs(f[n - 1] - exact) / exact, tolerance)
        << "P/Pcr " << loadOverCritical << " mode " << n << ": " << f[n - 1] << " vs " << exact;
    std::printf("[measured] P/Pcr %+.1f mode %d: %.6f Hz vs %.6f Hz, rel. error %.2e\n",
                loadOverCritical, n, f[n - 1], exact, std::abs(f[n - 1] - exact) / exact);
  }
}

TEST(StructureVerification, PinnedPinnedWithTensionHalfCriticalLoad) { checkAxialLoad(+0.5); }
TEST(StructureVerification, PinnedPinnedWithCompressionHalfCriticalLoad) { checkAxialLoad(-0.5); }

TEST(StructureVerification, FixedFreeShaftTorsionalFrequenciesModes1to4) {
  const ReferencePipe p;
  const double L = 20.0;
  StructureModel m = makeUniformChain(40, L, p.section);
  fix(m, 0, {kPhi});
  for (int i = 0; i < m.nodes; ++i) fix(m, i, {kX, kY, kZ, kSlopeX, kSlopeY});  // a pure shaft
  ModalOptions o;
  o.modes = 4;
  const std::vector<Mode> modes = computeModes(m, o);
  ASSERT_EQ(modes.size(), 4u);
  const double c =
      std::sqrt(p.section.torsionalStiffness_Nm2 / p.section.polarInertiaPerLength_kg_m);
  const double tolerance = 0.005;  // 0.5 %
  for (int n = 1; n <= 4; ++n) {
    EXPECT_EQ(modes[n - 1].kind, ModeKind::Torsional);
    const double exact = (2 * n - 1) * c / (4 * L);
    EXPECT_LT(std::abs(modes[n - 1].frequency_Hz - exact) / exact, tolerance)
        << "mode " << n << ": " << modes[n - 1].frequency_Hz << " vs " << exact;
    std::printf("[measured] torsion mode %d: %.4f Hz vs %.4f Hz, rel. error %.2e\n", n,
                modes[n - 1].frequency_Hz, exact,
                std::abs(modes[n - 1].frequency_Hz - exact) / exact);
  }
}

TEST(StructureVerification, ReferencePipeMassAndStiffnessMatchPhysicsSheet) {
  const ReferencePipe p;
  // docs/physics.md sec. 7: m = 8.14 kg/m, EI = 1.164e5 N m^2 (three significant figures).
  EXPECT_NEAR(p.section.massPerLength_kg_m, 8.14, 0.01);
  EXPECT_NEAR(p.section.bendingStiffness_Nm2, 1.164e5, 0.001e5);
}

}  // namespace
}  // namespace annulus::structure
