#pragma once
// Particle storage, walls and domains of the MPS fluid solver (docs/physics.md sec. 4).
// Walls are wall particles (inside the pressure Poisson equation) backed by dummy layers (only
// in the number density and the viscous term), Koshizuka & Oka (1996). Each wall also carries
// its analytic surface (plane or circular cylinder), which gives the no-slip mirror distance,
// the clearance guard and the surface element of the pressure load.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace annulus::fluid {

using Vec3 = Eigen::Vector3d;

enum class ParticleKind : std::uint8_t { Fluid = 0, Wall = 1, Dummy = 2 };

struct WallSurface {
  enum class Type { Plane, Cylinder };
  Type type = Type::Plane;
  Vec3 pointOffset_m = Vec3::Zero();  // plane: a point on it, relative to the wall centre
  Vec3 normal = Vec3::UnitY();        // plane: unit normal pointing into the fluid
  double radius_m = 0.0;              // cylinder (axis along z through the wall centre)
  bool fluidOutside = true;           // cylinder: fluid outside (a pipe) or inside (a hole)

  // Positive in the fluid, negative inside the solid.
  double signedDistance_m(const Vec3& x, const Vec3& centre) const;
  // Unit normal pointing into the fluid at the point of the surface nearest x.
  Vec3 fluidNormal(const Vec3& x, const Vec3& centre) const;
};

// A rigid wall: translation with velocity_m_s and spin omega_rad_s about the z axis through
// centre_m. Rotating walls must be surfaces of revolution about that axis (a circle in 2-D),
// so the rotation lives in the particle velocities only and the particles do not orbit.
struct Wall {
  std::string name;
  WallSurface surface;
  Vec3 centre_m = Vec3::Zero();
  Vec3 velocity_m_s = Vec3::Zero();
  double omega_rad_s = 0.0;
  double axialVelocity_m_s = 0.0;  // 2.5-D strips: the wall's axial (out-of-plane) velocity

  Vec3 rigidVelocity_m_s(const Vec3& x) const {
    const Vec3 r = x - centre_m;
    return velocity_m_s + Vec3(-omega_rad_s * r.y(), omega_rad_s * r.x(), 0.0);
  }
};

struct ParticleSet {
  std::vector<Vec3> position_m;
  std::vector<Vec3> velocity_m_s;
  std::vector<double> pressure_Pa;
  std::vector<double> numberDensity;
  std::vector<double> viscosity_Pa_s;
  std::vector<double> axialVelocity_m_s;  // 2.5-D: out-of-plane velocity (zero otherwise)
  std::vector<ParticleKind> kind;
  std::vector<int> wall;           // owning wall, -1 for fluid
  std::vector<Vec3> wallOffset_m;  // position relative to the owning wall's centre
  std::vector<double>
      surfaceElement_m;  // wall surface carried (m in 2-D, m2 in 3-D); 0 off layer 1

  std::size_t size() const { return position_m.size(); }
  void addFluid(const Vec3& x, const Vec3& v = Vec3::Zero());
  void addWallParticle(int wallIndex, const Vec3& x, const Vec3& wallCentre, ParticleKind k,
                       double surfaceElement);
  std::size_t count(ParticleKind k) const;
};

struct Domain {
  int dimension = 2;       // 2 (also 2.5-D strips) or 3
  double spacing_m = 0.0;  // initial particle spacing l
  ParticleSet particles;
  std::vector<Wall> walls;
  std::array<bool, 3> periodic{false, false, false};
  Vec3 periodicOrigin_m = Vec3::Zero();
  Vec3 periodicLength_m = Vec3::Zero();
  bool closed = true;        // no free surface: the pressure level is fixed by zero mean
  double flowArea_m2 = 0.0;  // cross-section carrying the axial flow (2.5-D and 3-D segments)

  int wallIndex(const std::string& name) const;  // -1 when absent
};

// Ready domains. All throw annulus::InputError for non-physical or too-coarse input.
struct TankSpec {
  double width_m = 0.0, height_m = 0.0;          // tank interior
  double fillWidth_m = 0.0, fillHeight_m = 0.0;  // water block from the left bottom corner
  double spacing_m = 0.0;
};
Domain makeTank(const TankSpec& spec);

// Plane channel between y = 0 and y = height, periodic along x.
Domain makeChannel(double height_m, double length_m, double spacing_m);

struct AnnulusSpec {
  double innerRadius_m = 0.0;  // pipe outer radius R2 (the rotating, moving inner wall "inner")
  double outerRadius_m = 0.0;  // hole radius R1 (fixed wall "outer", centred at the origin)
  double spacing_m = 0.0;
  Vec3 innerOffset_m = Vec3::Zero();  // initial pipe centre (eccentricity)
  double axialLength_m = 0.0;         // 3-D segments only: periodic length along z
};
Domain makeAnnulus2d(const AnnulusSpec& spec);
Domain makeAnnulus3d(const AnnulusSpec& spec);
// Pipe bore: a circle of radius R filled with fluid (wall "bore").
Domain makePipeBore2d(double radius_m, double spacing_m);

// Number of wall + dummy layers behind every wall: wall layers 1-2 join the PPE; 3-4 are dummies
// so that the number density of the last wall layer and the 3.1 l viscous kernel are complete.
inline constexpr int kWallLayers = 2;
inline constexpr int kDummyLayers = 2;

}  // namespace annulus::fluid
