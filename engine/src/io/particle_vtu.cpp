#include "annulus/io/particle_vtu.hpp"

#include <array>
#include <vector>

#include "annulus/io/vtu.hpp"

namespace annulus::io {

void writeParticlesVtu(const std::string& path, const fluid::ParticleSet& ps,
                       double referenceNumberDensity) {
  const std::size_t n = ps.size();
  std::vector<std::array<double, 3>> points(n);
  VtuField pressure{"pressure_Pa", 1, {}}, velocity{"velocity_m_s", 3, {}},
      density{"numberDensity", 1, {}}, viscosity{"viscosity_Pa_s", 1, {}}, kind{"kind", 1, {}},
      axial{"axialVelocity_m_s", 1, {}};
  for (std::size_t i = 0; i < n; ++i) {
    points[i] = {ps.position_m[i].x(), ps.position_m[i].y(), ps.position_m[i].z()};
    pressure.values.push_back(ps.pressure_Pa[i]);
    for (int a = 0; a < 3; ++a) velocity.values.push_back(ps.velocity_m_s[i][a]);
    density.values.push_back(ps.numberDensity[i] / referenceNumberDensity);
    viscosity.values.push_back(ps.viscosity_Pa_s[i]);
    kind.values.push_back(static_cast<double>(ps.kind[i]));
    axial.values.push_back(ps.axialVelocity_m_s[i]);
  }
  writeVtuPoints(path, points, {pressure, velocity, density, viscosity, kind, axial});
}

}  // namespace annulus::io
