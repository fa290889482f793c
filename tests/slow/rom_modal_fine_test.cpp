// Fine-mesh check of the modal ROM (the scenario's own 200 elements) against the full FE modal
// analysis, first 10 modes, across the model's density, pressure and feed ranges; tolerance 1%.
#include <gtest/gtest.h>

#include <cmath>

#include "annulus/geometry/derived.hpp"
#include "annulus/rom/modal_rom.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/rom/parameters_from_scenario.hpp"
#include "annulus/structure/modal.hpp"

namespace {

using namespace annulus;
using namespace annulus::rom;

TEST(RomModalSlow, FineMeshProjectionMatchesFullModalFirstTenModesWithinOnePercent) {
  const Scenario base =
      loadScenarioFile(std::string(ANNULUS_SOURCE_DIR) + "/models/scenarios/paper-benchmark.yaml");
  ModalRomOptions opt;
  opt.elements = base.string.elements;
  opt.basisModesPerGroup = 16;
  const ModalRom rom = modalRomFromScenario(base, opt);
  for (double rho : {1000.0, 1400.0})
    for (double p : {0.5e6, 8e6})
      for (double feed : {0.0, 15000.0}) {
        OperatingPoint op = operatingPointOf(base);
        op.density_kg_m3 = rho;
        op.pumpPressure_Pa = p;
        op.feedForce_N = feed;
        const Scenario s = applyOperatingPoint(base, op);
        structure::ModalOptions mo;
        mo.modes = 30;
        mo.supportStiffness_N_m2 = s.modal.supportStiffness_N_m2;
        mo.supportAngle_deg = s.modal.supportAngle_deg;
        std::vector<double> full;
        for (const auto& md : structure::computeModes(modalModelFromScenario(s, opt.elements), mo))
          if (md.eigenvalue_rad2_s2 > 0 && full.size() < 10) full.push_back(md.frequency_Hz);
        const auto red = rom.naturalModes(rho, effectiveTensionFromScenario_N(s, derive(s)), 10);
        ASSERT_EQ(full.size(), 10u);
        ASSERT_EQ(red.size(), 10u);
        for (int i = 0; i < 10; ++i)
          EXPECT_NEAR(red[i].frequency_Hz, full[i], 0.01 * full[i])
              << "rho " << rho << " p " << p << " feed " << feed;
      }
}

}  // namespace
