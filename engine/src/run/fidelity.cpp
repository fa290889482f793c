// Fidelity presets: the resolution a recomputation or a calibration run may cost.
#include <algorithm>

#include "annulus/run/simulation.hpp"

namespace annulus {

Scenario applyFidelity(Scenario s, Fidelity f) {
  // Resolution only: physics inputs are never touched. Spacing keeps >= 4 particles across the
  // concentric gap (the fluid module's floor); simulated time is capped so that the cost is
  // bounded.
  const double gap = 0.5 * (s.well.holeDiameter_m - s.string.outerDiameter_m);
  auto set = [&](int maxElements, double spacingFraction, int strips, double maxEnd_s) {
    s.string.elements = std::min(s.string.elements, maxElements);
    if (s.fluid) {
      s.fluid->particleSpacing_m = std::max(s.fluid->particleSpacing_m, gap * spacingFraction);
      s.fluid->strips = std::min(s.fluid->strips, strips);
    }
    if (s.simulation.endTime_s > maxEnd_s) {
      const double frac = s.simulation.averagingStart_s / s.simulation.endTime_s;
      s.simulation.endTime_s = maxEnd_s;
      s.simulation.averagingStart_s = frac * maxEnd_s;
      s.simulation.outputInterval_s = std::min(s.simulation.outputInterval_s, maxEnd_s / 20);
    }
  };
  switch (f) {
    case Fidelity::AsGiven:
      break;
    // One strip: the fluid is 98% of a two-way run's cost and each strip costs the same, so a
    // strip fewer halves the run. The error this costs is measured on the 20 m benchmark against
    // two strips (models/reports/paper-comparison.md).
    case Fidelity::Calibration:
      set(40, 0.24, 1, 0.4);
      break;
    case Fidelity::Standard:
      set(100, 0.18, 5, 1.5);
      break;
    case Fidelity::Fine:
      break;
    case Fidelity::CalibrationFine:  // 8 particles across the gap
      set(40, 0.12, 1, 0.4);
      break;
  }
  return s;
}

}  // namespace annulus
