#pragma once
// Time integration of the drill-string chain: the public API the coupled solver drives.
//
//   StructureSolver s(structureModelFromScenario(scn, derive(scn)), options);
//   s.settleStatic();                      // optional: start from static equilibrium on the wall
//   loop: s.setExternalNodalLoads(f);      // fluid forces/torques, NODAL (N, N m), 6 per node
//         s.advance(dt);                   // one coupling step (internal substeps if needed)
//         s.positions(), s.velocities(), s.spinRate_rad_s(i), s.contacts(), s.frictionTorque_Nm()
//
// Implicit path: generalised-alpha (Chung & Hulbert 1993, rho_inf) with Newton iterations on the
// block-tridiagonal tangent, solved recursively (block Thomas, O(N)) or by sparse LU (UMFPACK)
// on the same matrix. Step control: a step whose Newton iteration fails (typically an impact)
// is halved and retried; the substep grows back after successful steps.
// Explicit path: central difference (leapfrog) with the HRZ lumped mass, the baseline of the
// benchmark (the paper's comparison is against an explicit code).
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <memory>
#include <vector>

#include "annulus/scenario/choices.hpp"
#include "annulus/structure/assembly.hpp"
#include "annulus/structure/contact.hpp"
#include "annulus/structure/model.hpp"
#include "annulus/structure/sparse_solver.hpp"

namespace annulus::core {
class BinaryWriter;
class BinaryReader;
}  // namespace annulus::core

namespace annulus::structure {

struct SolverOptions {
  Integrator integrator = Integrator::GeneralizedAlpha;
  LinearSolverPath linearSolver = LinearSolverPath::Recursive;
  double rhoInfinity = 0.8;
  int maxNewtonIterations = 20;
  double newtonTolerance = 1e-10;  // on the increment, relative to (1 mm + |q|) for lengths
  int maxStepHalvings = 12;
  // A step in which a node hits the wall is redone with at most (Hertz contact duration / this)
  // as step; 0 disables the impact control.
  int impactStepsPerContact = 8;
};

// Generalised-alpha parameters from the spectral radius at infinity (Chung & Hulbert 1993):
// alpha_m = (2 rho - 1) / (rho + 1), alpha_f = rho / (rho + 1), gamma = 1/2 - alpha_m + alpha_f,
// beta = (1 - alpha_m + alpha_f)^2 / 4. The solver and the coupler read them from here.
struct GeneralizedAlpha {
  double am = 0, af = 0, gamma = 0, beta = 0;
  static GeneralizedAlpha fromRhoInfinity(double r) {
    GeneralizedAlpha g;
    g.am = (2 * r - 1) / (r + 1);
    g.af = r / (r + 1);
    g.gamma = 0.5 - g.am + g.af;
    g.beta = 0.25 * (1 - g.am + g.af) * (1 - g.am + g.af);
    return g;
  }
};

struct StepStatistics {
  long long steps = 0;             // accepted (sub)steps
  long long newtonIterations = 0;  // total
  long long rejectedSteps = 0;     // halvings
  long long factorizations = 0;
  long long impactRejections = 0;  // steps redone shorter because a node hit the wall    // tangent
                                   // factorisations (modified Newton reuses them)
  int maxNewtonIterations = 0;     // in one step
  double minSubstep_s = 0;
};

// Work done on the string by each force since resetEnergyAudit() (J; negative: dissipated), and
// the stored energies then and now. Powers are evaluated at the end of every accepted substep and
// integrated by the trapezoidal rule; the balance residual
//   (kinetic + strain)_now - (kinetic + strain)_reset - sum of works
// is what the time integration (generalised-alpha's numerical damping) and the quadrature leave.
struct EnergyAudit {
  double drive_J = 0;          // top drive (the spin constraint's reaction, or a prescribed torque)
  double gravity_J = 0;        // weight, buoyancy and the top axial force
  double externalLoads_J = 0;  // setExternalNodalLoads (the fluid's loads in a coupled run)
  double wallFriction_J = 0;   // Coulomb friction at the wall contacts (<= 0)
  double wallNormal_J = 0;     // Hertz normal force: elastic plus its damping
  double damping_J = 0;        // lateral damping
  double bit_J = 0, seal_J = 0;  // bit-rock and top-seal torques (<= 0)
  double kineticStart_J = 0, strainStart_J = 0, kinetic_J = 0, strain_J = 0;
  double duration_s = 0;
  double works_J() const {
    return drive_J + gravity_J + externalLoads_J + wallFriction_J + wallNormal_J + damping_J +
           bit_J + seal_J;
  }
  double residual_J() const {
    return (kinetic_J + strain_J) - (kineticStart_J + strainStart_J) - works_J();
  }
};

class StructureSolver {
 public:
  StructureSolver(StructureModel model, SolverOptions options);

