// Minimum-curvature well path (docs/torque-drag.md sec. 1): between two stations the tangent
// turns at a constant rate in the plane of the two tangents, t(f) = cos(f b) t1 + sin(f b) n,
// b the dogleg angle, n the unit normal toward t2; the position is the integral of t.
#include "annulus/well/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace annulus::well {
namespace {

// Below this dogleg an arc is treated as straight (the series terms are below 1e-16 relative).
constexpr double kStraight_rad = 1e-9;

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 axpy(double a, const Vec3& x, const Vec3& y) {
  return {a * x[0] + y[0], a * x[1] + y[1], a * x[2] + y[2]};
}
Vec3 scaled(double a, const Vec3& x) { return {a * x[0], a * x[1], a * x[2]}; }

}  // namespace

Vec3 tangentOf(double inclination_rad, double azimuth_rad) {
  return {std::sin(inclination_rad) * std::cos(azimuth_rad),
          std::sin(inclination_rad) * std::sin(azimuth_rad), std::cos(inclination_rad)};
}

Trajectory::Trajectory(std::vector<SurveyStation> stations) : stations_(std::move(stations)) {
  positions_.push_back({0.0, 0.0, 0.0});
  for (std::size_t i = 0; i + 1 < stations_.size(); ++i) {
    const SurveyStation& a = stations_[i];
    const SurveyStation& b = stations_[i + 1];
    const Vec3 t1 = tangentOf(a.inclination_rad, a.azimuth_rad);
    const Vec3 t2 = tangentOf(b.inclination_rad, b.azimuth_rad);
    const double c = std::clamp(dot(t1, t2), -1.0, 1.0);
    Arc arc{t1, {0, 0, 0}, 0.0, b.md_m - a.md_m};
    // The angle from the chord form is accurate for small doglegs (acos loses digits there).
    const Vec3 d = axpy(-1.0, t1, t2);
    arc.dogleg_rad = 2.0 * std::asin(std::min(1.0, 0.5 * std::sqrt(dot(d, d))));
    if (arc.dogleg_rad > kStraight_rad) {
      Vec3 perp = axpy(-c, t1, t2);
      // A half turn leaves the plane open: take the vertical plane through t1.
      if (dot(perp, perp) < 1e-24) perp = axpy(-t1[2], t1, Vec3{0.0, 0.0, 1.0});
      if (dot(perp, perp) < 1e-24) perp = {1.0, 0.0, 0.0};
      arc.normal = scaled(1.0 / std::sqrt(dot(perp, perp)), perp);
    }
    arcs_.push_back(arc);
    // Position at the arc's end: L/b (sin b t1 + (1 - cos b) n); L t1 + L b/2 n when straight.
    const double bta = arc.dogleg_rad, L = arc.length_m;
    const double along = bta > kStraight_rad ? L * std::sin(bta) / bta : L;
    const double across = bta > kStraight_rad ? L * (1.0 - std::cos(bta)) / bta : 0.0;
    positions_.push_back(axpy(across, arc.normal, axpy(along, t1, positions_.back())));
  }
  const Vec3& end = positions_.back();
  vsAzimuth_rad_ = std::hypot(end[0], end[1]) > 1e-9 ? std::atan2(end[1], end[0]) : 0.0;
}

std::size_t Trajectory::arcIndex(double md_m) const {
  const auto it = std::upper_bound(stations_.begin(), stations_.end(), md_m,
                                   [](double m, const SurveyStation& s) { return m < s.md_m; });
  const std::size_t i = it == stations_.begin() ? 0 : std::size_t(it - stations_.begin()) - 1;
  return std::min(i, arcs_.size() - 1);
}

PathPoint Trajectory::at(double md_m) const { return atOnArc(md_m, arcIndex(md_m)); }

void Trajectory::verticalComponents(double md_m, std::size_t i, double& tz, double& kz_1_m,
                                    double& kk_1_m2) const {
  const Arc& arc = arcs_[i];
  const double kappa = arc.dogleg_rad > kStraight_rad ? arc.dogleg_rad / arc.length_m : 0.0;
  const double phi = kappa * (md_m - stations_[i].md_m);
  const double c = std::cos(phi), s = std::sin(phi);
  tz = c * arc.t1[2] + s * arc.normal[2];
  kz_1_m = kappa * (c * arc.normal[2] - s * arc.t1[2]);
  kk_1_m2 = kappa * kappa;
}

PathPoint Trajectory::atOnArc(double md_m, std::size_t i) const {
  const Arc& arc = arcs_[i];
  const double ds = md_m - stations_[i].md_m;  // may run past the last station (straight on)
  PathPoint p;
  p.md_m = md_m;
  const double kappa = arc.dogleg_rad > kStraight_rad ? arc.dogleg_rad / arc.length_m : 0.0;
  const double phi = kappa * ds;
  const Vec3& p0 = positions_[i];
  if (kappa > 0.0) {
    p.tangent = axpy(std::sin(phi), arc.normal, scaled(std::cos(phi), arc.t1));
    p.position_m =
        axpy((1.0 - std::cos(phi)) / kappa, arc.normal, axpy(std::sin(phi) / kappa, arc.t1, p0));
    // dt/ds = kappa (-sin(phi) t1 + cos(phi) n)
    p.curvature_1_m =
        scaled(kappa, axpy(std::cos(phi), arc.normal, scaled(-std::sin(phi), arc.t1)));
  } else {
    p.tangent = arc.t1;
    p.position_m = axpy(ds, arc.t1, p0);
  }
  p.inclination_rad = std::acos(std::clamp(p.tangent[2], -1.0, 1.0));
  const double h = std::hypot(p.tangent[0], p.tangent[1]);
  p.azimuth_rad = h > 1e-12 ? std::atan2(p.tangent[1], p.tangent[0]) : stations_[i].azimuth_rad;
  if (p.azimuth_rad < 0) p.azimuth_rad += 2.0 * 3.14159265358979323846;
  p.doglegSeverity_rad_m = kappa;
  return p;
}

}  // namespace annulus::well
