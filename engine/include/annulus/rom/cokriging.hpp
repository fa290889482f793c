#pragma once
// Two-level autoregressive co-kriging (Kennedy & O'Hagan 2000) in the recursive form of Le Gratiet
// & Garnier (2014): the fine level is y_f(x) = rho m_c(x) + beta + delta(x), m_c the coarse GP's
// posterior mean (the coarse GP fitted to the coarse runs alone), delta a zero-mean GP with its own
// ARD Matern-5/2 kernel and noise (gp.hpp). rho and beta are generalised-least-squares
// coefficients of the regressors [m_c, 1] and delta's hyperparameters maximise the likelihood of
// the residual, so (rho, beta, theta) maximise the fine level's likelihood together. Fine
// prediction: mean rho m_c + beta + m_delta, variance rho^2 var_c + var_delta. Inputs and targets
// are in the coarse level's normalised units (the caller normalises both levels the same way).
#include <Eigen/Dense>

#include "annulus/rom/gp.hpp"

namespace annulus::rom {

struct CoKrigingParameters {
  double rho = 1.0;   // scale factor on the coarse level's mean
  double beta = 0.0;  // constant mean of delta
  GpHyperparameters delta;
};

class CoKriging {
 public:
  CoKriging() = default;
  // Keeps a copy of the coarse GP; X: fine inputs (rows), y: fine targets. Throws
  // std::runtime_error when delta's kernel matrix is not positive definite.
  CoKriging(GaussianProcess coarse, Eigen::MatrixXd X, Eigen::VectorXd y, CoKrigingParameters p);

  // Maximum likelihood (rho, beta, delta's hyperparameters): alternates the closed-form GLS
  // coefficients for fixed hyperparameters with GaussianProcess::optimise on the residual for
  // fixed coefficients; each step does not lower the likelihood, and it stops when it no longer
  // rises. Deterministic for a given options.seed.
  static CoKrigingParameters fit(const GaussianProcess& coarse, const Eigen::MatrixXd& X,
                                 const Eigen::VectorXd& y, const GpFitOptions& options);

  // Fine-level mean and variance (of a noisy observation) at x.
  void predict(const double* x, double& mean, double& variance, Eigen::VectorXd& workspace) const;
  void predict(const double* x, double& mean, double& variance) const;

  // Leave-one-out over the fine points with rho, beta and delta's hyperparameters fixed (R&W eq.
  // 5.12 on delta; the coarse level holds no fine point, so its mean at a held-out point stays).
  void leaveOneOut(Eigen::VectorXd& mean, Eigen::VectorXd& variance) const;

  const GaussianProcess& coarse() const { return coarse_; }
  const GaussianProcess& delta() const { return delta_; }
  const CoKrigingParameters& parameters() const { return p_; }
  int size() const { return delta_.size(); }

 private:
  GaussianProcess coarse_;
  GaussianProcess delta_;                        // fitted to y - rho m_c(X) - beta
  Eigen::VectorXd coarseMean_, coarseVariance_;  // at the fine points
  CoKrigingParameters p_;
};

}  // namespace annulus::rom