  const StructureModel& model() const { return model_; }
  const SolverOptions& options() const { return options_; }
  const GeneralizedAlpha& alpha() const { return alpha_; }

  // External generalised nodal loads (size 6 nodes: Fx, Fy, Fz N; moments on the slopes N m;
  // torque about z N m), held constant over the next advance() (zero-order hold).
  void setExternalNodalLoads(const Eigen::VectorXd& loads);
  // Extra lateral damping per node (2x2, N s/m, on the node's x-y velocity; symmetric positive
  // semi-definite), treated implicitly like the structure's own damping (its work is counted in
  // EnergyAudit::damping_J), e.g. a squeeze film's. Empty: none.
  void setNodalLateralDamping(std::vector<Eigen::Matrix2d> damping);
  // Advances the state by dt (one or more substeps). Throws std::runtime_error if a step cannot
  // converge even at the smallest substep.
  void advance(double dt_s);
  // Newton on the static equilibrium (no inertia, no rate terms) from the string lying on the low
  // side; returns false (state unchanged) if it does not converge.
  bool settleStatic();
  // Sets the state directly (time, positions, velocities); accelerations are recomputed.
  void setState(double t_s, const Eigen::VectorXd& q, const Eigen::VectorXd& v);
  struct Power {  // W, at one state: the rates of the EnergyAudit works
    double drive = 0, gravity = 0, external = 0, friction = 0, normal = 0, damping = 0, bit = 0,
           seal = 0;
  };
  // Everything advance() changes and reads back (the Model/Data split: the model and the options
  // are constant, the workspaces are rebuilt before use): restore(snapshot()) rewinds the solver
  // exactly, step control included, so that a partitioned coupling can repeat a step from the
  // same start (coupling iterations). The loads set from outside and the step statistics are not
  // part of it (the caller sets the former again; the latter count all the work done).
  struct State {
    double t_s = 0, substep_s = 0;
    int successfulSinceHalving = 0;
    double impactHoldUntil_s = -1e300;      // the impact control holds the short step until then
    bool haveExplicitHalfVelocity = false;  // explicit path: v holds v_{n-1/2}
    Eigen::VectorXd q, v, a;
    EnergyAudit audit;
    Power power;  // at the current state (the audit's trapezoid start)
  };
  using Snapshot = State;
  const State& snapshot() const { return s_; }
  void restore(const State& s);
  // What a checkpoint needs besides the State to continue bit for bit: the loads and the
  // lateral damping last set, the statistics and the outputs of the last step.
  struct Extras {
    Eigen::VectorXd userLoads, reactions;
    std::vector<Eigen::Matrix2d> nodalDamping;
    std::vector<NodeContact> contacts;
    bool auditOn = false;
    StepStatistics stats;
  };
  Extras extras() const;
  void setExtras(const Extras& e);
  // A checkpoint: State and Extras (structure/solver_checkpoint.cpp). load() throws
  // std::runtime_error for data of another model (size).
  void save(core::BinaryWriter& out) const;
  void load(core::BinaryReader& in);

