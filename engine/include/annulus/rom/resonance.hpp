#pragma once
// Resonance risk: natural frequencies against the excitations at the current rotary speed
// (docs/physics.md sec. 7): 1x (unbalance), 2x, blade count x (PDC bit), and backward whirl at
// omega D_pipe / (D_hole - D_pipe); industry practice keeps 15% separation.
#include <vector>

#include "annulus/model/prediction.hpp"

namespace annulus::rom {

struct ResonanceSettings {
  int bitBladeCount = 5;
  double separation = 0.15;  // the 15% rule
  double rpmRangeLo = 0.0;   // range searched for safe windows
  double rpmRangeHi = 800.0;
  double holeDiameter_m = 0.076;
  double pipeDiameter_m = 0.071;
};

// Multiples of the rotary frequency (in the order "1x", "2x", "bit_blades", "backward_whirl").
struct ExcitationOrders {
  double order[4];
  static constexpr const char* name[4] = {"1x", "2x", "bit_blades", "backward_whirl"};
};
ExcitationOrders excitationOrders(const ResonanceSettings& settings);

// margin = min over modes and excitations of |f_exc - f_mode| / f_mode.
// score = max(0, 1 - margin / (2 separation)): 1 on a mode, 0.5 at the 15% line, 0 at 30%.
// level: HIGH when margin < separation / 2, MODERATE when margin < separation, else LOW.
// Safe windows: the rpm range minus every band 60 f_mode (1 -/+ separation) / order.
// Zero rpm excites nothing: nearestMode 0, margin reported as 1, score 0, level LOW.
ResonanceRisk resonanceRisk(double rotarySpeed_rpm, const NaturalMode* modes, int modeCount,
                            const ResonanceSettings& settings);

std::vector<RpmWindow> safeRpmWindows(const NaturalMode* modes, int modeCount,
                                      const ResonanceSettings& settings);

}  // namespace annulus::rom
