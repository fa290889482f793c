// Unit tests of the MPS fluid module: rheology, kernel constants, neighbour search, domains,
// quiescent stability, strip API and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include "annulus/core/binary_io.hpp"
#include "annulus/core/error.hpp"
#include "annulus/fluid/annular_strip.hpp"
#include "annulus/fluid/mps_solver.hpp"
#include "annulus/io/particle_vtu.hpp"
#include "annulus/io/vtu.hpp"

using namespace annulus::fluid;

TEST(FluidRheology, ModelsGiveTheirClosedFormApparentViscosity) {
  EXPECT_DOUBLE_EQ(Rheology::newtonian(2.5e-3).apparentViscosity_Pa_s(123.0), 2.5e-3);
  const Rheology pl = Rheology::powerLaw(0.3, 0.6, 100.0);
  EXPECT_NEAR(pl.apparentViscosity_Pa_s(50.0), 0.3 * std::pow(50.0, -0.4), 1e-12);
  EXPECT_DOUBLE_EQ(pl.apparentViscosity_Pa_s(1e-12), 100.0);  // capped at zero shear
  const Rheology b = Rheology::bingham(0.02, 5.0, 1000.0);
  EXPECT_NEAR(b.apparentViscosity_Pa_s(1000.0), 0.02 + 5.0 / 1000.0, 1e-9);  // exp(-1000 m) ~ 0
  EXPECT_NEAR(b.apparentViscosity_Pa_s(0.0), 0.02 + 5.0 * 1000.0, 1e-2);     // Papanastasiou limit
  const Rheology hb = Rheology::herschelBulkley(0.5, 0.7, 3.0, 1000.0, 1e4);
  EXPECT_NEAR(hb.apparentViscosity_Pa_s(200.0), 0.5 * std::pow(200.0, -0.3) + 3.0 / 200.0, 1e-9);
}

TEST(FluidRheology, NonPhysicalParametersAreInputErrors) {
  EXPECT_THROW(Rheology::newtonian(-1.0).validate("fluid.rheology"), annulus::InputError);
  EXPECT_THROW(Rheology::powerLaw(0.0, 0.5, 10.0).validate("fluid.rheology"), annulus::InputError);
  EXPECT_NO_THROW(Rheology::bingham(0.01, 2.0, 100.0).validate("fluid.rheology"));
}

TEST(FluidKernel, SquareLatticeNumberDensityMatchesHandSum) {
  // re = 2.1 l: 4 neighbours at l, 4 at sqrt(2) l, 4 at 2 l.
  const double expected = 4 * (2.1 - 1) + 4 * (2.1 / std::sqrt(2.0) - 1) + 4 * (2.1 / 2 - 1);
  const LatticeConstants c = latticeConstants(2, 1.0e-3, 2.1e-3);
  EXPECT_NEAR(c.numberDensity, expected, 1e-12);
  EXPECT_EQ(latticeNeighbourCount(2, 2.1), 12);
  EXPECT_EQ(latticeNeighbourCount(3, 2.1), 32);
  EXPECT_GT(c.lambda_m2, 1.0e-6);
  EXPECT_LT(c.lambda_m2, 4.41e-6);
}

// Each row of the cell list holds exactly the particles an O(N^2) search finds within the radius.
static void expectRowsAreTheBruteForceNeighbours(const NeighbourList& list,
                                                 const std::vector<Vec3>& x, double radius,
                                                 const PeriodicBox& box) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::vector<int> brute, cells(list.indices().begin() + list.offsets()[i],
                                  list.indices().begin() + list.offsets()[i + 1]);
    for (std::size_t j = 0; j < x.size(); ++j)
      if (j != i && box.displacement(x[i], x[j]).squaredNorm() < radius * radius)
        brute.push_back(static_cast<int>(j));
    std::sort(cells.begin(), cells.end());
    ASSERT_EQ(cells, brute) << "particle " << i;
  }
}

TEST(FluidNeighbours, CellListEqualsBruteForceWithPeriodicAxis) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> x(600);
  for (Vec3& p : x) p = Vec3(u(rng), 0.5 * u(rng), 0.0);
  PeriodicBox box;
  box.periodic = {true, false, false};
  box.length_m = Vec3(1.0, 0.0, 0.0);
  NeighbourList list;
  const double radius = 0.07;
  list.build(x, radius, 2, box);
  expectRowsAreTheBruteForceNeighbours(list, x, radius, box);
}

