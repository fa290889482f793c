// Modal ROM (dry modes + projected added mass and geometric stiffness) against the full FE modal
// analysis of the structure module, and both against the closed-form pinned-pinned beam.
#include <gtest/gtest.h>

#include <cmath>

#include "annulus/geometry/derived.hpp"
#include "annulus/rom/modal.hpp"
#include "annulus/rom/modal_rom.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/rom/parameters_from_scenario.hpp"
#include "annulus/structure/modal.hpp"

namespace {

using namespace annulus;
using namespace annulus::rom;

Scenario benchmark() {
  return loadScenarioFile(std::string(ANNULUS_SOURCE_DIR) +
                          "/models/scenarios/paper-benchmark.yaml");
}

std::vector<double> fullPositiveFrequencies(const Scenario& s, int elements, int count) {
  const structure::StructureModel m = modalModelFromScenario(s, elements);
  structure::ModalOptions o;
  o.modes = count + 16;  // buckled (negative) eigenvalues may come first
  o.supportStiffness_N_m2 = s.modal.supportStiffness_N_m2;
  o.supportAngle_deg = s.modal.supportAngle_deg;
  std::vector<double> f;
  for (const auto& md : structure::computeModes(m, o))
    if (md.eigenvalue_rad2_s2 > 0 && static_cast<int>(f.size()) < count)
      f.push_back(md.frequency_Hz);
  return f;
}

// DESIGN/issue requirement: < 1% for the first 6 modes across the model's density, pressure and
// feed ranges (1000-1400 kg/m3, 0.5-8 MPa, 0-15 kN), at the corners and the centre of that box.
TEST(RomModalVerification, ProjectionMatchesFullModalAnalysisWithinOnePercentFirstSixModes) {
  const Scenario base = benchmark();
  const int elements = 40;
  ModalRomOptions opt;
  opt.elements = elements;
  const ModalRom rom = modalRomFromScenario(base, opt);
  double worst = 0.0;
  for (double rho : {1000.0, 1200.0, 1400.0})
    for (double p : {0.5e6, 8e6})
      for (double feed : {0.0, 7500.0, 15000.0}) {
        OperatingPoint op = operatingPointOf(base);
        op.density_kg_m3 = rho;
        op.pumpPressure_Pa = p;
        op.feedForce_N = feed;
        const Scenario s = applyOperatingPoint(base, op);
        const std::vector<double> full = fullPositiveFrequencies(s, elements, 6);
        const std::vector<NaturalMode> red =
            rom.naturalModes(rho, effectiveTensionFromScenario_N(s, derive(s)), 6);
        ASSERT_EQ(full.size(), 6u);
        ASSERT_EQ(red.size(), 6u);
        for (int i = 0; i < 6; ++i) {
          const double rel = std::abs(red[i].frequency_Hz - full[i]) / full[i];
          worst = std::max(worst, rel);
          EXPECT_LT(rel, 0.01) << "rho " << rho << " p " << p << " feed " << feed << " mode "
                               << i + 1 << ": ROM " << red[i].frequency_Hz << " Hz, full "
                               << full[i] << " Hz";
        }
      }
  RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf(
      "modal ROM vs full FE modal, first 6 modes, 18 load cases: worst relative error %.3g\n",
      worst);
}

// docs/physics.md sec. 7: pinned-pinned f_n(P) = (n^2 pi / (2 L^2)) sqrt(EI/m) sqrt(1 + P L^2/(n^2
// pi^2 EI)), with m the wet mass per length; the ROM's lateral modes (two planes) must match within
// 0.5% for n = 1..3 with tension (no buckling), at 40 elements.
TEST(RomModalVerification, PinnedPinnedWetBeamUnderTensionMatchesClosedForm) {
  Scenario base = benchmark();
  ModalRomOptions opt;
  opt.elements = 40;
  const ModalRom rom = modalRomFromScenario(base, opt);
  const double rho = 1200.0, tension_N = 2000.0;
  Scenario s = base;
  s.fluid->density_kg_m3 = rho;
  const DerivedQuantities d = derive(s);
  const double m = d.section.steelMassPerLength_kg_m + d.fluid->internalMassPerLength_kg_m +
                   d.fluid->annularAddedMassPerLength_kg_m;
  const double EI = d.section.bendingStiffness_Nm2, L = s.string.length_m;
  const std::vector<NaturalMode> modes = rom.naturalModes(rho, tension_N, 6);
  for (int n = 1; n <= 3; ++n) {
    const double f = n * n * kPi / (2 * L * L) * std::sqrt(EI / m) *
                     std::sqrt(1 + tension_N * L * L / (n * n * kPi * kPi * EI));
    for (int plane = 0; plane < 2; ++plane) {
      const NaturalMode& md = modes[static_cast<std::size_t>(2 * (n - 1) + plane)];
      EXPECT_EQ(md.kind, "lateral");
      EXPECT_NEAR(md.frequency_Hz, f, 0.005 * f) << "n = " << n;
    }
  }
  // The closed-form model (rom/modal.hpp) at the same effective tension (a negative feed is a
  // pull) gives the same first lateral frequency within 0.5%.
  s.operation.feedForce_N = -tension_N;
  s.operation.pumpPressure_Pa = 0.0;
  const std::vector<NaturalMode> analytic =
      analyticNaturalModes(modalParametersFromScenario(s, derive(s)), 3);
  ASSERT_FALSE(analytic.empty());
  EXPECT_EQ(analytic[0].kind, "lateral");
  EXPECT_NEAR(analytic[0].frequency_Hz, modes[0].frequency_Hz, 0.005 * modes[0].frequency_Hz);
}

}  // namespace

