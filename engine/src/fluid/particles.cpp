#include "annulus/fluid/particles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "annulus/core/error.hpp"

namespace annulus::fluid {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

int ringCount(double radius_m, double spacing_m) {
  return std::max(1, static_cast<int>(std::lround(2.0 * kPi * radius_m / spacing_m)));
}

WallSurface plane(const Vec3& point, const Vec3& normal) {
  WallSurface s;
  s.type = WallSurface::Type::Plane;
  s.pointOffset_m = point;
  s.normal = normal.normalized();
  return s;
}

WallSurface cylinder(double radius_m, bool fluidOutside) {
  WallSurface s;
  s.type = WallSurface::Type::Cylinder;
  s.radius_m = radius_m;
  s.fluidOutside = fluidOutside;
  return s;
}

ParticleKind layerKind(int layer) {
  return layer < kWallLayers ? ParticleKind::Wall : ParticleKind::Dummy;
}

// Rings of wall particles behind a cylinder surface; layer 0 carries the surface element.
void addCylinderWall(Domain& d, int wallIndex, double radius_m, bool fluidOutside, double z_m,
                     double sliceLength_m) {
  const Wall& w = d.walls[static_cast<std::size_t>(wallIndex)];
  const double l = d.spacing_m;
  for (int layer = 0; layer < kWallLayers + kDummyLayers; ++layer) {
    const double depth = (layer + 0.5) * l;
    const double r = fluidOutside ? radius_m - depth : radius_m + depth;
    if (r <= 0.25 * l) break;
    const int n = ringCount(r, l);
    const double element = layer == 0 ? 2.0 * kPi * radius_m / n * sliceLength_m : 0.0;
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * kPi * k / n;
      const Vec3 x = w.centre_m + Vec3(r * std::cos(a), r * std::sin(a), z_m);
      d.particles.addWallParticle(wallIndex, x, w.centre_m, layerKind(layer), element);
    }
  }
}

void checkSpacing(ProblemList& p, const std::string& path, double spacing_m) {
  p.requireRange(path, spacing_m, 0.0, kInf, "m", true);
}
}  // namespace

double WallSurface::signedDistance_m(const Vec3& x, const Vec3& centre) const {
  if (type == Type::Plane) return (x - centre - pointOffset_m).dot(normal);
  Vec3 r = x - centre;
  r.z() = 0.0;
  const double rho = r.norm();
  return fluidOutside ? rho - radius_m : radius_m - rho;
}

Vec3 WallSurface::fluidNormal(const Vec3& x, const Vec3& centre) const {
  if (type == Type::Plane) return normal;
  Vec3 r = x - centre;
  r.z() = 0.0;
  const double rho = r.norm();
  const Vec3 radial = rho > 0.0 ? Vec3(r / rho) : Vec3::UnitX();
  return fluidOutside ? radial : Vec3(-radial);
}

void ParticleSet::addFluid(const Vec3& x, const Vec3& v) {
  position_m.push_back(x);
  velocity_m_s.push_back(v);
  pressure_Pa.push_back(0.0);
  numberDensity.push_back(0.0);
  viscosity_Pa_s.push_back(0.0);
  axialVelocity_m_s.push_back(0.0);
  kind.push_back(ParticleKind::Fluid);
  wall.push_back(-1);
  wallOffset_m.push_back(Vec3::Zero());
  surfaceElement_m.push_back(0.0);
}

void ParticleSet::addWallParticle(int wallIndex, const Vec3& x, const Vec3& wallCentre,
                                  ParticleKind k, double surfaceElement) {
  addFluid(x);
  kind.back() = k;
  wall.back() = wallIndex;
  wallOffset_m.back() = x - wallCentre;
  surfaceElement_m.back() = surfaceElement;
}

std::size_t ParticleSet::count(ParticleKind k) const {
  return static_cast<std::size_t>(std::count(kind.begin(), kind.end(), k));
}

int Domain::wallIndex(const std::string& name) const {
  for (std::size_t i = 0; i < walls.size(); ++i)
    if (walls[i].name == name) return static_cast<int>(i);
  return -1;
}