// The open-box branch of the cell scan (no periodic axis: the annulus strips), with a particle at
// the far corner of the bounding box (the last cell).
TEST(FluidNeighbours, CellListEqualsBruteForceInAnOpenBox) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> x(800);
  for (Vec3& p : x) p = Vec3(0.3 * u(rng), 0.2 * u(rng), 0.0);
  x[0] = Vec3(0.3, 0.2, 0.0);
  x[1] = Vec3(0.3 - 0.049, 0.2, 0.0);  // in the next cell over, inside the radius
  PeriodicBox box;
  NeighbourList list;
  const double radius = 0.05;
  list.build(x, radius, 2, box);
  expectRowsAreTheBruteForceNeighbours(list, x, radius, box);
  EXPECT_EQ(std::count(list.indices().begin() + list.offsets()[0],
                       list.indices().begin() + list.offsets()[1], 1),
            1);
}

// Given the particles' kinds, the rows of dummy particles are left empty (nothing reads them) and
// every other row is the full brute-force row, dummies included as neighbours.
TEST(FluidNeighbours, DummyRowsAreEmptyAndTheOthersAreWholeWhenKindsAreGiven) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> x(700);
  std::vector<ParticleKind> kind(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = Vec3(0.3 * u(rng), 0.2 * u(rng), 0.0);
    kind[i] = i % 3 == 0   ? ParticleKind::Dummy
              : i % 3 == 1 ? ParticleKind::Wall
                           : ParticleKind::Fluid;
  }
  PeriodicBox box;
  const double radius = 0.05;
  NeighbourList all, some;
  all.build(x, radius, 2, box);
  some.build(x, radius, 2, box, &kind);
  int dummyNeighbours = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::vector<int> a(all.indices().begin() + all.offsets()[i],
                             all.indices().begin() + all.offsets()[i + 1]);
    const std::vector<int> b(some.indices().begin() + some.offsets()[i],
                             some.indices().begin() + some.offsets()[i + 1]);
    if (kind[i] == ParticleKind::Dummy) {
      EXPECT_TRUE(b.empty()) << "dummy particle " << i;
      continue;
    }
    ASSERT_EQ(a, b) << "particle " << i;  // the same neighbours in the same order
    for (const int j : b)
      dummyNeighbours += kind[static_cast<std::size_t>(j)] == ParticleKind::Dummy;
  }
  EXPECT_GT(dummyNeighbours, 0);
  const std::vector<ParticleKind> wrongSize(3, ParticleKind::Fluid);
  EXPECT_THROW(some.build(x, radius, 2, box, &wrongSize), std::invalid_argument);
}

// NeighbourList::serial() names a list's content for the work derived from it (MpsSolver keeps the
// viscous pairs of a list by its serial): a copy keeps it, every build and every load gets a new
// one, even of the same rows, and none is 0.
TEST(FluidNeighbours, SerialIsKeptByACopyAndNewForEachBuildAndLoad) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> x(200);
  for (Vec3& p : x) p = Vec3(0.2 * u(rng), 0.2 * u(rng), 0.0);
  const PeriodicBox box;
  NeighbourList a;
  EXPECT_EQ(a.serial(), 0u);  // never built: names nothing
  a.build(x, 0.05, 2, box);
  const std::uint64_t first = a.serial();
  EXPECT_NE(first, 0u);
  const NeighbourList copy = a;
  EXPECT_EQ(copy.serial(), first);
  a.build(x, 0.05, 2, box);  // the same rows again
  EXPECT_NE(a.serial(), first);
  EXPECT_EQ(a.indices(), copy.indices());
  annulus::core::BinaryWriter out;
  copy.save(out);
  NeighbourList loaded;
  annulus::core::BinaryReader in(out.data().data(), out.data().size());
  loaded.load(in);
  EXPECT_EQ(loaded.indices(), copy.indices());
  EXPECT_NE(loaded.serial(), 0u);
  EXPECT_NE(loaded.serial(), first);
  EXPECT_NE(loaded.serial(), a.serial());
}

