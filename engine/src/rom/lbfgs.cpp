#include "annulus/rom/lbfgs.hpp"

#include <cmath>
#include <deque>

namespace annulus::rom {

LbfgsResult minimiseLbfgs(const Objective& f, const Eigen::VectorXd& x0, const LbfgsOptions& opt) {
  LbfgsResult r;
  Eigen::VectorXd x = x0, g(x0.size()), gNew(x0.size());
  double fx = f(x, g);
  r.evaluations = 1;
  std::deque<Eigen::VectorXd> sHist, yHist;
  std::deque<double> rhoHist;
  for (r.iterations = 0; r.iterations < opt.maxIterations; ++r.iterations) {
    if (!std::isfinite(fx)) break;
    if (g.lpNorm<Eigen::Infinity>() <= opt.gradientTolerance * std::max(1.0, std::abs(fx))) {
      r.converged = true;
      break;
    }
    // Two-loop recursion: d = -H g with H0 = gamma I, gamma = s'y / y'y of the newest pair.
    Eigen::VectorXd q = g;
    const int m = static_cast<int>(sHist.size());
    std::vector<double> alpha(m);
    for (int i = m - 1; i >= 0; --i) {
      alpha[i] = rhoHist[i] * sHist[i].dot(q);
      q -= alpha[i] * yHist[i];
    }
    if (m > 0) q *= sHist.back().dot(yHist.back()) / yHist.back().squaredNorm();
    for (int i = 0; i < m; ++i) {
      const double beta = rhoHist[i] * yHist[i].dot(q);
      q += (alpha[i] - beta) * sHist[i];
    }
    Eigen::VectorXd d = -q;
    double slope = g.dot(d);
    if (!(slope < 0)) {  // not a descent direction: restart from steepest descent
      sHist.clear(); yHist.clear(); rhoHist.clear();
      d = -g;
      slope = -g.squaredNorm();
    }
    // First iteration: a unit-length trial step, since the scale of H is unknown.
    double step = m == 0 ? std::min(1.0, 1.0 / std::max(1e-12, g.norm())) : 1.0;
    Eigen::VectorXd xNew;
    double fNew = 0;
    bool accepted = false;
    for (int ls = 0; ls < 40; ++ls) {
      xNew = x + step * d;
      fNew = f(xNew, gNew);
      ++r.evaluations;
      if (std::isfinite(fNew) && fNew <= fx + 1e-4 * step * slope) {  // Armijo, c1 = 1e-4
        accepted = true;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) break;
    const Eigen::VectorXd s = xNew - x, y = gNew - g;
    const double sy = s.dot(y);
    const double decrease = fx - fNew;
    x = xNew;
    g = gNew;
    fx = fNew;
    // Keep the pair only when the curvature condition holds, so H stays positive definite.
    if (sy > 1e-12 * s.norm() * y.norm()) {
      sHist.push_back(s);
      yHist.push_back(y);
      rhoHist.push_back(1.0 / sy);
      if (static_cast<int>(sHist.size()) > opt.memory) {
        sHist.pop_front(); yHist.pop_front(); rhoHist.pop_front();
      }
    }
    if (decrease <= opt.relativeDecreaseTolerance * std::max(1.0, std::abs(fx))) {
      r.converged = true;
      ++r.iterations;
      break;
    }
  }
  r.x = x;
  r.value = fx;
  return r;
}

}  // namespace annulus::rom
