// The string at one bit depth cut into integration cells (docs/torque-drag.md sec. 2).
#include <algorithm>
#include <cmath>

#include "annulus/core/error.hpp"
#include "annulus/well/torque_drag.hpp"

namespace annulus::well {
namespace {

constexpr double kSameMd_m = 1e-9;

// Component joints from the bit up; the top component reaches the surface whatever its length.
std::vector<double> componentBottoms(const Well& w, double bitDepth_m) {
  std::vector<double> bottoms;
  double md = bitDepth_m;
  for (const StringComponent& c : w.stringComponents) {
    bottoms.push_back(md);
    md -= c.length_m;
  }
  return bottoms;
}

int componentAt(const std::vector<double>& bottoms, double md_m) {
  // bottoms decrease; the component holding md is the last one whose bottom is below md.
  int k = 0;
  for (std::size_t i = 0; i < bottoms.size(); ++i)
    if (bottoms[i] >= md_m) k = static_cast<int>(i);
  return k;
}

std::vector<double> breakpoints(const Well& w, const Trajectory& path, double bitDepth_m,
                                const std::vector<double>& bottoms,
                                const std::vector<double>& extra) {
  std::vector<double> b = {0.0, bitDepth_m};
  for (const SurveyStation& s : path.stations()) b.push_back(s.md_m);
  for (const HoleSection& h : w.holeSections) b.push_back(h.bottomMd_m);
  for (double m : bottoms) b.push_back(m);
  b.insert(b.end(), extra.begin(), extra.end());
  std::vector<double> out;
  std::sort(b.begin(), b.end());
  for (double m : b) {
    if (m < 0.0 || m > bitDepth_m) continue;
    if (out.empty() || m - out.back() > kSameMd_m) out.push_back(m);
  }
  return out;
}

StringGrid::Geometry geometryAt(const Trajectory& path, double md_m, std::size_t arc) {
  StringGrid::Geometry g{};
  path.verticalComponents(md_m, arc, g.tz, g.kz_1_m, g.kk_1_m2);
  return g;
}

}  // namespace

StringGrid buildGrid(const Well& w, const Trajectory& path, double bitDepth_m,
                     const TorqueDragOptions& o) {
  const double hole_m = std::min(w.holeBottom_m(), path.endMd_m());
  if (!(bitDepth_m > 0.0 && bitDepth_m <= hole_m + 1e-6))
    throw InputError("bit_depth_m", "value " + formatNumber(bitDepth_m) +
                                        " m is out of range; allowed (0, " + formatNumber(hole_m) +
                                        "] m (the hole)");
  if (!(o.maxStep_m > 0.0))
    throw InputError("max_step_m", "value " + formatNumber(o.maxStep_m) + " must be > 0 m");
  const std::vector<double> bottoms = componentBottoms(w, bitDepth_m);
  const std::vector<double> bp = breakpoints(w, path, bitDepth_m, bottoms, o.extraBreakpoints_m);
  StringGrid g;
  g.bitDepth_m = bitDepth_m;
  for (std::size_t j = 0; j + 1 < bp.size(); ++j) {
    const double span = bp[j + 1] - bp[j];
    const int n = std::max(1, static_cast<int>(std::ceil(span / o.maxStep_m - 1e-9)));
    const double h = span / n;
    const double mid = 0.5 * (bp[j] + bp[j + 1]);
    const std::size_t arc = path.arcIndex(mid);
    const int ci = componentAt(bottoms, mid);
    const StringComponent& c = w.stringComponents[static_cast<std::size_t>(ci)];
    int hi = 0;
    while (hi + 1 < static_cast<int>(w.holeSections.size()) &&
           w.holeSections[static_cast<std::size_t>(hi)].bottomMd_m <= mid)
      ++hi;
    const HoleSection& hs = w.holeSections[static_cast<std::size_t>(hi)];
    double mu = hs.frictionCoefficient;
    if (hs.cased && o.casedFriction >= 0.0) mu = o.casedFriction;
    if (!hs.cased && o.openFriction >= 0.0) mu = o.openFriction;
    for (int k = 0; k < n; ++k) {
      StringGrid::Cell cell;
      cell.topMd_m = bp[j] + k * h;
      cell.length_m = h;
      // A cell's top is the bottom of the one above it on the same arc.
      cell.top = k > 0 ? g.cells.back().bottom : geometryAt(path, cell.topMd_m, arc);
      cell.mid = geometryAt(path, cell.topMd_m + 0.5 * h, arc);
      cell.bottom = geometryAt(path, cell.topMd_m + h, arc);
      cell.weight_N_m = buoyedWeight_N_m(c, w.mudDensity_kg_m3);
      cell.friction = mu;
      cell.torqueRadius_m = c.torqueRadius_m.value_or(0.5 * c.outerDiameter_m);
      cell.bendingStiffness_Nm2 = bendingStiffness_Nm2(c);
      cell.radialClearance_m = 0.5 * (hs.innerDiameter_m - c.outerDiameter_m);
      cell.component = ci;
      cell.holeSection = hi;
      cell.cased = hs.cased;
      g.cells.push_back(cell);
    }
  }
  return g;
}

}  // namespace annulus::well
