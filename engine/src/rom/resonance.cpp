#include "annulus/rom/resonance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace annulus::rom {

ExcitationOrders excitationOrders(const ResonanceSettings& s) {
  ExcitationOrders e{};
  e.order[0] = 1.0;
  e.order[1] = 2.0;
  e.order[2] = static_cast<double>(s.bitBladeCount);
  e.order[3] = s.pipeDiameter_m / (s.holeDiameter_m - s.pipeDiameter_m);
  return e;
}

std::vector<RpmWindow> safeRpmWindows(const NaturalMode* modes, int modeCount,
                                      const ResonanceSettings& s) {
  const ExcitationOrders e = excitationOrders(s);
  std::vector<RpmWindow> bands;
  bands.reserve(static_cast<std::size_t>(modeCount) * 4);
  for (int i = 0; i < modeCount; ++i)
    for (double order : e.order) {
      if (!(order > 0) || !(modes[i].frequency_Hz > 0)) continue;
      const double centre_rpm = 60.0 * modes[i].frequency_Hz / order;
      bands.push_back({centre_rpm * (1.0 - s.separation), centre_rpm * (1.0 + s.separation)});
    }
  std::sort(bands.begin(), bands.end(),
            [](const RpmWindow& a, const RpmWindow& b) { return a.from_rpm < b.from_rpm; });
  std::vector<RpmWindow> safe;
  double cursor = s.rpmRangeLo;
  for (const RpmWindow& b : bands) {
    if (b.to_rpm <= cursor) continue;
    if (b.from_rpm >= s.rpmRangeHi) break;
    if (b.from_rpm > cursor) safe.push_back({cursor, b.from_rpm});
    cursor = std::max(cursor, b.to_rpm);
  }
  if (cursor < s.rpmRangeHi) safe.push_back({cursor, s.rpmRangeHi});
  return safe;
}

ResonanceRisk resonanceRisk(double rpm, const NaturalMode* modes, int modeCount,
                            const ResonanceSettings& s) {
  ResonanceRisk r;
  const ExcitationOrders e = excitationOrders(s);
  double best = std::numeric_limits<double>::infinity();
  const double fRot_Hz = std::abs(rpm) / 60.0;
  if (fRot_Hz > 0)
    for (int i = 0; i < modeCount; ++i) {
      const double f = modes[i].frequency_Hz;
      if (!(f > 0)) continue;
      for (int k = 0; k < 4; ++k) {
        const double fe = e.order[k] * fRot_Hz;
        const double margin = std::abs(fe - f) / f;
        if (margin < best) {
          best = margin;
          r.nearestMode = i + 1;
          r.nearestModeFrequency_Hz = f;
          r.nearestExcitation = ExcitationOrders::name[k];
          r.nearestExcitationFrequency_Hz = fe;
        }
      }
    }
  r.margin = std::isfinite(best) ? best : 1.0;  // nothing excited (0 rpm): nearestMode stays 0
  r.score = std::isfinite(best) ? std::max(0.0, 1.0 - best / (2.0 * s.separation)) : 0.0;
  r.level = best < 0.5 * s.separation
                ? RiskLevel::High
                : (best < s.separation ? RiskLevel::Moderate : RiskLevel::Low);
  r.safeRpmWindows = safeRpmWindows(modes, modeCount, s);
  return r;
}

}  // namespace annulus::rom
