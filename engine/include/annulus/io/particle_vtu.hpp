#pragma once
// A particle snapshot for ParaView: the writer of the MPS fluid's output, kept apart from the
// solver (the solver computes; run/ and the fluid cases decide when to write).
#include <string>

#include "annulus/fluid/particles.hpp"

namespace annulus::io {

// Points with pressure, velocity, number density (relative to the reference n0), viscosity,
// particle kind and the axial velocity. Throws std::runtime_error when the file cannot be written.
void writeParticlesVtu(const std::string& path, const fluid::ParticleSet& particles,
                       double referenceNumberDensity);

}  // namespace annulus::io
