// CoupledSolver::save / load: everything a coupling step reads from the steps before it.
#include <stdexcept>

#include "annulus/core/binary_io.hpp"
#include "annulus/coupling/coupled_solver.hpp"

namespace annulus::coupling {
namespace {

void saveReport(core::BinaryWriter& out, const StripReport& r) {
  out.pod(r.z_m);
  out.pod(r.particles);
  out.bytes(r.force_N_m.data(), 2 * sizeof(double));
  out.pod(r.torque_Nm_m);
  out.pod(r.axialDrag_N_m);
  out.pod(r.eccentricity);
  out.pod(r.offsetClamped);
  out.pod(r.kineticEnergy_J_m);
  out.pod(r.dissipationRate_W_m);
  out.pod(r.pumpWork_J_m);
}

void loadReport(core::BinaryReader& in, StripReport& r) {
  in.pod(r.z_m);
  in.pod(r.particles);
  in.bytes(r.force_N_m.data(), 2 * sizeof(double));
  in.pod(r.torque_Nm_m);
  in.pod(r.axialDrag_N_m);
  in.pod(r.eccentricity);
  in.pod(r.offsetClamped);
  in.pod(r.kineticEnergy_J_m);
  in.pod(r.dissipationRate_W_m);
  in.pod(r.pumpWork_J_m);
}

// The statistics: their plain part in one piece, then the two histories.
struct PlainStatistics {
  long long steps, iterations;
  int maxIterationsInStep;
  double maxFinalResidual;
  long long unconvergedSteps, stepCuts;
  double minCouplingStep_s, fluidKinetic_J, fluidDissipated_J, fluidPumpWork_J, fluidTime_s,
      structureTime_s;
  long long fluidSteps, ppeFactorReuses, ppeFactorReuseIterations, ppeOtherSolves;
  double ppeFactorReuseTime_s, ppeOtherTime_s;
};

void saveStatistics(core::BinaryWriter& out, const CouplingStatistics& s) {
  out.pod(PlainStatistics{s.steps, s.iterations, s.maxIterationsInStep, s.maxFinalResidual,
                          s.unconvergedSteps, s.stepCuts, s.minCouplingStep_s, s.fluidKinetic_J,
                          s.fluidDissipated_J, s.fluidPumpWork_J, s.fluidTime_s, s.structureTime_s,
                          s.fluidSteps, s.ppeFactorReuses, s.ppeFactorReuseIterations,
                          s.ppeOtherSolves, s.ppeFactorReuseTime_s, s.ppeOtherTime_s});
  out.vec(s.residualHistory);
  out.vec(s.lastStepResiduals);
}

void loadStatistics(core::BinaryReader& in, CouplingStatistics& s) {
  const auto p = in.get<PlainStatistics>();
  s.steps = p.steps;
  s.iterations = p.iterations;
  s.maxIterationsInStep = p.maxIterationsInStep;
  s.maxFinalResidual = p.maxFinalResidual;
  s.unconvergedSteps = p.unconvergedSteps;
  s.stepCuts = p.stepCuts;
  s.minCouplingStep_s = p.minCouplingStep_s;
  s.fluidKinetic_J = p.fluidKinetic_J;
  s.fluidDissipated_J = p.fluidDissipated_J;
  s.fluidPumpWork_J = p.fluidPumpWork_J;
  s.fluidTime_s = p.fluidTime_s;
  s.structureTime_s = p.structureTime_s;
  s.fluidSteps = p.fluidSteps;
  s.ppeFactorReuses = p.ppeFactorReuses;
  s.ppeFactorReuseIterations = p.ppeFactorReuseIterations;
  s.ppeOtherSolves = p.ppeOtherSolves;
  s.ppeFactorReuseTime_s = p.ppeFactorReuseTime_s;
  s.ppeOtherTime_s = p.ppeOtherTime_s;
  in.vec(s.residualHistory);
  in.vec(s.lastStepResiduals);
}

}  // namespace

void CoupledSolver::save(core::BinaryWriter& out) const {
  if (!stripsAtAccepted_)
    throw std::logic_error("CoupledSolver::save: in the middle of a coupling step");
  structure_->save(out);
  out.pod<std::uint64_t>(owned_.size());
  for (const int k : owned_) {
    out.pod(k);
    fluid_[static_cast<std::size_t>(k)]->save(out);
  }
  aitken_.save(out);
  iqn_.save(out);
  out.pod<std::uint64_t>(reports_.size());
  for (const StripReport& r : reports_) saveReport(out, r);
  saveStatistics(out, stats_);
  out.eigen(load_);
  out.vec(acceptedDissipationRate_W_m_);
  out.pod(lastFluidTorque_Nm_);
  out.pod(lastFluidPower_W_);
  out.pod(lastFluidAxialForce_N_);
  out.bytes(lastFluidForce_N_.data(), 2 * sizeof(double));
}

void CoupledSolver::load(core::BinaryReader& in) {
  structure_->load(in);
  if (in.get<std::uint64_t>() != owned_.size())
    throw std::runtime_error("checkpoint data: another strip share");
  accepted_.resize(fluid_.size());
  for (const int k : owned_) {
    if (in.get<int>() != k) throw std::runtime_error("checkpoint data: another strip share");
    const std::size_t j = static_cast<std::size_t>(k);
    fluid_[j]->load(in);
    accepted_[j] = fluid_[j]->state();
  }
  stripsAtAccepted_ = true;
  aitken_.load(in);
  iqn_.load(in);
  if (in.get<std::uint64_t>() != reports_.size())
    throw std::runtime_error("checkpoint data: another strip count");
  for (StripReport& r : reports_) loadReport(in, r);
  loadStatistics(in, stats_);
  in.eigen(load_);
  in.vec(acceptedDissipationRate_W_m_);
  in.pod(lastFluidTorque_Nm_);
  in.pod(lastFluidPower_W_);
  in.pod(lastFluidAxialForce_N_);
  in.bytes(lastFluidForce_N_.data(), 2 * sizeof(double));
}

}  // namespace annulus::coupling
