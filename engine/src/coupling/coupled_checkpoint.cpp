// CoupledSolver::save / load: everything a coupling step reads from the steps before it.
#include <stdexcept>

#include "annulus/core/binary_io.hpp"
#include "annulus/coupling/coupled_solver.hpp"

namespace annulus::coupling {
namespace {

// One list of fields for both directions: Archive is core::BinaryWriter (with const data) or
// core::BinaryReader, whose pod/vec/eigen/bytes have the same names.
template <class Archive, class Report>
void transferReport(Archive& a, Report& r) {
  a.pod(r.z_m);
  a.pod(r.particles);
  a.bytes(r.force_N_m.data(), 2 * sizeof(double));
  a.pod(r.torque_Nm_m);
  a.pod(r.axialDrag_N_m);
  a.pod(r.eccentricity);
  a.pod(r.offsetClamped);
  a.pod(r.kineticEnergy_J_m);
  a.pod(r.dissipationRate_W_m);
  a.pod(r.pumpWork_J_m);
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

// PlainStatistics and CouplingStatistics name their fields alike: one copy, either way.
template <class To, class From>
void copyPlainStatistics(To& to, const From& from) {
  to.steps = from.steps;
  to.iterations = from.iterations;
  to.maxIterationsInStep = from.maxIterationsInStep;
  to.maxFinalResidual = from.maxFinalResidual;
  to.unconvergedSteps = from.unconvergedSteps;
  to.stepCuts = from.stepCuts;
  to.minCouplingStep_s = from.minCouplingStep_s;
  to.fluidKinetic_J = from.fluidKinetic_J;
  to.fluidDissipated_J = from.fluidDissipated_J;
  to.fluidPumpWork_J = from.fluidPumpWork_J;
  to.fluidTime_s = from.fluidTime_s;
  to.structureTime_s = from.structureTime_s;
  to.fluidSteps = from.fluidSteps;
  to.ppeFactorReuses = from.ppeFactorReuses;
  to.ppeFactorReuseIterations = from.ppeFactorReuseIterations;
  to.ppeOtherSolves = from.ppeOtherSolves;
  to.ppeFactorReuseTime_s = from.ppeFactorReuseTime_s;
  to.ppeOtherTime_s = from.ppeOtherTime_s;
}

void saveStatistics(core::BinaryWriter& out, const CouplingStatistics& s) {
  PlainStatistics p{};
  copyPlainStatistics(p, s);
  out.pod(p);
  out.vec(s.residualHistory);
  out.vec(s.lastStepResiduals);
}

void loadStatistics(core::BinaryReader& in, CouplingStatistics& s) {
  copyPlainStatistics(s, in.get<PlainStatistics>());
  in.vec(s.residualHistory);
  in.vec(s.lastStepResiduals);
}

// The last step's loads and the whole-string figures reported from them.
template <class Archive, class Load, class Rates, class Number, class Force>
void transferLastLoads(Archive& a, Load& load, Rates& dissipationRates, Number& torque,
                       Number& power, Number& axialForce, Force& force) {
  a.eigen(load);
  a.vec(dissipationRates);
  a.pod(torque);
  a.pod(power);
  a.pod(axialForce);
  a.bytes(force.data(), 2 * sizeof(double));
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
  for (const StripReport& r : reports_) transferReport(out, r);
  saveStatistics(out, stats_);
  transferLastLoads(out, load_, acceptedDissipationRate_W_m_, lastFluidTorque_Nm_,
                    lastFluidPower_W_, lastFluidAxialForce_N_, lastFluidForce_N_);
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
  for (StripReport& r : reports_) transferReport(in, r);
  loadStatistics(in, stats_);
  transferLastLoads(in, load_, acceptedDissipationRate_W_m_, lastFluidTorque_Nm_, lastFluidPower_W_,
                    lastFluidAxialForce_N_, lastFluidForce_N_);
}

}  // namespace annulus::coupling
