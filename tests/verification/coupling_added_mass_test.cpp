// Added-mass instability of partitioned FSI (Causin, Gerbeau & Nobile 2005): a piston of mass m_s
// on a spring k, loaded by an incompressible fluid whose force is -m_a * acceleration. With
// m_a / m_s = 7.2 (the confined annulus: 58.3 kg/m of added mass on 8.1 kg/m of steel,
// docs/physics.md sec. 7) the plain staggered exchange diverges; Aitken and IQN-ILS converge to the
// monolithic solution. Tolerance: interface residual 1e-10 relative; trajectory 1e-8 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "annulus/coupling/relaxation.hpp"

using annulus::coupling::AitkenRelaxation;
using annulus::coupling::InterfaceQuasiNewton;

namespace {

constexpr double kMs = 8.14, kMa = 58.3, kK = 4.0e4, kDt = 1e-3;

// Structure step (Newmark average acceleration) for a given interface force f: returns accel.
struct Piston {
  double x = 1e-3, v = 0.0, a = 0.0;
  double accelFor(double f) const {
    // m a = f - k (x + dt v + dt^2/4 a)
    return (f - kK * (x + kDt * v + 0.25 * kDt * kDt * a)) / (kMs + 0.25 * kDt * kDt * kK);
  }
  void commit(double aNew) {
    const double vNew = v + 0.5 * kDt * (a + aNew);
    x += kDt * v + 0.25 * kDt * kDt * (a + aNew);
    v = vNew;
    a = aNew;
  }
};

// The fluid: force from the interface acceleration.
double fluidForce(double accel) { return -kMa * accel; }

template <class Accelerator>
int runPartitioned(Accelerator& acc, Piston& p, int steps, double tol, int maxIter,
                   bool& converged) {
  int totalIters = 0;
  converged = true;
  double f = fluidForce(p.a);
  for (int s = 0; s < steps; ++s) {
    acc.reset();
    int it = 0;
    for (; it < maxIter; ++it) {
      const double aTrial = p.accelFor(f);
      const double hf = fluidForce(aTrial);
      const double res = std::abs(hf - f);
      if (res <= tol * std::max(1.0, std::abs(hf))) {
        f = hf;
        break;
      }
      Eigen::VectorXd x(1), hx(1);
      x << f;
      hx << hf;
      f = acc.update(x, hx)(0);
      if (!std::isfinite(f)) {
        converged = false;
        return totalIters;
      }
    }
    if (it == maxIter) converged = false;
    totalIters += it + 1;
    p.commit(p.accelFor(f));
  }
  return totalIters;
}

struct Plain {  // x_{k+1} = H(x_k)
  void reset() {}
  Eigen::VectorXd update(const Eigen::VectorXd&, const Eigen::VectorXd& hx) { return hx; }
};

}  // namespace

TEST(AddedMassInstability, PlainStaggeredExchangeDiverges) {
  Piston p;
  Plain plain;
  bool converged = true;
  runPartitioned(plain, p, 5, 1e-10, 50, converged);
  EXPECT_FALSE(converged);  // gain m_a / (m_s + dt^2 k / 4) = 7.1 > 1
}

TEST(AddedMassInstability, AitkenMatchesMonolithicPiston) {
  Piston p, mono;
  AitkenRelaxation aitken(0.1);
  bool converged = false;
  const int steps = 2000;
  const int iters = runPartitioned(aitken, p, steps, 1e-12, 100, converged);
  ASSERT_TRUE(converged);
  // Monolithic: (m_s + m_a) a = -k x, same integrator.
  for (int s = 0; s < steps; ++s) {
    const double aNew = -kK * (mono.x + kDt * mono.v + 0.25 * kDt * kDt * mono.a) /
                        (kMs + kMa + 0.25 * kDt * kDt * kK);
    mono.commit(aNew);
  }
  EXPECT_NEAR(p.x, mono.x, 1e-8 * 1e-3 + 1e-8 * std::abs(mono.x));
  // The wet frequency is sqrt(k / (m_s + m_a)): added mass lowers it by sqrt(8.14/66.44).
  EXPECT_LT(double(iters) / steps, 8.0) << "Aitken iterations per step";
}

TEST(AddedMassInstability, IqnIlsConvergesInFewIterations) {
  Piston p;
  InterfaceQuasiNewton iqn(0.1, 0);
  bool converged = false;
  const int steps = 500;
  const int iters = runPartitioned(iqn, p, steps, 1e-12, 100, converged);
  ASSERT_TRUE(converged);
  // A linear 1-D interface is solved exactly by the secant step after one difference.
  EXPECT_LE(double(iters) / steps, 4.0);
}