TEST(FluidDomains, AnnulusHoldsItsAreaAndRejectsCoarseSpacing) {
  const AnnulusSpec s{0.0355, 0.038, 0.0003125};
  const Domain d = makeAnnulus2d(s);
  const double area = 3.14159265358979 * (0.038 * 0.038 - 0.0355 * 0.0355);
  const double fluidArea = d.particles.count(ParticleKind::Fluid) * s.spacing_m * s.spacing_m;
  EXPECT_NEAR(fluidArea / area, 1.0, 0.02);
  EXPECT_EQ(d.wallIndex("inner"), 0);
  EXPECT_EQ(d.wallIndex("outer"), 1);
  EXPECT_THROW(makeAnnulus2d({0.0355, 0.038, 0.0008}), annulus::InputError);  // < 4 across
  EXPECT_THROW(makeAnnulus2d({0.0355, 0.038, 0.0003, Vec3(0.0022, 0, 0)}),
               annulus::InputError);                                          // film too thin
  EXPECT_THROW(makeAnnulus2d({0.038, 0.0355, 0.0003}), annulus::InputError);  // inverted radii
}

TEST(FluidSolver, FluidAtRestInAClosedChannelStaysAtRest) {
  FluidProperties f;
  f.rheology = Rheology::newtonian(1e-3);
  MpsSolver solver(makeChannel(0.01, 0.01, 0.0005), f, MpsOptions{});
  double maxSpeed = 0.0;
  for (int k = 0; k < 20; ++k) maxSpeed = std::max(maxSpeed, solver.step(1e-4).maxSpeed_m_s);
  EXPECT_LT(maxSpeed, 1e-9);
}

// Opt-in kinematic momentum: after a step the mean fluid velocity in the annulus equals the one
// incompressibility fixes from the pipe's translation, -V pi R2^2 / (pi (R1^2 - R2^2)).
// (Why it is off by default: the wall load it adds is the uniform gradient that removes the net
// momentum the non-conservative MPS pressure gradient injected, charged to the pipe with the
// factor pi R2^2 / A_fluid = 6.9; here it leaves +998 N/m on a pipe at constant 1 cm/s.)
TEST(FluidSolver, KinematicMomentumGivesTheAnnulusItsIncompressibleMeanFlow) {
  FluidProperties f;
  f.rheology = Rheology::newtonian(1e-3);
  MpsOptions on;
  on.kinematicMomentum = true;
  MpsSolver solver(makeAnnulus2d({0.0355, 0.038, 0.0006}), f, on);
  const int pipe = solver.wallIndex("inner");
  const Vec3 v(0.5, 0.0, 0.0);
  for (int k = 0; k < 3; ++k) {
    solver.setWallMotion(pipe, solver.wall(pipe).centre_m, v, 0.0);
    solver.step(1e-4);
  }
  Vec3 mean = Vec3::Zero();
  int count = 0;
  for (std::size_t i = 0; i < solver.particles().size(); ++i)
    if (solver.particles().kind[i] == ParticleKind::Fluid) {
      mean += solver.particles().velocity_m_s[i];
      ++count;
    }
  mean /= count;
  const double a = 0.0355 * 0.0355, b = 0.038 * 0.038;
  EXPECT_NEAR(mean.x(), -v.x() * a / (b - a), 1e-9);
  EXPECT_NEAR(mean.y(), 0.0, 1e-9);
}

