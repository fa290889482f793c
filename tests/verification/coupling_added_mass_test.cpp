// Added-mass instability of partitioned FSI (Causin, Gerbeau & Nobile 2005): a piston of mass m_s
// on a spring k, loaded by an incompressible fluid whose force is -m_a * acceleration. With
// m_a / m_s = 7.2 (the confined annulus: 58.3 kg/m of added mass on 8.1 kg/m of steel,
// docs/physics.md sec. 7) the plain staggered exchange diverges; Aitken and IQN-ILS converge to the
// monolithic solution. Tolerance: interface residual 1e-10 relative; trajectory 1e-8 relative.
#include <gtest/gtest.h>

#include <cmath>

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
