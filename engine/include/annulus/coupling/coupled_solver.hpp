#pragma once
// Two-way FSI: the recursive drill-string solver and K 2.5-D MPS annulus strips on one clock
// (the study's steps 1-8, docs/physics.md sec. 5; docs/design.md "Coupling").
//
// One coupling step of length h, from the saved state of both sides:
//   1. guess the interface load L (last step's, or the converged one);
//   2. structure: setState(saved), external nodal loads L, advance(h);
//   3. strip kinematics from the nodes (StripMap: tributary averages of x, y, their rates, spin);
//   4. fluid: every strip from its saved state, inner wall moved to the new centre with the new
//      velocity and spin, advanced over h (sub-cycled at its own stable step);
//   5. new load H(L) = nodal map of the strips' wall loads;
//   6. |H(L) - L| <= tol |H(L)| ends the step, else an accelerated L and back to 2.
// The structure carries only the fluid that moves with it (the bore's); the annulus's added mass
// is the strips' own. Contact belongs to the structure (docs/physics.md sec. 9): the fluid strip's
// pipe centre is held at least two particle spacings off the wall, so the film under a contact is
// not resolved. Hydrostatics (buoyancy) stay analytic in the structure; the strips carry no
// gravity.
#include <exception>
#include <functional>
#include <memory>
#include <vector>

#include "annulus/coupling/relaxation.hpp"
#include "annulus/coupling/strip_comm.hpp"
#include "annulus/coupling/strip_map.hpp"
#include "annulus/fluid/mps_solver.hpp"
#include "annulus/structure/solver.hpp"

namespace annulus::coupling {

struct CouplingOptions {
  double couplingStep_s = 0.0;  // 0: the structure's nominal step, at most 5e-4 s
  int maxIterations = 10;
  double tolerance = 1e-3;  // relative interface-load residual
  enum class Accelerator { Aitken, QuasiNewton } accelerator = Accelerator::QuasiNewton;
  // IQN-ILS keeps the secant pairs of this many earlier accepted steps (0: only this step's), and
  // fits only those that the QR filter keeps (quasiNewtonFilter, relaxation.hpp). The interface is
  // low-dimensional (K strips x 4 loads), so pairs from earlier steps start a step with a usable
  // Jacobian; unfiltered, pairs older than the last step's sent the first iterate astray (2.98
  // iterations per step on the benchmark with none, 2.80 with one step's, 3.0 and step cuts with
  // four), filtered eight steps' take 2.53 (docs/performance-history.md sec. 4). The first iterate
  // is the last load: an extrapolated one did not converge faster.
  int quasiNewtonReuseSteps = 8;
  double quasiNewtonFilter = 0.1;  // [0, 1); 0: no filter
  // The first update of a step without earlier pairs: L + omega (H(L) - L); 0.5 was the fastest
  // measured (docs/performance-history.md sec. 4).
  double quasiNewtonInitialOmega = 0.5;
  bool exchangeTorque = true;  // viscous torque of the fluid on the spin DOFs
  // Axial viscous drag of the annular return flow (up-hole, -z) on the axial DOFs. Steady laminar
  // flow of the benchmark's 50 L/min drags the 20 m string by 15.6 N in water, 1689 N in the
  // study's most viscous mud (1.08e-1 Pa s): against a feed force of up to 15 kN.
  bool exchangeAxialDrag = true;
  // Coupling step control: a step whose structure solve fails (Newton), whose strips fail, or
  // whose interface iteration ends far from converged (final residual above
  // cutResidualFactor * tolerance) is undone and redone as two half steps, at most maxStepCuts
  // times in a row (h / 2^maxStepCuts). 0: never (the failure ends the run, as before).
  int maxStepCuts = 4;
  // The strips' own energy: their fluid kinetic energy and viscous dissipation (MpsSolver), over
  // the tributary lengths, for the energy balance seen from the fluid side.
  bool fluidEnergyAudit = true;
  double cutResidualFactor = 10.0;
  std::function<bool()> cancelled;  // polled every coupling step (agreed over the ranks)
  // The processes that share the strips (strip_comm.hpp); null: this process steps them all.
  // Every rank must construct and drive its CoupledSolver identically (same scenario, options and
  // calls): each steps the strips it owns, the results are summed, the structure is solved on all.
  std::shared_ptr<StripComm> comm;
};

// What a coupled run is made of, as plain parameters (built from a scenario in one place:
// coupledModelFromScenario, annulus/run/physics_from_scenario.hpp).
struct CoupledModel {
  // The string, carrying only the fluid that moves with it (the bore's) as lateral added mass:
  // the annulus's added mass is the strips' own.
  structure::StructureModel structureModel;
  int strips = 0;  // 2.5-D MPS strips along the string
  fluid::FluidProperties
      fluidProperties;  // density, rheology, the imposed axial flow (along the strips' +z)
  fluid::AnnulusSpec stripSection;  // the strip's cross-section (built concentric)
  double radialClearance_m = 0.0;   // hole radius - pipe outer radius
};

struct StripReport {
  double z_m = 0.0;
  int particles = 0;
  Eigen::Vector2d force_N_m = Eigen::Vector2d::Zero();  // fluid on pipe, per unit length
  double torque_Nm_m = 0.0;                             // fluid on pipe about its axis, per length
  double axialDrag_N_m = 0.0;        // fluid on pipe along +z (downhole), per length
  double eccentricity = 0.0;         // seen by the fluid, / clearance
  bool offsetClamped = false;        // pipe nearer the wall than the fluid resolves
  double kineticEnergy_J_m = 0.0;    // fluid kinetic energy per unit length (fluidEnergyAudit)
  double dissipationRate_W_m = 0.0;  // viscous dissipation rate per unit length (fluidEnergyAudit)
  double pumpWork_J_m =
      0.0;  // cumulative work of the imposed axial flow, per length (fluidEnergyAudit)
};

struct CouplingStatistics {
  long long steps = 0;
  long long iterations = 0;
  int maxIterationsInStep = 0;
  double maxFinalResidual = 0.0;   // over all steps: the worst converged residual
  long long unconvergedSteps = 0;  // steps that hit maxIterations
  long long stepCuts = 0;          // steps undone and redone as two halves (step control)
  double minCouplingStep_s = 0.0;  // the shortest step taken
  // fluidEnergyAudit: the strips' fluid kinetic energy now (they start at rest) and the viscous
  // dissipation over the accepted steps (trapezoidal in time), over their tributary lengths.
  double fluidKinetic_J = 0.0;
  double fluidDissipated_J = 0.0;
  double fluidPumpWork_J = 0.0;           // the imposed axial flow's work on the strips' fluid
  std::vector<double> residualHistory;    // final residual of each step (capped at 100,000)
  std::vector<double> lastStepResiduals;  // every iteration's residual in the last step
  double fluidTime_s = 0.0, structureTime_s = 0.0;
  long long fluidSteps = 0;
  // The strips' pressure solves over all fluid steps (those of every interface iteration): by
  // CG preconditioned with an earlier CHOLMOD factor (MpsOptions::ppeFactorReuseIterations), with
  // their CG iterations, and the others (a fresh factorisation, or CG alone).
  long long ppeFactorReuses = 0;
  long long ppeFactorReuseIterations = 0;
  long long ppeOtherSolves = 0;
  // Wall time of those solves (assembly excluded), summed over the strips (and ranks).
  double ppeFactorReuseTime_s = 0.0, ppeOtherTime_s = 0.0;
};

class CoupledSolver {
 public:
  CoupledSolver(const CoupledModel& model, const structure::SolverOptions& so, CouplingOptions co);

