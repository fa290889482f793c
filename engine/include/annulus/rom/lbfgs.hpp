#pragma once
// Limited-memory BFGS (Nocedal & Wright, Numerical Optimization, alg. 7.4) with a backtracking
// Armijo line search, from LBFGS++ (Debian liblbfgspp-dev); used to maximise the GP marginal
// likelihood. This adapter keeps the best point evaluated when the line search gives up.
#include <Eigen/Dense>
#include <functional>

namespace annulus::rom {

struct LbfgsOptions {
  int memory = 8;
  int maxIterations = 200;
  int maxLineSearchSteps = 40;
  double gradientTolerance = 1e-6;           // stop when |g|_2 <= tol
  double relativeDecreaseTolerance = 1e-10;  // stop when a step improves f by less than
                                             // tol * max(1, |f|); 0: never
};

struct LbfgsResult {
  Eigen::VectorXd x;
  double value = 0.0;
  int iterations = 0;
  int evaluations = 0;
  bool converged = false;  // a tolerance was met (not the iteration limit or a failed line search)
};

// f(x, grad) returns the objective and writes its gradient; minimised from x0. A non-finite
// value is treated as +infinity (the line search steps back from it).
using Objective = std::function<double(const Eigen::VectorXd&, Eigen::VectorXd&)>;
LbfgsResult minimiseLbfgs(const Objective& f, const Eigen::VectorXd& x0,
                          const LbfgsOptions& opt = {});

}  // namespace annulus::rom
