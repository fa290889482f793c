// Checkpoints of the interface accelerators' histories.
#include "annulus/core/binary_io.hpp"
#include "annulus/coupling/relaxation.hpp"

namespace annulus::coupling {
namespace {

void saveColumns(core::BinaryWriter& out, const std::vector<Eigen::VectorXd>& columns) {
  out.pod<std::uint64_t>(columns.size());
  for (const Eigen::VectorXd& c : columns) out.eigen(c);
}

void loadColumns(core::BinaryReader& in, std::vector<Eigen::VectorXd>& columns) {
  const auto n = in.get<std::uint64_t>();
  if (n > in.left()) throw std::runtime_error("checkpoint data: bad column count");
  columns.resize(static_cast<std::size_t>(n));
  for (Eigen::VectorXd& c : columns) in.eigen(c);
}

}  // namespace

void AitkenRelaxation::save(core::BinaryWriter& out) const {
  out.pod(omega_);
  out.eigen(previousResidual_);
  out.pod(hasPrevious_);
}

void AitkenRelaxation::load(core::BinaryReader& in) {
  in.pod(omega_);
  in.eigen(previousResidual_);
  in.pod(hasPrevious_);
}

void InterfaceQuasiNewton::save(core::BinaryWriter& out) const {
  saveColumns(out, dR_);
  saveColumns(out, dH_);
  out.vec(columnStep_);
  out.pod(step_);
  out.eigen(lastR_);
  out.eigen(lastH_);
  out.pod(hasLast_);
}

void InterfaceQuasiNewton::load(core::BinaryReader& in) {
  loadColumns(in, dR_);
  loadColumns(in, dH_);
  in.vec(columnStep_);
  in.pod(step_);
  in.eigen(lastR_);
  in.eigen(lastH_);
  in.pod(hasLast_);
}

}  // namespace annulus::coupling