Domain makeTank(const TankSpec& s) {
  ProblemList p;
  checkSpacing(p, "tank.spacing_m", s.spacing_m);
  p.requireRange("tank.width_m", s.width_m, 4.0 * s.spacing_m, kInf, "m");
  p.requireRange("tank.height_m", s.height_m, 4.0 * s.spacing_m, kInf, "m");
  p.requireRange("tank.fillWidth_m", s.fillWidth_m, s.spacing_m, s.width_m, "m");
  p.requireRange("tank.fillHeight_m", s.fillHeight_m, s.spacing_m, s.height_m, "m");
  p.throwIfAny();
  Domain d;
  d.dimension = 2;
  d.spacing_m = s.spacing_m;
  d.closed = false;
  d.walls.push_back({"bottom", plane(Vec3::Zero(), Vec3::UnitY())});
  d.walls.push_back({"left", plane(Vec3::Zero(), Vec3::UnitX())});
  d.walls.push_back({"right", plane(Vec3(s.width_m, 0, 0), -Vec3::UnitX())});
  const double l = s.spacing_m;
  const int nx = static_cast<int>(std::lround(s.width_m / l));
  const int ny = static_cast<int>(std::lround(s.height_m / l));
  const int fx = static_cast<int>(std::lround(s.fillWidth_m / l));
  const int fy = static_cast<int>(std::lround(s.fillHeight_m / l));
  const int layers = kWallLayers + kDummyLayers;
  for (int i = -layers; i < nx + layers; ++i) {
    for (int j = -layers; j < ny; ++j) {
      const Vec3 x((i + 0.5) * l, (j + 0.5) * l, 0.0);
      const bool inside = i >= 0 && i < nx && j >= 0;
      if (inside) {
        if (i < fx && j < fy) d.particles.addFluid(x);
        continue;
      }
      // Depth behind the nearest wall in whole layers; the corner belongs to the bottom.
      const int depthBottom = j < 0 ? -j - 1 : -1;
      const int depthLeft = i < 0 ? -i - 1 : -1;
      const int depthRight = i >= nx ? i - nx : -1;
      const int depth = std::max({depthBottom, depthLeft, depthRight});
      int wall = 0;
      if (depthBottom < 0) wall = depthLeft >= 0 ? 1 : 2;
      const bool surfaceLayer =
          depth == 0 && ((wall == 0 && i >= 0 && i < nx) || (wall != 0 && j >= 0));
      d.particles.addWallParticle(wall, x, Vec3::Zero(), layerKind(depth), surfaceLayer ? l : 0.0);
    }
  }
  return d;
}

Domain makeChannel(double height_m, double length_m, double spacing_m) {
  ProblemList p;
  checkSpacing(p, "channel.spacing_m", spacing_m);
  p.requireRange("channel.height_m", height_m, 4.0 * spacing_m, kInf, "m");
  p.requireRange("channel.length_m", length_m, 8.0 * spacing_m, kInf, "m");
  p.throwIfAny();
  Domain d;
  d.dimension = 2;
  d.spacing_m = spacing_m;
  d.closed = true;
  d.walls.push_back({"bottom", plane(Vec3::Zero(), Vec3::UnitY())});
  d.walls.push_back({"top", plane(Vec3(0, height_m, 0), -Vec3::UnitY())});
  const double l = spacing_m;
  const int nx = static_cast<int>(std::lround(length_m / l));
  const int ny = static_cast<int>(std::lround(height_m / l));
  const int layers = kWallLayers + kDummyLayers;
  d.periodic = {true, false, false};
  d.periodicOrigin_m = Vec3::Zero();
  d.periodicLength_m = Vec3(nx * l, 0, 0);
  for (int i = 0; i < nx; ++i) {
    for (int j = -layers; j < ny + layers; ++j) {
      const Vec3 x((i + 0.5) * l, (j + 0.5) * l, 0.0);
      if (j >= 0 && j < ny) {
        d.particles.addFluid(x);
      } else {
        const int wall = j < 0 ? 0 : 1;
        const int depth = j < 0 ? -j - 1 : j - ny;
        d.particles.addWallParticle(wall, x, Vec3::Zero(), layerKind(depth), depth == 0 ? l : 0.0);
      }
    }
  }
  d.flowArea_m2 = ny * l;  // per unit depth
  return d;
}

