#include "annulus/rom/cokriging.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace annulus::rom {
namespace {

// The coarse GP's posterior mean and variance at every row of X.
void coarseAt(const GaussianProcess& coarse, const Eigen::MatrixXd& X, Eigen::VectorXd& mean,
              Eigen::VectorXd& variance) {
  mean.resize(X.rows());
  variance.resize(X.rows());
  Eigen::VectorXd ws;
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const Eigen::VectorXd x = X.row(i).transpose();
    coarse.predict(x.data(), mean(i), variance(i), ws);
  }
}

struct Candidate {
  Eigen::Vector2d coef = Eigen::Vector2d::Zero();  // rho, beta
  GpHyperparameters hyper;
  double lml = -INFINITY;
};

Eigen::VectorXd residual(const Eigen::VectorXd& y, const Eigen::VectorXd& z,
                         const Eigen::Vector2d& coef) {
  return y - coef(0) * z - Eigen::VectorXd::Constant(y.size(), coef(1));
}

double likelihood(const Eigen::MatrixXd& X, const Eigen::VectorXd& r, const GpHyperparameters& h) {
  try {
    return GaussianProcess(X, r, h).logMarginalLikelihood();
  } catch (const std::runtime_error&) {
    return -INFINITY;
  }
}

// GLS coefficients of y on [z, 1] under the covariance of hyperparameters h; `fallback` when the
// normal equations are singular (z constant over the fine points).
Eigen::Vector2d gls(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Eigen::VectorXd& z,
                    const GpHyperparameters& h, const Eigen::Vector2d& fallback) {
  const GaussianProcess g(X, y, h);
  Eigen::MatrixXd F(y.size(), 2);
  F.col(0) = z;
  F.col(1).setOnes();
  Eigen::MatrixXd KinvF(y.size(), 2);
  KinvF.col(0) = g.solve(F.col(0));
  KinvF.col(1) = g.solve(F.col(1));
  const Eigen::Matrix2d A = F.transpose() * KinvF;
  const Eigen::Vector2d b = KinvF.transpose() * y;
  if (!(std::abs(A.determinant()) > 1e-12 * A.cwiseAbs().maxCoeff() * A.cwiseAbs().maxCoeff()))
    return fallback;
  const Eigen::Vector2d c = A.ldlt().solve(b);
  return c.allFinite() ? c : fallback;
}

// Ordinary least squares as the starting point (rho 1, beta the mean offset when singular).
Eigen::Vector2d ols(const Eigen::VectorXd& y, const Eigen::VectorXd& z) {
  const double zm = z.mean(), ym = y.mean();
  const double szz = (z.array() - zm).square().sum();
  if (!(szz > 1e-12 * (1.0 + z.squaredNorm()))) return {1.0, ym - zm};
  const double rho = ((z.array() - zm) * (y.array() - ym)).sum() / szz;
  return {rho, ym - rho * zm};
}

}  // namespace

CoKriging::CoKriging(GaussianProcess coarse, Eigen::MatrixXd X, Eigen::VectorXd y,
                     CoKrigingParameters p)
    : coarse_(std::move(coarse)), p_(std::move(p)) {
  if (X.rows() != y.size() || X.rows() == 0 || X.cols() != coarse_.dimension())
    throw std::runtime_error("CoKriging: fine data do not match the coarse level's inputs");
  coarseAt(coarse_, X, coarseMean_, coarseVariance_);
  const Eigen::VectorXd r = residual(y, coarseMean_, {p_.rho, p_.beta});
  delta_ = GaussianProcess(std::move(X), r, p_.delta);
}

namespace {

// From a start (rho0, beta0): alternate the GLS coefficients for fixed hyperparameters with the
// hyperparameter optimisation for fixed coefficients until the likelihood stops rising.
Candidate alternate(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Eigen::VectorXd& z,
                    const Eigen::Vector2d& start, const GpFitOptions& o) {
  Candidate best;
  best.coef = start;
  best.hyper = GaussianProcess::optimise(X, residual(y, z, best.coef), o);
  best.lml = likelihood(X, residual(y, z, best.coef), best.hyper);
  constexpr int kMaxRounds = 20;
  for (int round = 0; round < kMaxRounds; ++round) {
    Candidate next;
    next.coef = gls(X, y, z, best.hyper, best.coef);  // best for best.hyper: LML cannot drop
    next.hyper = best.hyper;
    next.lml = likelihood(X, residual(y, z, next.coef), next.hyper);
    const GpHyperparameters h = GaussianProcess::optimise(X, residual(y, z, next.coef), o);
    if (const double l = likelihood(X, residual(y, z, next.coef), h); l > next.lml) {
      next.hyper = h;
      next.lml = l;
    }
    const bool rose = next.lml > best.lml + 1e-9 * (1.0 + std::abs(best.lml));
    if (next.lml >= best.lml) best = next;
    if (!rose) break;
  }
  return best;
}

}  // namespace

CoKrigingParameters CoKriging::fit(const GaussianProcess& coarse, const Eigen::MatrixXd& X,
                                   const Eigen::VectorXd& y, const GpFitOptions& o) {
  if (X.rows() != y.size() || X.rows() == 0 || X.cols() != coarse.dimension())
    throw std::runtime_error("CoKriging: fine data do not match the coarse level's inputs");
  Eigen::VectorXd z, zVar;
  coarseAt(coarse, X, z, zVar);
  // The likelihood in rho can have several maxima (on the Forrester case one near 1, where delta
  // takes the fine level's wiggles, and the global one at 2, where delta is a ramp), so the
  // alternation starts from least squares and from rho = -1, -0.5, .., 4: both levels share the
  // coarse level's normalisation, so rho is a ratio of spreads, and the best start is kept.
  std::vector<Eigen::Vector2d> starts = {ols(y, z)};
  for (int k = -2; k <= 8; ++k) {
    const double rho = 0.5 * k;
    starts.push_back({rho, (y - rho * z).mean()});
  }
  Candidate best;
  for (const Eigen::Vector2d& s : starts) {
    Candidate c = alternate(X, y, z, s, o);
    if (c.lml > best.lml) best = std::move(c);
  }
  if (!std::isfinite(best.lml))
    throw std::runtime_error("CoKriging: no finite likelihood for the fine level");
  CoKrigingParameters p;
  p.rho = best.coef(0);
  p.beta = best.coef(1);
  p.delta = best.hyper;
  return p;
}

void CoKriging::predict(const double* x, double& mean, double& variance,
                        Eigen::VectorXd& workspace) const {
  double mc = 0, vc = 0, md = 0, vd = 0;
  coarse_.predict(x, mc, vc, workspace);
  delta_.predict(x, md, vd, workspace);
  mean = p_.rho * mc + p_.beta + md;
  variance = p_.rho * p_.rho * vc + vd;
}

void CoKriging::predict(const double* x, double& mean, double& variance) const {
  Eigen::VectorXd ws;
  predict(x, mean, variance, ws);
}

void CoKriging::leaveOneOut(Eigen::VectorXd& mean, Eigen::VectorXd& variance) const {
  Eigen::VectorXd dm, dv;
  delta_.leaveOneOut(dm, dv);
  mean = p_.rho * coarseMean_.array() + p_.beta + dm.array();
  variance = p_.rho * p_.rho * coarseVariance_.array() + dv.array();
}

}  // namespace annulus::rom
