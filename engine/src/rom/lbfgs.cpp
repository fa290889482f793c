#include "annulus/rom/lbfgs.hpp"

#include <LBFGS.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace annulus::rom {

namespace {
// Restarts from the best point with an empty memory after a failed line search (at most this many).
constexpr int kMaxRestarts = 20;
}  // namespace

LbfgsResult minimiseLbfgs(const Objective& f, const Eigen::VectorXd& x0, const LbfgsOptions& opt) {
  LBFGSpp::LBFGSParam<double> param;
  param.m = opt.memory;
  param.max_linesearch = opt.maxLineSearchSteps;
  param.epsilon = opt.gradientTolerance;
  param.epsilon_rel = 0.0;
  param.past = opt.relativeDecreaseTolerance > 0 ? 1 : 0;
  param.delta = opt.relativeDecreaseTolerance;
  // Wolfe's curvature condition keeps every stored pair's s'y > 0, so the inverse-Hessian
  // estimate stays positive definite and each direction descends.
  param.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_WOLFE;

  // The best point evaluated: where the run ends when the line search gives up (LBFGS++ throws
  // then, and its x is the last trial point, not the last accepted one).
  LbfgsResult r;
  r.x = x0;
  r.value = std::numeric_limits<double>::infinity();
  auto objective = [&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    double v = f(x, g);
    ++r.evaluations;
    if (!std::isfinite(v)) v = std::numeric_limits<double>::infinity();
    if (v < r.value) {
      r.value = v;
      r.x = x;
    }
    return v;
  };
  for (int attempt = 0; attempt <= kMaxRestarts && r.iterations < opt.maxIterations; ++attempt) {
    param.max_iterations = opt.maxIterations - r.iterations;
    LBFGSpp::LBFGSSolver<double> solver(param);
    Eigen::VectorXd x = r.x;
    const double before = r.value;
    double fx = 0.0;
    try {
      const int k = solver.minimize(objective, x, fx);
      r.iterations += k;
      r.converged = k < param.max_iterations;
      break;
    } catch (const std::exception&) {
      ++r.iterations;  // at least the step that failed; LBFGS++ does not say how many went before
      if (!(r.value < before)) break;  // no progress since the last restart: a minimum to round-off
    }
  }
  return r;
}

}  // namespace annulus::rom