// The Verlet list is kept over steps while it still covers re (large) before a step's motion and
// re (small) after it (MpsSolver::refreshNeighbours). Against a list rebuilt every step (no skin:
// any motion rebuilds it) on a pipe spinning at 600 rpm and whirling, the particles must end where
// the every-step run puts them to round-off (the rows' order differs): a pair the kept list missed
// would move them by its weight, orders of magnitude more.
TEST(FluidSolver, KeptVerletListGivesTheEveryStepRebuildToRoundOff) {
  FluidProperties f;
  f.rheology = Rheology::newtonian(1e-3);
  MpsOptions kept, everyStep;
  everyStep.neighbourSkinFactor = 0.0;
  // The fluid starts in the Couette flow of the spinning pipe, u(r) = A r + B / r: the particles
  // by the pipe move 0.2 spacings a step from the first step on.
  const double r1 = 0.0355, r2 = 0.038, omega = 600.0 * 2.0 * 3.14159265358979 / 60.0;
  const double couetteA = -omega * r1 * r1 / (r2 * r2 - r1 * r1),
               couetteB = omega * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
  Domain domain = makeAnnulus2d({r1, r2, 0.0006});
  for (std::size_t i = 0; i < domain.particles.size(); ++i) {
    if (domain.particles.kind[i] != ParticleKind::Fluid) continue;
    const Vec3& x = domain.particles.position_m[i];
    const double r = std::hypot(x.x(), x.y());
    domain.particles.velocity_m_s[i] = (couetteA * r + couetteB / r) / r * Vec3(-x.y(), x.x(), 0.0);
  }
  MpsSolver a(domain, f, kept), b(domain, f, everyStep);
  const int pipe = a.wallIndex("inner");
  int buildsA = 0, buildsB = 0;
  const int steps = 40;
  for (int k = 0; k < steps; ++k) {
    const Vec3 v(0.02 * std::cos(0.3 * k), 0.02 * std::sin(0.3 * k), 0.0);  // a slow whirl
    a.setWallMotion(pipe, a.wall(pipe).centre_m, v, omega);
    b.setWallMotion(pipe, b.wall(pipe).centre_m, v, omega);
    const double dt = a.stableTimeStep_s();
    buildsA += a.step(dt).neighbourBuilds;
    buildsB += b.step(dt).neighbourBuilds;
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < a.particles().size(); ++i)
    worst = std::max(worst, (a.particles().position_m[i] - b.particles().position_m[i]).norm());
  const double load = (a.wallLoad(pipe).force_N() - b.wallLoad(pipe).force_N()).norm();
  std::printf(
      "[measured] %d steps at 600 rpm: list builds %d kept, %d every step; largest position "
      "difference %.3g m, "
      "pipe load difference %.3g of %.3g N/m\n",
      steps, buildsA, buildsB, worst, load, b.wallLoad(pipe).force_N().norm());
  EXPECT_EQ(buildsB, steps);
  EXPECT_LE(buildsA, steps * 3 / 4);  // the kept list saves builds (about every other step here)
  EXPECT_GE(buildsA, 2);
  EXPECT_LT(worst, 1e-12);  // 0.6 mm spacing: 2e-9 of a spacing
  EXPECT_LT(load, 1e-6 * std::max(1.0, b.wallLoad(pipe).force_N().norm()));
}

namespace {
// A strip a step into its pipe's motion (5 rad/s spin, 0.01 m/s sideways), with plain CG for the
// pressure (it keeps no factor between steps, so two solvers differ only in what a step reuses):
// the state the repeat tests restart from.
struct StripAtStart {
  FluidProperties fluid;
  MpsOptions options;
  Domain domain = makeAnnulus2d({0.0355, 0.038, 0.0006});
  double omega = 5.0;
  std::unique_ptr<MpsSolver> solver;
  int pipe = 0;
  MpsSolver::State start;
  double dt = 0.0;
  Vec3 centre;
  explicit StripAtStart(bool guessFromLastIteration) {
    fluid.rheology = Rheology::newtonian(1e-3);
    options.ppeSolver = PpeSolverKind::ConjugateGradient;
    options.pressureGuessFromLastIteration = guessFromLastIteration;
    solver = std::make_unique<MpsSolver>(domain, fluid, options);
    MpsSolver& a = *solver;
    pipe = a.wallIndex("inner");
    a.setWallMotion(pipe, a.wall(pipe).centre_m, Vec3(0.01, 0.0, 0.0), omega);
    a.step(a.stableTimeStep_s());
    start = a.state();
    dt = a.stableTimeStep_s();
    centre = a.wall(pipe).centre_m;
  }
  MpsSolver fresh() const { return MpsSolver(domain, fluid, options); }
};

// The pipe's load and every particle's position and velocity, bit for bit.
void expectSameBits(const MpsSolver& a, const MpsSolver& b, int pipe) {
  const Vec3 fa = a.wallLoad(pipe).force_N(), fb = b.wallLoad(pipe).force_N();
  EXPECT_EQ(fa.x(), fb.x());
  EXPECT_EQ(fa.y(), fb.y());
  EXPECT_EQ(a.wallLoad(pipe).torque_Nm.z(), b.wallLoad(pipe).torque_Nm.z());
  EXPECT_NE(fa.x(), 0.0);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.particles().size(); ++i)
    differing += a.particles().position_m[i] != b.particles().position_m[i] ||
                 a.particles().velocity_m_s[i] != b.particles().velocity_m_s[i];
  EXPECT_EQ(differing, 0u);
}
}  // namespace

