#pragma once
// Moving Particle Semi-implicit solver, 2-D / 2.5-D / 3-D (Koshizuka & Oka 1996; docs/physics.md
// sec. 4). One step, in order: viscous + body-force prediction, move, collision and clearance
// guards, number density, pressure Poisson equation, pressure gradient, correction, shifting.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annulus/fluid/neighbours.hpp"
#include "annulus/fluid/particles.hpp"
#include "annulus/fluid/rheology.hpp"

namespace annulus::fluid {

enum class PpeSolverKind { Auto, Cholmod, ConjugateGradient };
// CHOLMOD's factor (engine/src/fluid/ppe.hpp, PressureSolver::Factorisation): Auto is
// supernodal when CHOLMOD finds the factor dense enough (a higher bar when a serial BLAS has to
// be shared between threads), else simplicial.
enum class PpeFactorisation { Auto, Simplicial, Supernodal };

// Every stabilising improvement is a switch; the defaults are what the verification cases use.
struct MpsOptions {
  double smallRadiusFactor = 2.1;  // re / l for number density, gradient and PPE
  double largeRadiusFactor = 3.1;  // re / l for the viscous Laplacian
  // Corrected gradient (Khayyer & Gotoh 2011): the inverse moment matrix makes the gradient
  // exact for linear fields on disordered particles and next to walls.
  bool correctedGradient = true;
  // P_i' = min over neighbours in the gradient (Koshizuka & Oka): only repulsive pair forces.
  bool minPressureGradient = true;
  // Mixed source (Tanaka & Masunaga 2010): velocity divergence plus gamma times the density error;
  // the pure density source of the original method is the main origin of pressure noise.
  bool mixedSource = true;
  double mixedSourceGamma = 0.01;
  // In the divergence of the mixed source, a fluid-wall pair sees only the wall-normal part of
  // the relative velocity: the tangential velocity of a spinning wall carries no flux through it.
  bool wallNormalFlux = true;
  // Divergence of the mixed source through the inverse moment matrix (as the corrected gradient):
  // exact for linear velocity fields, so a shear flow on a sliding lattice gives no false source.
  bool correctedDivergence = true;
  // Fluid enclosed by circular walls (annulus, bore): the in-plane momentum of an incompressible
  // fluid is fixed by the walls' translation; the part the PPE misses is added as a uniform
  // pressure gradient (loads included). Damps a whole-ring sloshing mode at fast spin, but off:
  // the load it adds also carries the momentum error of the non-conservative pressure gradient
  // (x pi R2^2 / A_fluid on the pipe), and the coupled wet ring-down came out 17% low with it.
  bool kinematicMomentum = false;
  // Particle shifting (Lind et al. 2012 type, on the MPS kernel): removes clustering and voids
  // that grow along streamlines; shift = -A l U dt grad(C), capped at maxShiftFactor l.
  bool particleShifting = true;
  double shiftingCoefficient = 2.0;
  double maxShiftFactor = 0.1;
  // Collision guard (Koshizuka et al. 1998): pairs closer than collisionDistanceFactor l that
  // approach each other exchange momentum with restitution collisionRestitution.
  bool collisionGuard = true;
  double collisionDistanceFactor = 0.5;
  double collisionRestitution = 0.2;
  // Clearance guard: a fluid particle never comes closer than wallClearanceFactor l to a wall
  // surface (a moving pipe must push fluid out, not let it into the steel).
  bool wallClearanceGuard = true;
  double wallClearanceFactor = 0.3;
  // No-slip by mirror extrapolation (Morris et al. 1997): the wall particle's velocity seen by a
  // fluid particle is extrapolated linearly through the wall surface; caps the ratio for stability.
  bool noSlipMirror = true;
  double mirrorRatioMax = 3.0;
  // Free surface (dam break, tank only): n* < surfaceThreshold n0 gives a Dirichlet P = 0 particle.
  double surfaceThreshold = 0.97;
  double surfaceCountRatio = 0.85;  // and fewer neighbours than this share of the lattice's; 0: off
  bool clampNegativePressure = false;  // free-surface cases only, never in the closed annulus
  PpeSolverKind ppeSolver = PpeSolverKind::Auto;  // Auto: CHOLMOD in 2-D, PCG in 3-D
  // CHOLMOD: analyses in a row that reuse the last AMD order while the unknowns are the same
  // particles (PressureSolver::setOrderingReuse; 0: AMD at every new pattern). The AMD ordering
  // is a measurable share of a two-way run (docs/performance-history.md).
  int ppeOrderingReuse = 20;
  PpeFactorisation ppeFactorisation = PpeFactorisation::Auto;
  // CHOLMOD: while the unknowns are the same particles, conjugate gradients preconditioned with
  // the last factor, to ppeFactorReuseTolerance (relative residual); a system that takes more than
  // ppeFactorReuseIterations is factorised, and so is the one after a solve that took more than
  // ppeFactorRefreshIterations (PressureSolver::setFactorReuse; 0: factorise every step). A
  // factorisation costs as much as ~25 of the reused factor's iterations, and the iterations grow
  // by about one a step; the defaults are the fastest of the settings measured
  // (docs/performance-history.md sec. 3, "Pressure solve").
  int ppeFactorReuseIterations = 16;
  int ppeFactorRefreshIterations = 8;
  double ppeFactorReuseTolerance = 1.0e-10;
  double cgTolerance = 1.0e-8;
  int cgMaxIterations = 2000;
  // A step that repeats a sub-step from the same start state (a later interface iteration of a
  // coupling step, after setState()) starts its iterative pressure solve from that sub-step's last
  // solution instead of the last step's pressure: 5.90 against 6.56 iterations per reused-factor
  // solve on the benchmark (docs/performance-history.md sec. 3). The answer is the same to the
  // solve's tolerance, not bit for bit; false: every solve starts from the last pressure.
  bool pressureGuessFromLastIteration = true;
  double courantNumber = 0.2;
  double viscousSafety = 0.25;  // dt <= viscousSafety * lambda / (2 d nu_max)
  double maxTimeStep_s = 1.0e-3;
  bool axialField = false;           // 2.5-D: carry the out-of-plane velocity as a field
  double neighbourSkinFactor = 0.6;  // Verlet skin / l of the neighbour list
};

struct FluidProperties {
  double density_kg_m3 = 1000.0;
  Rheology rheology;
  Vec3 gravity_m_s2 = Vec3::Zero();
  Vec3 bodyAcceleration_m_s2 = Vec3::Zero();  // e.g. a pressure gradient -dp/dx / rho
  // Imposed axial flow rate (2.5-D: through the cross-section; 3-D: along z). A uniform axial
  // acceleration is solved for every step so that the flow rate after the step equals the target.
  std::optional<double> axialFlowRate_m3_s;
};

struct StepReport {
  double timeStep_s = 0.0;
  int ppeUnknowns = 0;
  int ppeIterations = 0;  // 1 for the direct solve
  double ppeRelativeResidual = 0.0;
  bool ppeSymbolicReused = false;  // CHOLMOD: same sparsity pattern, analysis skipped
  bool ppeOrderingReused = false;  // CHOLMOD: new pattern, analysed with the last AMD order
  bool ppeFactorReused = false;    // CHOLMOD: CG preconditioned with an earlier factor
  double ppeTime_s = 0.0;
  double stepTime_s = 0.0;
  double maxSpeed_m_s = 0.0;
  int surfaceParticles = 0;
  int neighbourBuilds = 0;  // 0 when the Verlet list was reused
};

// Load of the fluid on a wall during the last step: per unit length in 2-D (N/m, N m/m),
// total in 3-D (N, N m). Torque about the wall centre.
struct WallLoad {
  Vec3 pressureForce_N = Vec3::Zero();
  Vec3 viscousForce_N = Vec3::Zero();
  // Reaction to the momentum the collision and wall-clearance guards give fluid particles at
  // this wall (-m dv / dt): without it a wall that runs into its fluid would push the fluid
  // without feeling it, and the fluid's energy would come from nowhere.
  Vec3 guardForce_N = Vec3::Zero();
  Vec3 torque_Nm = Vec3::Zero();
  Vec3 force_N() const { return pressureForce_N + viscousForce_N + guardForce_N; }
};

class PressureSolver;
struct PressureSystem;

class MpsSolver {
 public:
  MpsSolver(Domain domain, FluidProperties fluid, MpsOptions options);
  ~MpsSolver();
  MpsSolver(MpsSolver&&) noexcept;
  MpsSolver& operator=(MpsSolver&&) noexcept;
  // One solver, one workspace: a coupled solver that repeats a step copies the State (below).
  MpsSolver(const MpsSolver&) = delete;
  MpsSolver& operator=(const MpsSolver&) = delete;

