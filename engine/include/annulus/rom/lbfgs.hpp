#pragma once
// Limited-memory BFGS (Nocedal & Wright, Numerical Optimization, alg. 7.4 two-loop recursion)
// with a backtracking Armijo line search; used to maximise the GP marginal likelihood.
#include <functional>

#include <Eigen/Dense>

namespace annulus::rom {

struct LbfgsOptions {
  int memory = 8;
  int maxIterations = 200;
  double gradientTolerance = 1e-6;  // stop when |g|_inf <= tol * max(1, |f|)
  double relativeDecreaseTolerance = 1e-10;  // stop when the step improves f by less than this
};

struct LbfgsResult {
  Eigen::VectorXd x;
  double value = 0.0;
  int iterations = 0;
  int evaluations = 0;
  bool converged = false;
};

// f(x, grad) returns the objective and writes its gradient; minimised from x0.
using Objective = std::function<double(const Eigen::VectorXd&, Eigen::VectorXd&)>;
LbfgsResult minimiseLbfgs(const Objective& f, const Eigen::VectorXd& x0, const LbfgsOptions& opt = {});

}  // namespace annulus::rom
