// MpsSolver::save / load: the State field by field, then the pressure solver's caches.
#include <stdexcept>

#include "annulus/core/binary_io.hpp"
#include "annulus/fluid/mps_solver.hpp"
#include "fluid/ppe.hpp"

namespace annulus::fluid {
namespace {

void saveVec3(core::BinaryWriter& out, const Vec3& v) { out.bytes(v.data(), 3 * sizeof(double)); }
void loadVec3(core::BinaryReader& in, Vec3& v) { in.bytes(v.data(), 3 * sizeof(double)); }

void saveParticles(core::BinaryWriter& out, const ParticleSet& p) {
  out.eigenVec(p.position_m);
  out.eigenVec(p.velocity_m_s);
  out.vec(p.pressure_Pa);
  out.vec(p.numberDensity);
  out.vec(p.viscosity_Pa_s);
  out.vec(p.axialVelocity_m_s);
  out.vec(p.kind);
  out.vec(p.wall);
  out.eigenVec(p.wallOffset_m);
  out.vec(p.surfaceElement_m);
}

void loadParticles(core::BinaryReader& in, ParticleSet& p) {
  in.eigenVec(p.position_m);
  in.eigenVec(p.velocity_m_s);
  in.vec(p.pressure_Pa);
  in.vec(p.numberDensity);
  in.vec(p.viscosity_Pa_s);
  in.vec(p.axialVelocity_m_s);
  in.vec(p.kind);
  in.vec(p.wall);
  in.eigenVec(p.wallOffset_m);
  in.vec(p.surfaceElement_m);
}

// The walls' motion (their geometry is the domain's, built again from the scenario).
void saveWallMotion(core::BinaryWriter& out, const std::vector<Wall>& walls) {
  out.pod<std::uint64_t>(walls.size());
  for (const Wall& w : walls) {
    saveVec3(out, w.centre_m);
    saveVec3(out, w.velocity_m_s);
    out.pod(w.omega_rad_s);
    out.pod(w.axialVelocity_m_s);
  }
}

void loadWallMotion(core::BinaryReader& in, std::vector<Wall>& walls) {
  if (in.get<std::uint64_t>() != walls.size())
    throw std::runtime_error("checkpoint data: another wall count");
  for (Wall& w : walls) {
    loadVec3(in, w.centre_m);
    loadVec3(in, w.velocity_m_s);
    in.pod(w.omega_rad_s);
    in.pod(w.axialVelocity_m_s);
  }
}

void saveLoads(core::BinaryWriter& out, const std::vector<WallLoad>& loads) {
  out.pod<std::uint64_t>(loads.size());
  for (const WallLoad& l : loads) {
    saveVec3(out, l.pressureForce_N);
    saveVec3(out, l.viscousForce_N);
    saveVec3(out, l.guardForce_N);
    saveVec3(out, l.torque_Nm);
  }
}

void loadLoads(core::BinaryReader& in, std::vector<WallLoad>& loads) {
  if (in.get<std::uint64_t>() != loads.size())
    throw std::runtime_error("checkpoint data: another wall count");
  for (WallLoad& l : loads) {
    loadVec3(in, l.pressureForce_N);
    loadVec3(in, l.viscousForce_N);
    loadVec3(in, l.guardForce_N);
    loadVec3(in, l.torque_Nm);
  }
}

}  // namespace

void MpsSolver::save(core::BinaryWriter& out) const {
  const State& s = s_;
  saveParticles(out, s.domain.particles);
  saveWallMotion(out, s.domain.walls);
  out.pod(s.time_s);
  out.pod(s.pumpWork_J);
  out.pod(s.axialPressureGradient_Pa_m);
  out.pod(s.densityReferenceStep_s);
  out.pod(s.stableStepCache_s);
  out.eigenVec(s.predicted_m_s);
  out.eigenVec(s.builtAt);
  out.vec(s.surface);
  saveLoads(out, s.loads);
  s.neighbours.save(out);
  ppe_->save(out);
}

void MpsSolver::load(core::BinaryReader& in) {
  State s = s_;
  loadParticles(in, s.domain.particles);
  if (s.domain.particles.size() != s_.domain.particles.size() ||
      s.domain.particles.kind != s_.domain.particles.kind)
    throw std::runtime_error("checkpoint data: a strip of another particle set");
  loadWallMotion(in, s.domain.walls);
  in.pod(s.time_s);
  in.pod(s.pumpWork_J);
  in.pod(s.axialPressureGradient_Pa_m);
  in.pod(s.densityReferenceStep_s);
  in.pod(s.stableStepCache_s);
  in.eigenVec(s.predicted_m_s);
  in.eigenVec(s.builtAt);
  in.vec(s.surface);
  loadLoads(in, s.loads);
  s.neighbours.load(in);
  s_ = std::move(s);
  atSetState_ = true;
  ppe_->load(in);
}

}  // namespace annulus::fluid
