#pragma once
// The well path by minimum curvature: each pair of survey stations is joined by a circular arc
// (docs/torque-drag.md sec. 1). Position, tangent, curvature and dogleg severity at any MD.
#include <array>
#include <vector>

#include "annulus/well/well.hpp"

namespace annulus::well {

using Vec3 = std::array<double, 3>;  // (north, east, down) in m, or a direction in that frame

struct PathPoint {
  double md_m = 0.0;
  Vec3 position_m{};     // north, east, TVD
  Vec3 tangent{};        // unit, downhole
  Vec3 curvature_1_m{};  // dt/ds: the arc's curvature times its principal normal
  double inclination_rad = 0.0;
  double azimuth_rad = 0.0;
  double doglegSeverity_rad_m = 0.0;  // |dt/ds| of the arc that holds md
};

class Trajectory {
 public:
  // stations: MD strictly increasing, at least 2 (as the loader guarantees).
  explicit Trajectory(std::vector<SurveyStation> stations);
  PathPoint at(double md_m) const;
  // At md_m on arc `arc` (the arc from station arc to arc + 1), extended beyond its ends: a
  // cell that ends on a station takes both ends from its own arc.
  PathPoint atOnArc(double md_m, std::size_t arc) const;
  std::size_t arcIndex(double md_m) const;
  // Only the vertical components of the tangent and of dt/ds, and |dt/ds|^2, on arc `arc`
  // (the soft-string sweep's needs; one sin/cos pair).
  void verticalComponents(double md_m, std::size_t arc, double& tz, double& kz_1_m,
                          double& kk_1_m2) const;
  const std::vector<SurveyStation>& stations() const { return stations_; }
  // Position of each station (same order as stations()).
  const std::vector<Vec3>& stationPositions_m() const { return positions_; }
  double endMd_m() const { return stations_.back().md_m; }
  // Horizontal distance from the wellhead along the azimuth of the bottom (vertical section).
  double verticalSectionAzimuth_rad() const { return vsAzimuth_rad_; }

 private:
  struct Arc {
    Vec3 t1, normal;    // start tangent; unit normal toward the end tangent (zero if straight)
    double dogleg_rad;  // total angle turned
    double length_m;
  };
  std::vector<SurveyStation> stations_;
  std::vector<Vec3> positions_;
  std::vector<Arc> arcs_;
  double vsAzimuth_rad_ = 0.0;
};

Vec3 tangentOf(double inclination_rad, double azimuth_rad);

}  // namespace annulus::well