  // Advances by dt in coupling steps of at most the coupling step. Throws
  // std::runtime_error("cancelled") when the cancellation callback says so.
  void advance(double dt_s);
  // Static equilibrium of the structure (lying on the wall), then the strips are rebuilt around
  // the settled pipe positions so that the fluid starts where the structure is.
  bool settleStatic();  // the structure's static settle, then each strip's wall moved to the pipe

  structure::StructureSolver& structure() { return *structure_; }
  const structure::StructureSolver& structure() const { return *structure_; }
  const std::vector<StripReport>& strips() const { return reports_; }
  // A strip's accepted fluid state. Under several ranks only an owned strip's is current; one that
  // this rank does not own stays as it was built (concentric, at rest).
  const fluid::MpsSolver& strip(int k) const { return *fluid_[static_cast<std::size_t>(k)]; }
  bool ownsStrip(int k) const { return comm_->owns(k); }
  const StripComm& comm() const { return *comm_; }
  const StripMap& map() const { return *map_; }
  const CouplingStatistics& statistics() const { return stats_; }
  const CouplingOptions& options() const { return options_; }
  double couplingStep_s() const { return h_; }
  // The strip wall's offset s(e) for a pipe offset e, with its Jacobian ds/de and whether e is
  // past the range the strip follows exactly. A pipe nearer the wall than the fluid resolves
  // (maxFluidOffset = clearance - 2 spacings): s(e) equals e up to half a spacing below the limit
  // and saturates smoothly (tanh) to it, and the strip's load reaches the pipe as J^T F with
  // J = ds/de, so the work the fluid receives and the work its load does on the pipe are the same
  // (virtual work; docs/performance-history.md sec. 4).
  Eigen::Vector2d stripOffset(const Eigen::Vector2d& e, Eigen::Matrix2d* jacobian,
                              bool* limited) const;
  double maxFluidOffset_m() const { return maxFluidOffset_m_; }
  int particles() const;
  // Resisting viscous torque of the fluid on the whole string (> 0 against positive spin), N m.
  double fluidTorque_Nm() const;
  // Lateral fluid force on the whole string, N.
  Eigen::Vector2d fluidForce_N() const;
  // Axial viscous drag of the fluid on the whole string along +z (downhole), N: < 0 for the
  // return flow up the annulus; 0 with exchangeAxialDrag off.
  double fluidAxialForce_N() const { return lastFluidAxialForce_N_; }
  // Rate of work of the fluid on the string, W (negative: the fluid dissipates drive work).
  double fluidPower_W() const;
  // A checkpoint between advances (coupling/coupled_checkpoint.cpp): the structure, this rank's
  // strips with their pressure-solver caches, the accelerator's history, the reports, the
  // statistics and the last loads. load() into a solver built from the same scenario, options
  // and ranks; throws std::runtime_error for data of another run.
  void save(core::BinaryWriter& out) const;
  void load(core::BinaryReader& in);

