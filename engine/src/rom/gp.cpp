#include "annulus/rom/gp.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "annulus/rom/lbfgs.hpp"
#include "gp_query.hpp"

namespace annulus::rom {
namespace {

constexpr double kSqrt5 = 2.23606797749978969641;
constexpr double kLog2Pi = 1.83787706640934548356;

Eigen::MatrixXd kernelMatrix(const Eigen::MatrixXd& X, const Eigen::VectorXd& lengthScales,
                             double signalVariance) {
  const Eigen::Index n = X.rows();
  const Eigen::MatrixXd Xs = X.array().rowwise() / lengthScales.transpose().array();
  Eigen::MatrixXd K(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    K(i, i) = signalVariance;
    for (Eigen::Index j = 0; j < i; ++j) {
      const double r = (Xs.row(i) - Xs.row(j)).norm();
      K(i, j) = K(j, i) = matern52(r, signalVariance);
    }
  }
  return K;
}

GpHyperparameters fromTheta(const Eigen::VectorXd& theta, Eigen::Index d) {
  GpHyperparameters h;
  h.lengthScales = theta.head(d).array().exp();
  h.signalVariance = std::exp(theta(d));
  h.noiseVariance = std::exp(theta(d + 1));
  return h;
}

}  // namespace

double matern52(double r, double signalVariance) {
  const double a = kSqrt5 * r;
  return signalVariance * (1.0 + a + a * a / 3.0) * std::exp(-a);
}

GaussianProcess::GaussianProcess(Eigen::MatrixXd X, Eigen::VectorXd y, GpHyperparameters hyper)
    : X_(std::move(X)), y_(std::move(y)), hyper_(std::move(hyper)) {
  if (X_.rows() != y_.size() || X_.rows() == 0 || hyper_.lengthScales.size() != X_.cols())
    throw std::runtime_error("GaussianProcess: inconsistent data and hyperparameter sizes");
  invLengthScales_ = hyper_.lengthScales.cwiseInverse();
  scaledPoints_ = (X_.array().rowwise() * invLengthScales_.transpose().array()).matrix();
  Eigen::MatrixXd K = kernelMatrix(X_, hyper_.lengthScales, hyper_.signalVariance);
  K.diagonal().array() += hyper_.noiseVariance;
  Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("GaussianProcess: kernel matrix is not positive definite");
  L_ = llt.matrixL();
  alpha_ = llt.solve(y_);
  {
    const Eigen::Index n = L_.rows(),
                       ld = (n + 15) / 16 * 16;  // padded for the query kernel's row blocks
    linv_ = Eigen::MatrixXd::Zero(ld, n);
    linv_.topRows(n) = L_.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(n, n));
    linv_.topRows(n).triangularView<Eigen::StrictlyUpper>().setZero();
  }
  lml_ =
      -0.5 * y_.dot(alpha_) - L_.diagonal().array().log().sum() - 0.5 * double(y_.size()) * kLog2Pi;
}

double GaussianProcess::logMarginalLikelihood(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                              const Eigen::VectorXd& theta,
                                              Eigen::VectorXd* gradient) {
  const Eigen::Index n = X.rows(), d = X.cols();
  const GpHyperparameters h = fromTheta(theta, d);
  const Eigen::MatrixXd Xs = X.array().rowwise() / h.lengthScales.transpose().array();
  Eigen::MatrixXd R(n, n);  // correlation part: k / s^2
  for (Eigen::Index i = 0; i < n; ++i) {
    R(i, i) = 1.0;
    for (Eigen::Index j = 0; j < i; ++j)
      R(i, j) = R(j, i) = matern52((Xs.row(i) - Xs.row(j)).norm(), 1.0);
  }
  Eigen::MatrixXd K = h.signalVariance * R;
  K.diagonal().array() += h.noiseVariance;
  Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) {
    if (gradient) gradient->setZero(d + 2);
    return -std::numeric_limits<double>::infinity();
  }
  const Eigen::VectorXd alpha = llt.solve(y);
  const Eigen::MatrixXd Lm = llt.matrixL();
  const double lml =
      -0.5 * y.dot(alpha) - Lm.diagonal().array().log().sum() - 0.5 * double(n) * kLog2Pi;
  if (gradient) {
    // dLML/dtheta = 1/2 tr((alpha alpha^T - K^-1) dK/dtheta) (R&W eq. 5.9).
    const Eigen::MatrixXd W =
        alpha * alpha.transpose() - llt.solve(Eigen::MatrixXd::Identity(n, n));
    gradient->resize(d + 2);
    for (Eigen::Index k = 0; k < d; ++k) {
      // d k / d log l_k = s^2 (5/3) (1 + sqrt5 r) exp(-sqrt5 r) (dx_k / l_k)^2.
      double acc = 0.0;
      for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < i; ++j) {
          const double r = (Xs.row(i) - Xs.row(j)).norm();
          const double dk = Xs(i, k) - Xs(j, k);
          acc += 2.0 * W(i, j) * h.signalVariance * (5.0 / 3.0) * (1.0 + kSqrt5 * r) *
                 std::exp(-kSqrt5 * r) * dk * dk;
        }
      (*gradient)(k) = 0.5 * acc;
    }
    (*gradient)(d) = 0.5 * (W.array() * (h.signalVariance * R).array()).sum();
    (*gradient)(d + 1) = 0.5 * h.noiseVariance * W.trace();
  }
  return lml;
}