// The coupled solver starts every interface iteration of a step from the same state with another
// wall velocity; the solver then reads back the viscous pairs and the wall geometry it found for
// that state instead of scanning again. That must give what a solver that never saw the state
// gives, bit for bit, also when the state moves on between repeats. (PCG for the pressure: it
// keeps nothing between steps, so the two solvers differ only in what the step reuses.)
TEST(FluidSolver, RepeatedStepsFromOneStateGiveAFreshSolversResultsBitForBit) {
  // (a fresh solver starts its pressure solve from the last pressure)
  StripAtStart s(false);
  // Slow enough that the Verlet list outlives the steps: the fourth trial's state differs from
  // the one the third started from only in its particles' positions (the pipe at rest in the
  // third kept its centre).
  MpsSolver& a = *s.solver;
  // (velocity, whether the step starts again from `start`)
  const std::vector<std::pair<Vec3, bool>> trials{{Vec3(0.02, 0.0, 0.0), true},
                                                  {Vec3(-0.01, 0.03, 0.0), true},
                                                  {Vec3(0.0, 0.0, 0.0), true},
                                                  {Vec3(0.0, 0.0, 0.0), false},
                                                  {Vec3(0.015, 0.01, 0.0), true}};
  MpsSolver::State previous = s.start;
  int builds = 0;
  for (const auto& [velocity, again] : trials) {
    const MpsSolver::State& from = again ? s.start : previous;
    if (again) a.setState(s.start);
    MpsSolver b = s.fresh();
    b.setState(from);
    a.setWallMotion(s.pipe, again ? s.centre : a.wall(s.pipe).centre_m, velocity, s.omega);
    b.setWallMotion(s.pipe, again ? s.centre : b.wall(s.pipe).centre_m, velocity, s.omega);
    builds += a.step(s.dt).neighbourBuilds;
    b.step(s.dt);
    expectSameBits(a, b, s.pipe);
    previous = a.state();
  }
  EXPECT_EQ(builds, 0);  // else the fourth trial would not test the positions' part of the key
}

// The coupled solver's interface iterations: each restarts from one saved state and takes several
// sub-steps. The sub-steps in between must not displace the start state's scan (GeometryScan),
// or every iteration after the first would scan it again: here each later iteration scans two of
// its three sub-steps, and still gives a fresh solver's numbers bit for bit.
TEST(FluidSolver, InterfaceIterationsOfSeveralSubStepsScanTheirStartStateOnce) {
  StripAtStart s(false);  // (a fresh solver starts from the last pressure)
  MpsSolver& a = *s.solver;
  const std::vector<Vec3> iterations{Vec3(0.02, 0.0, 0.0), Vec3(-0.01, 0.03, 0.0),
                                     Vec3(0.015, 0.01, 0.0)};
  const int subSteps = 3;
  long long expectedScans = a.geometryScans();
  for (std::size_t it = 0; it < iterations.size(); ++it) {
    const Vec3 velocity = iterations[it];
    a.setState(s.start);
    MpsSolver b = s.fresh();
    b.setState(s.start);
    for (int k = 0; k < subSteps; ++k) {
      // The wall's centre moves along the iteration's own path, as the coupler moves it.
      const Vec3 c = s.centre + static_cast<double>(k) * s.dt * velocity;
      a.setWallMotion(s.pipe, c, velocity, s.omega);
      b.setWallMotion(s.pipe, c, velocity, s.omega);
      a.step(s.dt);
      b.step(s.dt);
    }
    expectedScans += it == 0 ? subSteps : subSteps - 1;
    EXPECT_EQ(a.geometryScans(), expectedScans) << "iteration " << it;
    EXPECT_EQ(b.geometryScans(), subSteps);
    SCOPED_TRACE("iteration " + std::to_string(it));
    expectSameBits(a, b, s.pipe);
  }
}