namespace {
void checkAnnulus(const AnnulusSpec& s, bool threeD) {
  ProblemList p;
  checkSpacing(p, "annulus.spacing_m", s.spacing_m);
  p.requireRange("annulus.innerRadius_m", s.innerRadius_m, 0.0, kInf, "m", true);
  p.requireRange("annulus.outerRadius_m", s.outerRadius_m, s.innerRadius_m, kInf, "m", true);
  const double gap = s.outerRadius_m - s.innerRadius_m;
  // Fewer than 4 particles across the concentric gap and the film has no interior particles.
  if (s.spacing_m > 0.0 && gap > 0.0 && gap / s.spacing_m < 4.0 - 1e-9)
    p.add("annulus.spacing_m", "spacing " + formatNumber(s.spacing_m) +
                                   " m gives fewer than 4 particles across the " +
                                   formatNumber(gap) + " m gap");
  const double e = std::hypot(s.innerOffset_m.x(), s.innerOffset_m.y());
  if (gap > 0.0 && s.spacing_m > 0.0 && e > gap - 2.0 * s.spacing_m)
    p.add("annulus.innerOffset_m",
          "offset " + formatNumber(e) + " m leaves less than two particle spacings of gap");
  if (threeD)
    p.requireRange("annulus.axialLength_m", s.axialLength_m, 4.0 * s.spacing_m, kInf, "m");
  p.throwIfAny();
}

void fillAnnulusSlice(Domain& d, const AnnulusSpec& s, double z_m) {
  const double l = s.spacing_m;
  const Vec3 inner = s.innerOffset_m;
  // Rings concentric with the hole; those closer than 0.4 l to the (offset) pipe surface are
  // dropped.
  const int layers = static_cast<int>(
      std::floor((s.outerRadius_m - s.innerRadius_m + std::hypot(inner.x(), inner.y())) / l));
  for (int k = 0; k < layers; ++k) {
    const double r = s.outerRadius_m - (k + 0.5) * l;
    if (r <= 0.0) break;
    const int n = ringCount(r, l);
    for (int m = 0; m < n; ++m) {
      const double a = 2.0 * kPi * m / n;
      const Vec3 x(r * std::cos(a), r * std::sin(a), z_m);
      const double gapToPipe = std::hypot(x.x() - inner.x(), x.y() - inner.y()) - s.innerRadius_m;
      if (gapToPipe >= 0.4 * l) d.particles.addFluid(x);
    }
  }
}
}  // namespace

Domain makeAnnulus2d(const AnnulusSpec& s) {
  checkAnnulus(s, false);
  Domain d;
  d.dimension = 2;
  d.spacing_m = s.spacing_m;
  d.closed = true;
  d.walls.push_back({"inner", cylinder(s.innerRadius_m, true),
                     Vec3(s.innerOffset_m.x(), s.innerOffset_m.y(), 0)});
  d.walls.push_back({"outer", cylinder(s.outerRadius_m, false)});
  fillAnnulusSlice(d, s, 0.0);
  addCylinderWall(d, 0, s.innerRadius_m, true, 0.0, 1.0);
  addCylinderWall(d, 1, s.outerRadius_m, false, 0.0, 1.0);
  d.flowArea_m2 = kPi * (s.outerRadius_m * s.outerRadius_m - s.innerRadius_m * s.innerRadius_m);
  return d;
}

Domain makeAnnulus3d(const AnnulusSpec& s) {
  checkAnnulus(s, true);
  Domain d;
  d.dimension = 3;
  d.spacing_m = s.spacing_m;
  d.closed = true;
  d.walls.push_back({"inner", cylinder(s.innerRadius_m, true),
                     Vec3(s.innerOffset_m.x(), s.innerOffset_m.y(), 0)});
  d.walls.push_back({"outer", cylinder(s.outerRadius_m, false)});
  const double l = s.spacing_m;
  const int nz = static_cast<int>(std::lround(s.axialLength_m / l));
  for (int k = 0; k < nz; ++k) {
    const double z = (k + 0.5) * l;
    fillAnnulusSlice(d, s, z);
    addCylinderWall(d, 0, s.innerRadius_m, true, z, l);
    addCylinderWall(d, 1, s.outerRadius_m, false, z, l);
  }
  d.periodic = {false, false, true};
  d.periodicOrigin_m = Vec3::Zero();
  d.periodicLength_m = Vec3(0, 0, nz * l);
  d.flowArea_m2 = kPi * (s.outerRadius_m * s.outerRadius_m - s.innerRadius_m * s.innerRadius_m);
  return d;
}

Domain makePipeBore2d(double radius_m, double spacing_m) {
  ProblemList p;
  checkSpacing(p, "bore.spacing_m", spacing_m);
  p.requireRange("bore.radius_m", radius_m, 4.0 * spacing_m, kInf, "m");
  p.throwIfAny();
  Domain d;
  d.dimension = 2;
  d.spacing_m = spacing_m;
  d.closed = true;
  d.walls.push_back({"bore", cylinder(radius_m, false)});
  const double l = spacing_m;
  const int layers = static_cast<int>(std::floor(radius_m / l));
  for (int k = 0; k < layers; ++k) {
    const double r = radius_m - (k + 0.5) * l;
    const int n = ringCount(r, l);
    for (int m = 0; m < n; ++m) {
      const double a = 2.0 * kPi * m / n;
      d.particles.addFluid(Vec3(r * std::cos(a), r * std::sin(a), 0.0));
    }
  }
  addCylinderWall(d, 0, radius_m, false, 0.0, 1.0);
  d.flowArea_m2 = kPi * radius_m * radius_m;
  return d;
}

}  // namespace annulus::fluid