namespace {
// A pipe's lateral motion in its annulus (x, y) with an added mass that is larger across the gap
// than along it and turns with the pipe's orbit, plus its spin and axial motion with a small
// fluid gain: four interface loads, spread over 12 entries as the strip map spreads them over
// the nodes. The interface Jacobian changes from step to step, as the benchmark's does.
struct OrbitingPipe {
  static constexpr int kLoads = 4, kEntries = 12;
  Eigen::Vector4d x = Eigen::Vector4d(1e-3, 0.0, 0.0, 0.0), v = Eigen::Vector4d::Zero(),
                  a = Eigen::Vector4d::Zero();
  Eigen::Matrix<double, kEntries, kLoads> spread;
  double t = 0.0;
  OrbitingPipe() {
    for (int i = 0; i < kEntries; ++i)
      for (int j = 0; j < kLoads; ++j) spread(i, j) = (i % kLoads == j) ? 1.0 + 0.1 * (i / 4) : 0.0;
  }
  Eigen::Matrix4d addedMass(double time) const {
    const double angle = 40.0 * time;  // rad: the orbit turns the gap's direction
    Eigen::Matrix2d r;
    r << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    m.topLeftCorner<2, 2>() = r * Eigen::Vector2d(kMa, 0.3 * kMa).asDiagonal() * r.transpose();
    m(2, 2) = 0.2 * kMs;
    m(3, 3) = 0.05 * kMs;
    return m;
  }
  Eigen::Vector4d accelFor(const Eigen::Vector4d& f) const {
    return (f - kK * (x + kDt * v + 0.25 * kDt * kDt * a)) / (kMs + 0.25 * kDt * kDt * kK);
  }
  // The interface map on the spread loads: the fluid's load for the trial the load L gives.
  Eigen::VectorXd map(const Eigen::VectorXd& L) const {
    const Eigen::Vector4d f = spread.colPivHouseholderQr().solve(L);
    return spread * (-addedMass(t + kDt) * accelFor(f));
  }
  void commit(const Eigen::VectorXd& L) {
    const Eigen::Vector4d aNew = accelFor(spread.colPivHouseholderQr().solve(L));
    const Eigen::Vector4d vNew = v + 0.5 * kDt * (a + aNew);
    x += kDt * v + 0.25 * kDt * kDt * (a + aNew);
    v = vNew;
    a = aNew;
    t += kDt;
  }
};

// Iterations per step at the coupler's relative tolerance, and the largest final residual.
double iterationsPerStep(InterfaceQuasiNewton iqn, double tolerance, int steps, bool& converged) {
  OrbitingPipe p;
  Eigen::VectorXd L = Eigen::VectorXd::Zero(OrbitingPipe::kEntries);
  int total = 0;
  converged = true;
  for (int s = 0; s < steps; ++s) {
    iqn.reset();
    int it = 0;
    for (; it < 50; ++it) {
      const Eigen::VectorXd H = p.map(L);
      const double residual = (H - L).norm() / std::max(H.norm(), 1e-12);
      if (residual <= tolerance) {
        L = H;
        break;
      }
      L = iqn.update(L, H);
      if (!L.allFinite()) {
        converged = false;
        return 0.0;
      }
    }
    if (it == 50) converged = false;
    total += it + 1;
    p.commit(L);
  }
  return double(total) / steps;
}
}  // namespace

// The filter lets a step start from many earlier steps' secant pairs: on a Jacobian that turns
// from step to step, unfiltered old pairs conflict with new ones, filtered they give a better
// first update. Measured: see the EXPECTs' messages.
TEST(AddedMassInstability, IqnIlsFilteredReuseConvergesInFewerIterationsOnAnOrbitingPipe) {
  bool ok1 = false, ok8 = false, ok8f = false;
  const double lastStepOnly = iterationsPerStep(InterfaceQuasiNewton(0.5, 1), 1e-3, 400, ok1);
  const double eightSteps = iterationsPerStep(InterfaceQuasiNewton(0.5, 8), 1e-3, 400, ok8);
  const double filtered = iterationsPerStep(InterfaceQuasiNewton(0.5, 8, 0.1), 1e-3, 400, ok8f);
  ASSERT_TRUE(ok1);
  ASSERT_TRUE(ok8f);
  std::printf(
      "iterations per step: last step's pairs %.3f, eight steps' %.3f (converged %d), "
      "eight steps' filtered %.3f\n",
      lastStepOnly, eightSteps, ok8 ? 1 : 0, filtered);
  EXPECT_LT(filtered, lastStepOnly);
  EXPECT_LT(filtered, eightSteps);
}