 private:
  void relocateStrips();
  // After a strip loop: agrees over the ranks whether any strip failed and, if one did, throws on
  // every rank (the local exception itself when there is one rank).
  void agreeOnFailure(std::exception_ptr failure, const char* what);
  bool cancelledEverywhere() const;
  void auditStrips();  // fluidEnergyAudit: the accepted strips' energy into reports_
  void buildStrips();  // from the structure's current positions (offsets clamped)

  // One coupling step (the steps listed at the top of this file), in its stages:
  struct InterfaceResult {
    Eigen::VectorXd load;  // the last iterate H(L)
    double residual = 0.0;
    int iterations = 0;
  };
  void couplingStep(double h, int cuts = 0);
  void cutStep(double h, int cuts);
  void refreshStripNeighbours();  // once per step, on the accepted states
  InterfaceResult iterateInterface(const structure::StructureSolver::Snapshot& start, double h);
  // Structure from `start` under the load L over h, then the strips: H(L).
  Eigen::VectorXd interfaceLoad(const structure::StructureSolver::Snapshot& start,
                                const Eigen::VectorXd& L, double h);
  void acceptStep(const InterfaceResult& result, double h);
  void addFluidEnergy(double h);  // fluidEnergyAudit: the accepted strips' energy into stats_

  // The fluid side of one interface iteration (coupled_solver.cpp), in its stages:
  struct StripKinematics;
  struct StripLoads;
  struct FluidStepCounts;
  // Moves every trial strip's pipe from the step-start positions q0 to q1 (at the constant
  // velocity that gets it there), advances it over h, and returns the nodal load.
  Eigen::VectorXd fluidLoads(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                             const Eigen::VectorXd& q1, const Eigen::VectorXd& v1, double h);
  StripKinematics stripKinematics(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                                  const Eigen::VectorXd& q1, const Eigen::VectorXd& v1) const;
  FluidStepCounts advanceOwnedStrips(const StripKinematics& kin, double h, StripLoads& loads);
  // One strip over h, sub-cycled at its own stable step; its load into loads and reports_.
  FluidStepCounts advanceStrip(int k, const StripKinematics& kin, double h, StripLoads& loads);
  void shareStripLoads(StripLoads& loads, FluidStepCounts& counts);  // sum over the ranks
  void addFluidStatistics(const FluidStepCounts& counts, double fluidTime_s);
  // The strips' loads mapped to the nodes (the exchanged DOFs only), with the whole-string sums.
  Eigen::VectorXd nodalLoad(const StripLoads& loads, const Eigen::VectorXd& v1);

  std::unique_ptr<structure::StructureSolver> structure_;
  // One solver (and workspace) per strip; each interface iteration of a step starts it from the
  // State saved at the step's start (owned strips only), and an accepted step saves its State.
  std::vector<std::unique_ptr<fluid::MpsSolver>> fluid_;
  std::vector<fluid::MpsSolver::State> accepted_;
  bool stripsAtAccepted_ = true;  // the solvers hold accepted_ (false after a trial)
  std::unique_ptr<StripMap> map_;
  CouplingOptions options_;
  std::shared_ptr<StripComm> comm_;  // never null: the serial default when none was given
  std::vector<int> owned_;           // the strips this rank steps, ascending
  AitkenRelaxation aitken_;
  InterfaceQuasiNewton iqn_{0.5, 0};
  std::vector<double>
      acceptedDissipationRate_W_m_;  // per strip, at the end of the last accepted step
  std::vector<StripReport> reports_;
  CouplingStatistics stats_;
  Eigen::VectorXd load_;  // converged external nodal load of the last step
  double h_ = 0.0;
  double clearance_m_ = 0.0, maxFluidOffset_m_ = 0.0;
  fluid::FluidProperties fluidProps_;
  fluid::MpsOptions mpsOptions_;
  fluid::AnnulusSpec annulusSpec_;
  double lastFluidTorque_Nm_ = 0.0, lastFluidPower_W_ = 0.0, lastFluidAxialForce_N_ = 0.0;
  Eigen::Vector2d lastFluidForce_N_ = Eigen::Vector2d::Zero();
};

}  // namespace annulus::coupling