// The decoupled query (each block of basis modes that the projections couple solved on its own;
// a uniform string's sine modes are 1x1 blocks) against one eigenproblem per DOF group: the same
// eigenvalues to 1e-10 relative across the load box, for the benchmark string and for one with
// an anisotropic elastic support (which couples the two bending planes into 2x2 blocks).
TEST(RomModalVerification, DecoupledBlocksGiveTheEigenvaluesOfTheWholeGroupProblem) {
  for (double supportAngle_deg : {-1.0, 30.0}) {
    Scenario base = benchmark();
    if (supportAngle_deg >= 0) {
      base.modal.supportStiffness_N_m2 = 2.0e5;
      base.modal.supportAngle_deg = supportAngle_deg;
    }
    ModalRomOptions blocked, whole;
    blocked.elements = whole.elements = 30;
    whole.decoupleThreshold = -1.0;
    const ModalRom a = modalRomFromScenario(base, blocked), b = modalRomFromScenario(base, whole);
    ASSERT_EQ(a.basisSize(), b.basisSize());
    std::vector<double> la(static_cast<std::size_t>(a.basisSize())), lb(la.size());
    std::vector<int> ka(la.size()), kb(la.size());
    double worst = 0.0;
    for (double rho : {1000.0, 1400.0})
      for (double tension_N : {-40000.0, 0.0, 5000.0}) {
        ASSERT_EQ(a.eigenvalues(rho, tension_N, la.data(), ka.data()),
                  b.eigenvalues(rho, tension_N, lb.data(), kb.data()));
        for (std::size_t i = 0; i < la.size(); ++i) {
          const double rel = std::abs(la[i] - lb[i]) / std::max(1.0, std::abs(lb[i]));
          worst = std::max(worst, rel);
          EXPECT_LT(rel, 1e-10) << "support angle " << supportAngle_deg << " rho " << rho << " T "
                                << tension_N << " eigenvalue " << i;
          EXPECT_EQ(ka[i], kb[i]);
        }
      }
    std::printf(
        "support angle %.0f deg: decoupled vs whole-group eigenvalues, worst relative difference "
        "%.3g\n",
        supportAngle_deg, worst);
  }
}
