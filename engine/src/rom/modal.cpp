#include "annulus/rom/modal.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "annulus/core/constants.hpp"

namespace annulus::rom {
namespace {

struct RawMode {
  double frequency_Hz;
  int kind;  // 0 lateral, 1 torsional, 2 axial
};

const char* kindName(int k) { return k == 0 ? "lateral" : (k == 1 ? "torsional" : "axial"); }

constexpr int kMaxModes = 64;

}  // namespace

int analyticNaturalModes(const ModalParameters& p, int count, NaturalMode* out, int capacity) {
  count = std::clamp(count, 0, std::min(capacity, kMaxModes));
  const double L = p.length_m;
  double mass_kg_m = p.steelMassPerLength_kg_m;
  double internal_kg_m = 0.0;
  if (p.hasFluidLoading) {
    internal_kg_m = p.internalMassPerLength_kg_m;
    mass_kg_m += internal_kg_m + p.annularAddedMassPerLength_kg_m;
  }
  const double tension_N = -p.feedForce_N - p.pumpPressure_Pa * p.boreArea_m2;
  const double ks = p.supportStiffness_N_m2;
  std::array<RawMode, 3 * kMaxModes> raw{};
  int nRaw = 0;
  // Lateral: search n upward until `count` unbuckled modes are found (bounded).
  int lateral = 0;
  for (int n = 1; n <= 4 * kMaxModes && lateral < count; ++n) {
    const double k = n * kPi / L;
    const double w2 = (p.bendingStiffness_Nm2 * k * k * k * k + tension_N * k * k + ks) / mass_kg_m;
    if (w2 <= 0.0) continue;
    raw[nRaw++] = {std::sqrt(w2) / (2.0 * kPi), 0};
    ++lateral;
  }
  const double cTorsion = std::sqrt(p.torsionalStiffness_Nm2 / p.polarInertiaPerLength_kg_m);
  const double cAxial = std::sqrt(p.axialStiffness_N / (p.steelMassPerLength_kg_m + internal_kg_m));
  for (int n = 1; n <= count; ++n) {
    raw[nRaw++] = {(2.0 * n - 1.0) / (4.0 * L) * cTorsion, 1};
    raw[nRaw++] = {(2.0 * n - 1.0) / (4.0 * L) * cAxial, 2};
  }
  std::sort(raw.begin(), raw.begin() + nRaw,
            [](const RawMode& a, const RawMode& b) { return a.frequency_Hz < b.frequency_Hz; });
  const int m = std::min(count, nRaw);
  for (int i = 0; i < m; ++i) {
    out[i].frequency_Hz = raw[i].frequency_Hz;
    out[i].kind = kindName(raw[i].kind);
  }
  return m;
}

std::vector<NaturalMode> analyticNaturalModes(const ModalParameters& p, int count) {
  std::vector<NaturalMode> modes(static_cast<std::size_t>(std::clamp(count, 0, kMaxModes)));
  modes.resize(static_cast<std::size_t>(
      analyticNaturalModes(p, count, modes.data(), static_cast<int>(modes.size()))));
  return modes;
}

}  // namespace annulus::rom