// A later interface iteration repeats each sub-step from the same start state: its pressure solve
// starts from that sub-step's last solution. Repeated with the wall's motion unchanged, the guess
// is already the answer (plain CG, the diagonal preconditioner: no factor carries over); a fresh
// solver, starting from the last step's pressure, needs tens of iterations for the same field.
TEST(FluidSolver, RepeatedSubStepsStartTheirPressureSolveFromTheLastIterationsSolution) {
  StripAtStart s(true);
  MpsSolver& a = *s.solver;
  const Vec3 velocity(0.02, 0.01, 0.0);
  MpsSolver b = s.fresh();
  for (int trial = 0; trial < 2; ++trial) {
    a.setState(s.start);
    b.setState(s.start);
    for (int k = 0; k < 3; ++k) {
      const Vec3 c = s.centre + static_cast<double>(k) * s.dt * velocity;
      a.setWallMotion(s.pipe, c, velocity, s.omega);
      const StepReport ra = a.step(s.dt);
      if (trial == 0) continue;
      b.setWallMotion(s.pipe, c, velocity, s.omega);
      const StepReport rb = b.step(s.dt);
      EXPECT_LE(ra.ppeIterations, 1) << "sub-step " << k;
      EXPECT_GT(rb.ppeIterations, 10) << "sub-step " << k;
      const Vec3 fa = a.wallLoad(s.pipe).force_N(), fb = b.wallLoad(s.pipe).force_N();
      EXPECT_NEAR(fa.x(), fb.x(), 1e-5 * fb.norm()) << "sub-step " << k;
      EXPECT_NEAR(fa.y(), fb.y(), 1e-5 * fb.norm()) << "sub-step " << k;
    }
  }
}

// A pipe driven fast into its film: the collision and wall-clearance guards push the fluid it
// runs into, and the pipe must feel that push (the wall's share of the momentum), against its
// motion on the whole (fluid that overtakes the trailing side pushes it forward, but the net
// work of the guards on the pipe is a loss).
TEST(FluidSolver, GuardImpulsesReachTheWallAsAReactionAgainstItsMotion) {
  FluidProperties f;
  f.rheology = Rheology::newtonian(1e-3);
  MpsSolver solver(makeAnnulus2d({0.0355, 0.038, 0.0006}), f, MpsOptions{});
  const int pipe = solver.wallIndex("inner");
  const Vec3 v(0.5, 0.0, 0.0);
  double guardWork = 0.0, maxGuard = 0.0;
  for (int k = 0; k < 8; ++k) {
    solver.setWallMotion(pipe, solver.wall(pipe).centre_m, v, 0.0);
    solver.step(1e-4);
    const Vec3 g = solver.wallLoad(pipe).guardForce_N;
    ASSERT_TRUE(g.allFinite());
    maxGuard = std::max(maxGuard, g.norm());
    guardWork += 1e-4 * g.dot(v);
    const Vec3 total = solver.wallLoad(pipe).force_N();
    const Vec3 parts =
        solver.wallLoad(pipe).pressureForce_N + solver.wallLoad(pipe).viscousForce_N + g;
    EXPECT_EQ(total, parts);
  }
  std::printf(
      "[measured] pipe at 0.5 m/s into a 2.5 mm film: largest guard load %.4g N/m, guard work %.4g "
      "J/m\n",
      maxGuard, guardWork);
  EXPECT_GT(maxGuard, 1.0);   // the guards did act here (N/m)
  EXPECT_LT(guardWork, 0.0);  // and took energy from the pipe
}

TEST(FluidSolver, NonPositiveDensityIsAnInputError) {
  FluidProperties f;
  f.density_kg_m3 = 0.0;
  EXPECT_THROW(MpsSolver(makeChannel(0.01, 0.01, 0.0005), f, MpsOptions{}), annulus::InputError);
}