  // Everything a step changes and later reads (the Model/Data split: the fluid, the options and
  // the lattice constants are fixed at construction; the per-step buffers and the pressure
  // solver's factor cache are workspace). setState(state()) leaves the next step's result as it
  // was; the coupled solver restarts each interface iteration of a step from the State it saved.
  struct State {
    Domain domain;  // particles and walls, with the walls' motion
    double time_s = 0.0;
    double pumpWork_J = 0.0;
    double axialPressureGradient_Pa_m = 0.0;
    double densityReferenceStep_s = 0.0;      // stable step at the start of the step (density term)
    mutable double stableStepCache_s = -1.0;  // stableTimeStep_s() of this state; < 0: stale
    std::vector<Vec3> predicted_m_s;          // u*
    std::vector<Vec3> builtAt;                // positions at the last neighbour build
    std::vector<char> surface;
    std::vector<WallLoad> loads;
    NeighbourList neighbours;  // the Verlet list built at builtAt
  };
  const State& state() const { return s_; }
  // Throws std::invalid_argument for a state of another domain (particle or wall count).
  void setState(const State& state);
  // A checkpoint of the State and of the pressure solver's reuse caches (ordering, pattern,
  // factor): a resumed run must take the same factor-reuse decisions as the uninterrupted one.
  // load() throws std::runtime_error for data of another domain.
  void save(core::BinaryWriter& out) const;
  void load(core::BinaryReader& in);