  double time_s() const { return s_.t_s; }
  const Eigen::VectorXd& positions() const { return s_.q; }
  const Eigen::VectorXd& velocities() const { return s_.v; }
  const Eigen::VectorXd& accelerations() const { return s_.a; }
  Eigen::Vector3d nodePosition_m(int node) const;
  double spinRate_rad_s(int node) const { return s_.v(6 * node + kPhi); }
  const std::vector<NodeContact>& contacts() const { return contacts_; }
  double frictionTorque_Nm() const;  // resisting wall-friction torque, sum over nodes (> 0)
  double totalContactForce_N() const;
  double bitTorque_Nm() const;    // resisting bit-rock torque (> 0 when spinning forward)
  double driveTorque_Nm() const;  // top-drive torque (the spin constraint's multiplier)
  // Multiplier (reaction) of each constrained DOF, in the order of constrainedDofs(model()).
  const Eigen::VectorXd& constraintReactions() const { return reactions_; }
  const std::vector<int>& constrainedDofIndices() const { return fixed_; }
  double kineticEnergy_J() const;
  double strainEnergy_J() const;
  // Energy audit (see EnergyAudit; off until first reset, it costs a force evaluation per
  // substep): zero the works and take the stored energies as the start.
  void resetEnergyAudit();
  bool energyAuditOn() const { return auditOn_; }
  EnergyAudit energyAudit() const;
  const StepStatistics& statistics() const { return stats_; }
  // Largest stable explicit step (central difference) at the current contact state.
  double stableExplicitTimeStep_s() const;
  // Nominal substep the scenario default uses when simulation.time_step_s is 0.
  double defaultTimeStep_s() const;

  // The effective tangent S = (1-am)/(b h^2) M + (1-af)(K_T + g/(b h) C_T) of the current
  // state and step h, with constrained rows/columns eliminated (exposed for the recursive vs
  // sparse cross-check and for the benchmark).
  BlockTridiagonal effectiveTangent(double h_s) const;

 private:
  struct NodalTangent {
    Matrix6 dq, dv;
  };
  // Generalised internal force F(q, v) (elastic, geometric, damping, contact, friction, gyro,
  // bit and seal torques); optional tangent blocks dF/dq, dF/dv (block-diagonal nodal parts).
  Eigen::VectorXd internalForce(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                std::vector<NodalTangent>* tangents) const;
  void buildTangent(const std::vector<NodalTangent>& tangents, double h, BlockTridiagonal& s) const;
  Vector6 nodalForce(int node, const Vector6& q, const Vector6& v) const;
  Eigen::VectorXd externalForce(double t_s) const;
  void prescribe(double t_s, Eigen::VectorXd& q) const;
  double prescribedAcceleration(int dof, double t_s) const;
  void computeInitialAcceleration();
  void updateOutputs();
  Power powerAtState() const;       // at the current state
  void accumulateEnergy(double h);  // after an accepted step of length h
  bool tryGeneralizedAlpha(double h);
  double impactStepLimit_s(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0) const;
  void stepExplicit(double h);
  Eigen::VectorXd solveLinear(const BlockTridiagonal& a, const Eigen::VectorXd& b);
  void factorTangent(const BlockTridiagonal& a);
  Eigen::VectorXd solveFactored(const Eigen::VectorXd& b) const;

  StructureModel model_;
  SolverOptions options_;
  GeneralizedAlpha alpha_;
  std::vector<int> fixed_;
  std::vector<char> isFixed_;
  BlockTridiagonal massBlocks_, stiffnessBlocks_;  // consistent M; K + Kg (linear part)
  Eigen::VectorXd lumpedMass_, lateralDamping_, nodalPolarInertia_;
  Eigen::VectorXd gravity_, userLoads_;
  std::vector<Eigen::Matrix2d> nodalDamping_;
  State s_;
  Eigen::VectorXd reactions_;
  std::vector<NodeContact> contacts_;
  bool auditOn_ = false;
  StepStatistics stats_;
  std::shared_ptr<SparseLuSolver> sparse_;  // kept for symbolic reuse
  BlockThomasSolver thomas_;
  BlockTridiagonal tangentBlocks_;
  std::vector<NodalTangent> tangentBuffer_;
};

}  // namespace annulus::structure
