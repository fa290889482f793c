// Bounded Gauss-Newton (Levenberg-Marquardt damped, projected onto the box) for the cased and
// open-hole friction coefficients (friction_calibration.hpp; docs/torque-drag.md sec. 8).
#include "annulus/well/friction_calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace annulus::well {
namespace {

struct Problem {
  const std::vector<SurfaceMeasurement>& m;
  std::vector<StringGrid> grids;
  const FrictionCalibrationOptions& o;

  // Weighted residuals (model - measured) / sigma at (cased, open).
  Eigen::VectorXd residuals(const Eigen::Vector2d& mu) const {
    std::vector<double> r;
    for (std::size_t i = 0; i < m.size(); ++i) {
      Operation op;
      op.casedFriction = mu[0];
      op.openFriction = mu[1];
      op.torqueInterval = m[i].section;
      auto add = [&](OperationKind k, const std::optional<double>& v, bool torque) {
        if (!v) return;
        op.kind = k;
        const OperationResult res = solve(grids[i], op, false);
        r.push_back(torque ? (res.surfaceTorque_Nm - *v) / o.torqueSigma_Nm
                           : (res.hookload_N - *v) / o.hookloadSigma_N);
      };
      add(OperationKind::PickUp, m[i].pickUpHookload_N, false);
      add(OperationKind::SlackOff, m[i].slackOffHookload_N, false);
      const bool drilling = m[i].weightOnBit_N > 0.0 || m[i].bitTorque_Nm > 0.0;
      op.weightOnBit_N = m[i].weightOnBit_N;
      op.bitTorque_Nm = m[i].bitTorque_Nm;
      add(drilling ? OperationKind::Drilling : OperationKind::RotatingOffBottom,
          m[i].rotatingTorque_Nm, true);
    }
    return Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  }

  // Central differences; a coefficient whose cells the string never reaches has a zero column.
  Eigen::MatrixX2d jacobian(const Eigen::Vector2d& mu) const {
    constexpr double h = 1e-6;
    Eigen::MatrixX2d J(residuals(mu).size(), 2);
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d a = mu, b = mu;
      a[k] += h;
      b[k] -= h;
      J.col(k) = (residuals(a) - residuals(b)) / (2 * h);
    }
    return J;
  }
};

void checkInputs(const Well& w, const std::vector<SurfaceMeasurement>& m) {
  if (m.empty()) throw InputError("measurements", "no measurement given; need at least one");
  ProblemList pr;
  const double hole_m = std::min(w.holeBottom_m(), w.survey.back().md_m);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const std::string p = "measurements[" + std::to_string(i) + "]";
    pr.requireRange(p + ".bit_depth_m", m[i].bitDepth_m, 0.0, hole_m, "m", true);
    if (!m[i].pickUpHookload_N && !m[i].slackOffHookload_N && !m[i].rotatingTorque_Nm)
      pr.add(p, "no pick-up, slack-off or rotating torque figure given");
    for (const auto* v :
         {&m[i].pickUpHookload_N, &m[i].slackOffHookload_N, &m[i].rotatingTorque_Nm})
      if (*v) pr.requireFinite(p, **v);
  }
  pr.throwIfAny();
}

}  // namespace

FrictionCalibration calibrateFriction(const Well& w, const std::vector<SurfaceMeasurement>& m,
                                      const FrictionCalibrationOptions& o) {
  checkInputs(w, m);
  const Trajectory path(w.survey);
  Problem pb{m, {}, o};
  for (const SurfaceMeasurement& s : m) {
    TorqueDragOptions td = o.torqueDrag;
    if (s.section) td.extraBreakpoints_m.push_back(s.section->topMd_m);
    pb.grids.push_back(buildGrid(w, path, s.bitDepth_m, td));
  }
  // Start from the well's own coefficients (the first cased and open sections).
  Eigen::Vector2d mu(0.2, 0.3);
  for (auto it = w.holeSections.rbegin(); it != w.holeSections.rend(); ++it)
    mu[it->cased ? 0 : 1] = it->frictionCoefficient;
  mu = mu.cwiseMax(o.lowerBound).cwiseMin(o.upperBound);
  const Eigen::Vector2d start = mu;
  FrictionCalibration out;
  Eigen::MatrixX2d J = pb.jacobian(mu);
  const bool ident[2] = {o.fitCased && J.col(0).norm() > 1e-9, o.fitOpen && J.col(1).norm() > 1e-9};
  double lambda = 1e-3;
  Eigen::VectorXd r = pb.residuals(mu);
  for (out.iterations = 0; out.iterations < o.maxIterations; ++out.iterations) {
    Eigen::Matrix2d A = J.transpose() * J;
    Eigen::Vector2d g = J.transpose() * r;
    for (int k = 0; k < 2; ++k)
      if (!ident[k]) A.row(k).setZero(), A.col(k).setZero(), A(k, k) = 1.0, g[k] = 0.0;
    const Eigen::Matrix2d D = A.diagonal().asDiagonal();
    const Eigen::Vector2d step = -(A + lambda * D).ldlt().solve(g);
    const Eigen::Vector2d next = (mu + step).cwiseMax(o.lowerBound).cwiseMin(o.upperBound);
    const Eigen::VectorXd rn = pb.residuals(next);
    if (rn.squaredNorm() < r.squaredNorm()) {
      const bool small = (next - mu).norm() < 1e-10;
      mu = next, r = rn, lambda = std::max(1e-9, lambda / 10);
      J = pb.jacobian(mu);
      if (small) break;
    } else {
      lambda *= 10;
      if (lambda > 1e9) break;
    }
  }
  Eigen::Matrix2d A = J.transpose() * J;
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 2; ++k)
    if (!ident[k]) A.row(k).setZero(), A.col(k).setZero(), A(k, k) = 1.0;
  // Fewer independent figures than coefficients (one hookload for both): no finite sigma.
  const bool separable = std::abs(A.determinant()) > 1e-10 * std::abs(A(0, 0) * A(1, 1));
  const Eigen::Matrix2d cov =
      separable ? Eigen::Matrix2d(A.inverse()) : Eigen::Matrix2d::Constant(inf);
  out.cased = ident[0] ? mu[0] : start[0];
  out.open = ident[1] ? mu[1] : start[1];
  out.casedIdentifiable = ident[0];
  out.openIdentifiable = ident[1];
  out.casedSigma = ident[0] ? std::sqrt(cov(0, 0)) : inf;
  out.openSigma = ident[1] ? std::sqrt(cov(1, 1)) : inf;
  out.casedAtBound = ident[0] && (mu[0] <= o.lowerBound || mu[0] >= o.upperBound);
  out.openAtBound = ident[1] && (mu[1] <= o.lowerBound || mu[1] >= o.upperBound);
  out.residuals = static_cast<int>(r.size());
  out.rmsNormalisedResidual = std::sqrt(r.squaredNorm() / std::max<Eigen::Index>(1, r.size()));
  return out;
}

}  // namespace annulus::well