  StepReport step(double dt_s);
  // How many steps scanned their start state's geometry (GeometryScan below) rather than reading
  // back an earlier scan of the same state: for tests and profiles.
  long long geometryScans() const { return geometryScans_; }
  // Rebuilds the Verlet neighbour list if some particle has moved too far since it was built
  // (step does this itself first): the coupled solver calls it on the state that every interface
  // iteration of a step starts from, so the iterations' copies inherit the list instead of each
  // building it again. Returns whether it rebuilt.
  bool refreshNeighbours();
  // The state now is one that later interface iterations restart from with setState() (as after
  // setState() or load() itself): the next step keeps its geometry scan for them, and a repeat of
  // its sub-steps may start their pressure solves from this run's solutions. The coupled solver
  // calls it at the start of every coupling step, whose first iteration runs on without a
  // setState(); so a run resumed from a checkpoint (load()) goes on as the uninterrupted one.
  void markIterationStart() { atSetState_ = true; }
  // Packs the fluid particles before a run (shifting only, no physics): removes the voids left
  // where a lattice was cut by a curved or offset wall.
  void relaxParticles(int iterations);
  // Largest stable step for the current state: Courant, viscous diffusion and gravity limits.
  double stableTimeStep_s() const;

  void setWallMotion(int wall, const Vec3& centre_m, const Vec3& velocity_m_s, double omega_rad_s,
                     double axialVelocity_m_s = 0.0);
  const Wall& wall(int index) const { return s_.domain.walls.at(static_cast<std::size_t>(index)); }
  int wallIndex(const std::string& name) const { return s_.domain.wallIndex(name); }
  const WallLoad& wallLoad(int index) const { return s_.loads.at(static_cast<std::size_t>(index)); }