GpHyperparameters GaussianProcess::optimise(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                            const GpFitOptions& o) {
  const Eigen::Index d = X.cols();
  Eigen::VectorXd lo(d + 2), hi(d + 2);
  lo.head(d).setConstant(std::log(o.minLengthScale));
  hi.head(d).setConstant(std::log(o.maxLengthScale));
  lo(d) = std::log(o.minSignalVariance);
  hi(d) = std::log(o.maxSignalVariance);
  lo(d + 1) = std::log(o.minNoiseVariance);
  hi(d + 1) = std::log(o.maxNoiseVariance);
  // Negative LML plus a quadratic penalty outside the box (keeps the optimiser unconstrained and
  // the length scales of irrelevant inputs from running to infinity).
  const Objective objective = [&](const Eigen::VectorXd& th, Eigen::VectorXd& g) {
    double v = -logMarginalLikelihood(X, y, th, &g);
    g = -g;
    for (Eigen::Index i = 0; i < th.size(); ++i) {
      constexpr double kPenalty = 10.0;
      if (th(i) > hi(i)) {
        v += kPenalty * (th(i) - hi(i)) * (th(i) - hi(i));
        g(i) += 2.0 * kPenalty * (th(i) - hi(i));
      } else if (th(i) < lo(i)) {
        v += kPenalty * (lo(i) - th(i)) * (lo(i) - th(i));
        g(i) -= 2.0 * kPenalty * (lo(i) - th(i));
      }
    }
    return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
  };
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  LbfgsOptions lo_opt;
  lo_opt.maxIterations = o.maxIterations;
  Eigen::VectorXd best;
  double bestValue = std::numeric_limits<double>::infinity();
  for (int s = 0; s < std::max(1, o.starts); ++s) {
    Eigen::VectorXd th0(d + 2);
    if (s == 0) {
      // Default guess: unit length scales on normalised inputs, unit signal, small noise.
      th0.head(d).setConstant(std::log(std::sqrt(double(d))));
      th0(d) = 0.0;
      th0(d + 1) = std::log(1e-4);
    } else {
      for (Eigen::Index i = 0; i < d + 2; ++i) th0(i) = lo(i) + unit(rng) * (hi(i) - lo(i));
      th0(d + 1) = std::min(th0(d + 1), std::log(1e-2));
    }
    const LbfgsResult r = minimiseLbfgs(objective, th0, lo_opt);
    if (std::isfinite(r.value) && r.value < bestValue) {
      bestValue = r.value;
      best = r.x;
    }
  }
  if (best.size() == 0)
    throw std::runtime_error("GP hyperparameter optimisation failed at every start");
  best = best.cwiseMax(lo).cwiseMin(hi);
  return fromTheta(best, d);
}

namespace {
detail::GpQueryFn queryFn() {  // chosen once, on first use (never during static initialisation)
  static const detail::GpQueryFn fn =
      detail::gpQueryAvx2Usable() ? detail::gpQueryAvx2 : detail::gpQueryPortable;
  return fn;
}
}  // namespace

const char* GaussianProcess::queryKernel() {
  return queryFn() == detail::gpQueryAvx2 ? "avx2" : "portable";
}

void GaussianProcess::predict(const double* x, double& mean, double& variance,
                              Eigen::VectorXd& workspace) const {
  const Eigen::Index n = scaledPoints_.rows();
  if (workspace.size() < n) workspace.resize(n);
  detail::GpQueryData g;
  g.points = scaledPoints_.data();
  g.invLengthScales = invLengthScales_.data();
  g.alpha = alpha_.data();
  g.linv = linv_.data();
  g.ld = static_cast<int>(linv_.rows());
  g.n = static_cast<int>(n);
  g.d = static_cast<int>(scaledPoints_.cols());
  g.signalVariance = hyper_.signalVariance;
  g.noiseVariance = hyper_.noiseVariance;
  (portableKernel_ ? detail::gpQueryPortable : queryFn())(g, x, workspace.data(), mean, variance);
}

void GaussianProcess::predictReference(const double* x, double& mean, double& variance) const {
  const Eigen::Index n = scaledPoints_.rows(), d = scaledPoints_.cols();
  Eigen::VectorXd k(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double r2 = 0.0;
    for (Eigen::Index j = 0; j < d; ++j) {
      const double t = x[j] * invLengthScales_(j) - scaledPoints_(i, j);
      r2 += t * t;
    }
    k(i) = matern52(std::sqrt(r2), hyper_.signalVariance);
  }
  mean = k.dot(alpha_);
  L_.triangularView<Eigen::Lower>().solveInPlace(k);
  variance = std::max(0.0, hyper_.signalVariance - k.squaredNorm()) + hyper_.noiseVariance;
}

void GaussianProcess::predict(const double* x, double& mean, double& variance) const {
  Eigen::VectorXd ws;
  predict(x, mean, variance, ws);
}

void GaussianProcess::leaveOneOut(Eigen::VectorXd& mean, Eigen::VectorXd& variance) const {
  const Eigen::Index n = y_.size();
  const Eigen::MatrixXd Linv =
      L_.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::VectorXd diagInv = Linv.colwise().squaredNorm().transpose();  // diag of K^-1
  mean = y_.array() - alpha_.array() / diagInv.array();
  variance = diagInv.cwiseInverse();
}

Eigen::VectorXd GaussianProcess::solve(const Eigen::VectorXd& b) const {
  Eigen::VectorXd v = L_.triangularView<Eigen::Lower>().solve(b);
  L_.triangularView<Eigen::Lower>().transpose().solveInPlace(v);
  return v;
}

}  // namespace annulus::rom
