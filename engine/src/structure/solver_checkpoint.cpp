// StructureSolver::save / load: the State and the Extras, field by field.
#include <stdexcept>

#include "annulus/core/binary_io.hpp"
#include "annulus/structure/solver.hpp"

namespace annulus::structure {

void StructureSolver::save(core::BinaryWriter& out) const {
  const State& s = s_;
  out.pod(s.t_s);
  out.pod(s.substep_s);
  out.pod(s.successfulSinceHalving);
  out.pod(s.impactHoldUntil_s);
  out.pod(s.haveExplicitHalfVelocity);
  out.eigen(s.q);
  out.eigen(s.v);
  out.eigen(s.a);
  out.pod(s.audit);
  out.pod(s.power);
  const Extras e = extras();
  out.eigen(e.userLoads);
  out.eigen(e.reactions);
  out.eigenVec(e.nodalDamping);
  out.vec(e.contacts);
  out.pod(e.auditOn);
  out.pod(e.stats);
}

void StructureSolver::load(core::BinaryReader& in) {
  State s;
  in.pod(s.t_s);
  in.pod(s.substep_s);
  in.pod(s.successfulSinceHalving);
  in.pod(s.impactHoldUntil_s);
  in.pod(s.haveExplicitHalfVelocity);
  in.eigen(s.q);
  in.eigen(s.v);
  in.eigen(s.a);
  in.pod(s.audit);
  in.pod(s.power);
  if (s.q.size() != model_.dofs() || s.v.size() != model_.dofs() || s.a.size() != model_.dofs())
    throw std::runtime_error("checkpoint data: a structure of another size");
  Extras e;
  in.eigen(e.userLoads);
  in.eigen(e.reactions);
  in.eigenVec(e.nodalDamping);
  in.vec(e.contacts);
  in.pod(e.auditOn);
  in.pod(e.stats);
  try {
    setExtras(e);
  } catch (const std::invalid_argument& x) {
    throw std::runtime_error(std::string("checkpoint data: ") + x.what());
  }
  s_ = std::move(s);  // no updateOutputs(): the saved outputs are the ones the run had
}

}  // namespace annulus::structure