  const ParticleSet& particles() const { return s_.domain.particles; }
  const Domain& domain() const { return s_.domain; }
  const MpsOptions& options() const { return options_; }
  const FluidProperties& fluid() const { return fluid_; }
  double time_s() const { return s_.time_s; }
  double referenceNumberDensity() const { return n0Small_; }
  double laplacianLambda_m2() const { return lambdaLarge_m2_; }
  // Axial pressure gradient -dp/dz that drives the imposed flow rate (Pa/m), last step.
  double axialPressureGradient_Pa_m() const { return s_.axialPressureGradient_Pa_m; }
  double axialFlowRate_m3_s() const;
  double meanFluidViscosity_Pa_s() const;
  bool isSurface(std::size_t i) const { return s_.surface[i] != 0; }
  // Energy of the fluid particles, per unit length in 2-D (J/m), total in 3-D (J): kinetic
  // 1/2 m (|u|^2 + w^2) (w the axial field of a 2.5-D strip), and the viscous dissipation rate
  // sum mu gamma_dot^2 V (W/m or W), gamma_dot^2 = 2 D:D + |grad w|^2 from the particle velocity
  // gradient (mirror ghost velocities at the walls), at the current positions.
  double kineticEnergy_J() const;
  // Work done on the fluid by the imposed axial flow rate (the pump's pressure gradient) since the
  // start, in J (per unit length in 2-D): what pays for the axial flow's dissipation.
  double pumpWork_J() const { return s_.pumpWork_J; }
  double viscousDissipationRate_W() const;

 private:
  void updateWallParticles();
  void computeViscosity();
  double shearRate_1_s(int i) const;  // from the Verlet list, small radius
  void predictVelocity(double dt_s);
  void imposeAxialFlowRate(double dt_s);
  void applyGuards(double dt_s);
  void buildSmallPairs();
  void computeNumberDensity();
  // The pressure stage: unknowns numbered (returns the closed domain's reference particle, or
  // -1), source and matrix assembled from the small-radius pairs, solved by ppe_, scattered back.
  void solvePressure(double dt_s, StepReport& report);
  int numberPressureUnknowns(PressureSystem& sys) const;
  void assemblePressureSource(double dt_s, PressureSystem& sys, int pinned) const;
  void assemblePressureMatrix(PressureSystem& sys) const;
  void scatterPressure(const PressureSystem& sys);
  template <int D>
  double velocityDivergence(int i, bool normalWallFlux, bool corrected) const;
  void correctVelocity(double dt_s);
  void shiftParticles(double dt_s);
  void enforceKinematicMomentum(double dt_s);
  void accumulatePressureLoads();
  struct Pair;
  // Pass 1 of a scan of row i of the Verlet list at the current positions: writes the candidates
  // within cut2 (a squared distance) to out[0 ..) in row order, as Pairs whose w holds the
  // squared distance, and returns their count; out has room for the whole row.
  std::size_t gatherWithin(int i, double cut2, Pair* out) const;
  // cachedGeometry: from cacheWallGeometry (the viscous step), else computed here.
  Vec3 ghostVelocity(std::size_t i, std::size_t j, double& ratio,
                     bool cachedGeometry = false) const;

  FluidProperties fluid_;
  MpsOptions options_;
  PeriodicBox box_;
  double reSmall_m_ = 0.0, reLarge_m_ = 0.0;
  double n0Small_ = 0.0, n0Large_ = 0.0, lambdaSmall_m2_ = 0.0, lambdaLarge_m2_ = 0.0;
  double particleMass_kg_ = 0.0;
  int neighbourCount0_ = 0;  // rho l^d (per unit length in 2-D)
  State s_;
  // Workspace from here on: rebuilt every step before it is read.
  // The pairs within the small radius at the positions of the pressure stage (after the
  // prediction and the guards), with their displacement and weight: number density, PPE source
  // and matrix, and the pressure gradient read these instead of rescanning the Verlet list, of
  // which they are about a third.
  struct Pair {
    Vec3 r_m;      // x_j - x_i (minimum image)
    double w = 0;  // mpsWeight(|r|, re_small)
    int j = 0;
    // w / |r|^2 where w > 0, else 0: the gradient and divergence weight, once per pair
    // (buildSmallPairs) for the loops that read it (velocityDivergence, correctVelocity).
    double f = 0;
  };
  std::vector<int> pairOffsets_;
  std::vector<Pair> pairs_;
  std::vector<CacheLinePadded<std::vector<Pair>>> pairBlocks_;  // per-thread rows while building
  NeighbourWorkspace neighbourWork_;                            // the Verlet list's build arrays
  // A term of a wall's load from one fluid particle: gather records them per chunk of particles
  // (detail::kParticleChunk), and sumInto adds them up in particle order, so the loads are the
  // same sums bit for bit on any number of threads.
  struct LoadTerm {
    enum Kind { Viscous, Guard, Pressure };
    int wall = 0;
    Kind kind = Viscous;
    Vec3 force_N = Vec3::Zero();
    Vec3 torque_Nm = Vec3::Zero();
  };
  class LoadTerms {
   public:
    // body(i, terms) for every particle i, the chunks in parallel, each with its own terms.
    template <class Body>
    void gather(int particles, Body&& body);
    void sumInto(std::vector<WallLoad>& loads) const;  // in particle order