TEST(FluidSolver, PpeIsSolvedToRoundOffAndCholmodReusesItsAnalysis) {
  FluidProperties f;
  f.rheology = Rheology::newtonian(1e-3);
  f.gravity_m_s2 = Vec3(0, -9.81, 0);
  // Every step factorised (no factor reuse): direct, to round-off, the analysis reused.
  MpsOptions factorEveryStep;
  factorEveryStep.ppeFactorReuseIterations = 0;
  MpsSolver solver(makeChannel(0.01, 0.01, 0.0005), f, factorEveryStep);
  bool reused = false;
  for (int k = 0; k < 5; ++k) {
    const StepReport r = solver.step(1e-4);
    EXPECT_LT(r.ppeRelativeResidual, 1e-10);
    EXPECT_GT(r.ppeUnknowns, 0);
    EXPECT_FALSE(r.ppeFactorReused);
    reused = reused || r.ppeSymbolicReused;
  }
  EXPECT_TRUE(reused);  // particles at rest: the pattern does not change
  // The default: the first factor preconditions the later steps' CG, to the stated 1e-10 (true
  // residual within 10x of it).
  MpsSolver reusing(makeChannel(0.01, 0.01, 0.0005), f, MpsOptions{});
  int factorReused = 0;
  for (int k = 0; k < 5; ++k) {
    const StepReport r = reusing.step(1e-4);
    EXPECT_LT(r.ppeRelativeResidual, 1e-9);
    factorReused += r.ppeFactorReused ? 1 : 0;
    if (k == 0) {
      EXPECT_FALSE(r.ppeFactorReused);
    }
  }
  EXPECT_GE(factorReused, 3);
  MpsOptions cg;
  cg.ppeSolver = PpeSolverKind::ConjugateGradient;
  MpsSolver iterative(makeChannel(0.01, 0.01, 0.0005), f, cg);
  const StepReport r = iterative.step(1e-4);
  EXPECT_LT(r.ppeRelativeResidual, 1e-7);
  EXPECT_GT(r.ppeIterations, 1);
}

TEST(FluidVtu, SnapshotIsWellFormedXml) {
  FluidProperties f;
  MpsSolver solver(makeChannel(0.01, 0.01, 0.001), f, MpsOptions{});
  const std::string path =
      (std::filesystem::temp_directory_path() / "annulus_fluid_unit.vtu").string();
  annulus::io::writeParticlesVtu(path, solver.particles(), solver.referenceNumberDensity());
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  EXPECT_NE(text.find("NumberOfPoints=\"" + std::to_string(solver.particles().size()) + "\""),
            std::string::npos);
  for (const char* field : {"pressure_Pa", "velocity_m_s", "numberDensity", "viscosity_Pa_s"})
    EXPECT_NE(text.find(field), std::string::npos) << field;
  EXPECT_NE(text.find("</VTKFile>"), std::string::npos);
  std::filesystem::remove(path);
}

namespace {
AnnularStripConfig studyStrip() {
  AnnularStripConfig c;
  c.innerRadius_m = 0.0355;
  c.outerRadius_m = 0.038;
  c.spacing_m = 0.0005;
  c.density_kg_m3 = 1000.0;
  c.rheology = Rheology::newtonian(0.09);  // nu = 9e-5 m2/s, the study's most viscous case
  c.flowRate_m3_s = 50.0 / 60000.0;        // 50 L/min
  return c;
}
}  // namespace

TEST(FluidStrip, BadConfigurationIsAnInputError) {
  AnnularStripConfig c = studyStrip();
  c.spacing_m = 0.001;  // 2.5 particles across the gap
  EXPECT_THROW(AnnularStrip{c}, annulus::InputError);
  c = studyStrip();
  c.rheology = Rheology::newtonian(-1.0);
  EXPECT_THROW(AnnularStrip{c}, annulus::InputError);
  AnnularStrip ok(studyStrip());
  InnerWallState s;
  s.omega_rad_s = std::nan("");
  EXPECT_THROW(ok.setInnerWall(s), annulus::InputError);
  EXPECT_THROW(ok.advance(-1.0), annulus::InputError);
}

