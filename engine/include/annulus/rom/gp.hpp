#pragma once
// Gaussian-process regression (Rasmussen & Williams 2006, alg. 2.1) with an ARD Matern-5/2
// kernel and a noise term; hyperparameters by maximum marginal likelihood (eq. 5.8, gradient
// eq. 5.9) with multi-start L-BFGS. Inputs and targets are expected normalised by the caller.
#include <Eigen/Dense>
#include <cstdint>

namespace annulus::rom {

struct GpHyperparameters {
  Eigen::VectorXd lengthScales;  // one per input (ARD), in normalised input units
  double signalVariance = 1.0;   // s^2
  double noiseVariance = 1e-6;   // sigma_n^2
};

struct GpFitOptions {
  int starts = 6;  // multi-start: the first from a default guess, the rest seeded random
  int maxIterations = 200;
  std::uint64_t seed = 1;
  // Soft box for log-hyperparameters (a quadratic penalty outside it keeps L-BFGS unconstrained).
  double minLengthScale = 0.05, maxLengthScale = 100.0;
  double minSignalVariance = 1e-4, maxSignalVariance = 1e2;
  double minNoiseVariance = 1e-10, maxNoiseVariance = 1.0;
};

// k(r) = s^2 (1 + sqrt5 r + 5 r^2 / 3) exp(-sqrt5 r), r^2 = sum_j ((x_j - x'_j) / l_j)^2.
double matern52(double r, double signalVariance);

class GaussianProcess {
 public:
  GaussianProcess() = default;
  // Factorises K + sigma_n^2 I for the given data (rows of X are points). Throws std::runtime_error
  // if the kernel matrix is not positive definite.
  GaussianProcess(Eigen::MatrixXd X, Eigen::VectorXd y, GpHyperparameters hyper);

  // Log marginal likelihood of the data for theta = [log l_1..d, log s^2, log sigma_n^2] and its
  // gradient.
  static double logMarginalLikelihood(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                      const Eigen::VectorXd& theta, Eigen::VectorXd* gradient);
  static GpHyperparameters optimise(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                    const GpFitOptions& options);

  // Predictive mean and variance of a noisy observation at x (length d). Allocation-free when the
  // caller passes a workspace of size n (the number of training points; resized if smaller).
  void predict(const double* x, double& mean, double& variance, Eigen::VectorXd& workspace) const;
  // The same through Eigen's triangular solve (the reference the fast kernel is tested against).
  void predictReference(const double* x, double& mean, double& variance) const;
  // Which build of the query kernel predict() uses where the CPU allows: "avx2" or "portable".
  static const char* queryKernel();
  // This GP's predict() runs the portable kernel whatever the CPU (tests, diagnostics).
  void usePortableQueryKernel() { portableKernel_ = true; }
  void predict(const double* x, double& mean, double& variance) const;

  // Leave-one-out predictions with fixed hyperparameters (R&W eq. 5.12): mean and variance per
  // point.
  void leaveOneOut(Eigen::VectorXd& mean, Eigen::VectorXd& variance) const;
  // (K + sigma_n^2 I)^-1 b for the training points' covariance (generalised least squares on a
  // regressor, as the co-kriging's scale factor needs).
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

  int size() const { return static_cast<int>(y_.size()); }
  int dimension() const { return static_cast<int>(X_.cols()); }
  const GpHyperparameters& hyperparameters() const { return hyper_; }
  const Eigen::MatrixXd& inputs() const { return X_; }
  const Eigen::VectorXd& targets() const { return y_; }
  double logMarginalLikelihood() const { return lml_; }

 private:
  Eigen::MatrixXd X_;
  Eigen::VectorXd y_;
  GpHyperparameters hyper_;
  Eigen::MatrixXd L_;  // Cholesky factor of K + sigma_n^2 I (lower)
  // Query path (predict, src/rom/gp_query.hpp): laid out for vector arithmetic over the points.
  Eigen::MatrixXd
      scaledPoints_;       // n x d: training inputs divided by length scales (a column per input)
  Eigen::MatrixXd linv_;   // L^-1 (lower): the variance is |L^-1 k|^2, a product that
                           // vectorises where a solve is a chain of dependent dot products
  Eigen::VectorXd alpha_;  // (K + sigma_n^2 I)^-1 y
  Eigen::VectorXd invLengthScales_;
  double lml_ = 0.0;
  bool portableKernel_ = false;
};

}  // namespace annulus::rom