   private:
    std::vector<CacheLinePadded<std::vector<LoadTerm>>> chunks_;
    int count_ = 0;
  };
  LoadTerms loadTerms_;
  std::vector<double> axialIncrement_m_s_;  // the viscous step of the axial field
  // What the viscous step scans from a state (positions, wall centres and Verlet list): the wall
  // geometry it and the later phases read for every fluid-wall pair, once per particle
  // (cacheWallGeometry): each wall particle's depth behind its wall and that wall's fluid normal
  // there; each fluid particle's signed distance to, and fluid normal of, every wall
  // (walls.size() entries per particle); and the pairs within re_large with their weights, per
  // fluid particle in its Verlet row's slots (viscousKept[i] of them from offsets()[i]). Keyed by
  // everything it reads (keyList, keyPositions_m, keyCentres_m).
  struct GeometryScan {
    std::vector<double> wallDepth_m, fluidWallDistance_m;
    std::vector<Vec3> wallNormal, fluidWallNormal;
    std::vector<int> viscousJ, viscousKept;
    std::vector<double> viscousW;
    std::vector<Vec3> keyPositions_m, keyCentres_m;
    std::uint64_t keyList = 0;  // NeighbourList::serial() of the list it came from; 0: none
  };
  // Two slots: [kStartScan] holds the scan of the first step after setState(), load() or
  // markIterationStart(), [kStepScan] the scan of any later step. Every interface iteration of a
  // coupling step restarts from the same saved state, so the iterations after the first read the
  // start state's scan back instead of scanning again, while the scans of the sub-steps in
  // between use the other slot; the same numbers, bit for bit.
  static constexpr int kStartScan = 0, kStepScan = 1;
  GeometryScan scans_[2];
  int activeScan_ = kStepScan;  // the slot this step reads
  bool atSetState_ =
      true;  // no step since construction, setState(), load() or markIterationStart()
  long long geometryScans_ = 0;
  // The pressure solution of each sub-step since the last start (atSetState_; per particle,
  // relative to the reference particle): the guess for the same sub-step when a later interface
  // iteration repeats it from the same start state (startRepeated_).
  std::vector<std::vector<double>> iterationPressure_Pa_;  // at most kRememberedSubSteps
  static constexpr std::size_t kRememberedSubSteps = 64;
  int subStep_ = 0;
  bool startRepeated_ = false;
  double iterationStart_s_ = -1.0;  // the start state's time
  const GeometryScan& scan() const { return scans_[activeScan_]; }
  bool scanCurrent(const GeometryScan& g) const;
  void keepScanKey(GeometryScan& g);
  void cacheWallGeometry(GeometryScan& g);
  std::unique_ptr<PressureSolver> ppe_;
};

// Kernel of Koshizuka & Oka: w(r) = re/r - 1 inside re.
inline double mpsWeight(double r_m, double re_m) {
  return (r_m < re_m && r_m > 0.0) ? re_m / r_m - 1.0 : 0.0;
}

// n0 and lambda of a perfect square (2-D) or cubic (3-D) lattice of spacing l.
struct LatticeConstants {
  double numberDensity = 0.0;
  double lambda_m2 = 0.0;
};
LatticeConstants latticeConstants(int dimension, double spacing_m, double re_m);
int latticeNeighbourCount(int dimension, double reOverSpacing);

}  // namespace annulus::fluid