TEST(FluidStrip, ImposesTheFlowRateAndSpinTorqueOpposesSpin) {
  AnnularStrip strip(studyStrip());
  InnerWallState s;
  s.omega_rad_s = 20.0;
  strip.setInnerWall(s);
  const StripAdvanceReport rep = strip.advance(2.0e-4);
  EXPECT_GT(rep.substeps, 1);
  EXPECT_LT(rep.maxPpeResidual, 1e-8);
  EXPECT_NEAR(strip.solver().axialFlowRate_m3_s(), 50.0 / 60000.0, 1e-9);
  EXPECT_GT(strip.axialPressureGradient_Pa_m(), 0.0);
  const StripLoads l = strip.innerWallLoads();
  EXPECT_LT(l.torque_Nm_m, 0.0);
  // Concentric: no net lateral force beyond the start-up pressure noise, stated against the
  // long-bearing load at eccentricity 0.5 for the same mu, omega (W = 124.6 N/m here).
  const double mu = 0.09, omega = 20.0, r2 = 0.0355, c = 0.0025, e = 0.5;
  const double bearingLoad = 12.0 * 3.14159265358979 * mu * omega * r2 * r2 * r2 * e /
                             (c * c * (2 + e * e) * std::sqrt(1 - e * e));
  EXPECT_LT(std::hypot(l.forceX_N_m, l.forceY_N_m), 0.2 * bearingLoad);
  EXPECT_GT(l.axialDrag_N_m, 0.0);  // the flow drags the pipe along +z
  const StripRegime r = strip.regime();
  EXPECT_TRUE(r.laminarStripValid);
  EXPECT_NEAR(r.couetteReynolds, 20.0 * 0.0355 * 0.0025 / 9e-5, 1e-6);
}

TEST(FluidStrip, WaterAt800RpmIsReportedOutsideLaminarValidity) {
  AnnularStripConfig c = studyStrip();
  c.rheology = Rheology::newtonian(1.0e-3);
  AnnularStrip strip(c);
  InnerWallState s;
  s.omega_rad_s = 800.0 * 2.0 * 3.14159265358979 / 60.0;
  strip.setInnerWall(s);
  const StripRegime r = strip.regime();
  EXPECT_FALSE(r.laminarStripValid);
  EXPECT_GT(r.taylorNumber, 1700.0);
  EXPECT_FALSE(r.note.empty());
}

TEST(FluidStrip, SameInputGivesIdenticalLoads) {
  auto run = [] {
    AnnularStrip strip(studyStrip());
    InnerWallState s;
    s.offsetX_m = 0.0008;
    s.velocityY_m_s = 0.01;
    s.omega_rad_s = 10.0;
    strip.setInnerWall(s);
    strip.advance(1.0e-4);
    return strip.innerWallLoads();
  };
  const StripLoads a = run(), b = run();
  EXPECT_EQ(a.forceX_N_m, b.forceX_N_m);
  EXPECT_EQ(a.forceY_N_m, b.forceY_N_m);
  EXPECT_EQ(a.torque_Nm_m, b.torque_Nm_m);
}

TEST(FluidSolver, ThreeDimensionalPeriodicSegmentImposesFlowRateWithPcg) {
  AnnulusSpec s{0.005, 0.0075, 0.0005};
  s.axialLength_m = 0.004;  // at least twice the search radius (3.7 l)
  FluidProperties f;
  f.rheology = Rheology::newtonian(1e-2);
  f.axialFlowRate_m3_s = 1.0e-5;
  MpsSolver solver(makeAnnulus3d(s), f, MpsOptions{});
  solver.setWallMotion(solver.wallIndex("inner"), Vec3::Zero(), Vec3::Zero(), 5.0);
  for (int k = 0; k < 3; ++k) {
    const StepReport r = solver.step(solver.stableTimeStep_s());
    EXPECT_LT(r.ppeRelativeResidual, 1e-7);
    EXPECT_GT(r.ppeIterations, 1);  // 3-D default: preconditioned CG
  }
  EXPECT_NEAR(solver.axialFlowRate_m3_s(), 1.0e-5,
              1e-5 * 0.02);  // the PPE correction may shift it slightly
  EXPECT_GT(solver.axialPressureGradient_Pa_m(), 0.0);
  EXPECT_LT(solver.wallLoad(solver.wallIndex("inner")).torque_Nm.z(), 0.0);
}
