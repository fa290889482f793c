#include "annulus/structure/contact.hpp"

#include <cmath>

namespace annulus::structure {

double deviationAngle_rad(double x_m, double y_m) { return std::atan2(-x_m, -y_m); }

Vector6 contactForce(const ContactLaw& law, const Vector6& q, const Vector6& v,
                     NodeContact* detail) {
  Vector6 f = Vector6::Zero();
  if (detail) *detail = NodeContact{};
  if (!law.enabled) return f;
  const double x = q(kX), y = q(kY);
  const double r = std::hypot(x, y);
  const double delta = r - law.clearance_m;
  if (delta <= 0.0 || r == 0.0) return f;
  const double nx = x / r, ny = y / r;  // outward normal, toward the wall
  const double deltaRate = v(kX) * nx + v(kY) * ny;
  // Hertz with indentation damping, docs/physics.md sec. 3.
  double fn = law.hertzStiffness_N_m1_5 * delta * std::sqrt(delta);
  if (law.damping_N_s_m3 != 0.0) {
    const double m1 = law.dampingExponentVelocity, m2 = law.dampingExponentIndentation;
    const double rateTerm =
        m1 == 1.0 ? deltaRate : deltaRate * std::pow(std::abs(deltaRate), m1 - 1.0);
    const double indentTerm = m2 == 2.0 ? delta * delta : std::pow(delta, m2);
    fn += law.damping_N_s_m3 * rateTerm * indentTerm;
  }
  fn = std::max(fn, 0.0);
  // Circumferential unit vector t = e_z x n = (-ny, nx); the surface point R2 n moves at phi' R2 t.
  const double tx = -ny, ty = nx;
  const double slipT = v(kX) * tx + v(kY) * ty + v(kPhi) * law.outerRadius_m;
  const double slipZ = v(kZ);
  const double eps = law.slipRegularisation_m_s;
  const double scale =
      law.frictionCoefficient * fn / std::sqrt(slipT * slipT + slipZ * slipZ + eps * eps);
  const double ft = -scale * slipT, fz = -scale * slipZ;
  f(kX) = -fn * nx + ft * tx;
  f(kY) = -fn * ny + ft * ty;
  f(kZ) = fz;
  f(kPhi) = law.outerRadius_m * ft;  // (R2 n) x (ft t) = R2 ft e_z
  if (detail) {
    detail->indentation_m = delta;
    detail->normalForce_N = fn;
    detail->frictionForceTangential_N = ft;
    detail->frictionForceAxial_N = fz;
    detail->frictionTorque_Nm = law.outerRadius_m * ft;
    detail->contactAngle_rad = deviationAngle_rad(x, y);
    detail->inContact = true;
  }
  return f;
}

void contactForceJacobian(const ContactLaw& law, const Vector6& q, const Vector6& v, Matrix6& dfdq,
                          Matrix6& dfdv) {
  dfdq.setZero();
  dfdv.setZero();
  if (!law.enabled) return;
  const Eigen::Vector2d p(q(kX), q(kY)), vl(v(kX), v(kY));
  const double r = p.norm();
  const double delta = r - law.clearance_m;
  if (delta <= 0.0 || r == 0.0) return;
  const Eigen::Vector2d n = p / r, t(-n(1), n(0));
  const Eigen::Matrix2d proj = (Eigen::Matrix2d::Identity() - n * n.transpose()) / r;  // dn/dp
  Eigen::Matrix2d rot;
  rot << 0, -1, 1, 0;
  const Eigen::Matrix2d dtdp = rot * proj;
  const double deltaRate = vl.dot(n);
  // Normal force and its gradients (Hertz with indentation damping, docs/physics.md sec. 3).
  double fn = law.hertzStiffness_N_m1_5 * delta * std::sqrt(delta);
  Eigen::RowVector2d dfnDp = 1.5 * law.hertzStiffness_N_m1_5 * std::sqrt(delta) * n.transpose();
  Eigen::RowVector2d dfnDv = Eigen::RowVector2d::Zero();
  if (law.damping_N_s_m3 != 0.0) {
    const double m1 = law.dampingExponentVelocity, m2 = law.dampingExponentIndentation;
    const double absRate = std::abs(deltaRate);
    const double g = m1 == 1.0 ? deltaRate : deltaRate * std::pow(absRate, m1 - 1.0);
    const double dg = m1 == 1.0 ? 1.0 : (absRate > 0 ? m1 * std::pow(absRate, m1 - 1.0) : 0.0);
    const double dm2 = std::pow(delta, m2), ddm2 = m2 * std::pow(delta, m2 - 1.0);
    fn += law.damping_N_s_m3 * g * dm2;
    dfnDp += law.damping_N_s_m3 * (g * ddm2 * n.transpose() + dg * dm2 * (vl.transpose() * proj));
    dfnDv += law.damping_N_s_m3 * dg * dm2 * n.transpose();
  }
  if (fn <= 0.0) return;
  // Friction on the slip vector (circumferential sT, axial sZ).
  const double sT = vl.dot(t) + v(kPhi) * law.outerRadius_m, sZ = v(kZ);
  const double eps = law.slipRegularisation_m_s, mu = law.frictionCoefficient;
  const double S = std::sqrt(sT * sT + sZ * sZ + eps * eps);
  const double scale = mu * fn / S;
  // Gradients over w = (x, y | vx, vy, vz, vphi): 6 columns, positions first.
  using Row6 = Eigen::Matrix<double, 1, 6>;
  Row6 dFn = Row6::Zero(), dST = Row6::Zero(), dSZ = Row6::Zero();
  dFn.segment<2>(0) = dfnDp;
  dFn.segment<2>(2) = dfnDv;
  dST.segment<2>(0) = vl.transpose() * dtdp;
  dST.segment<2>(2) = t.transpose();
  dST(5) = law.outerRadius_m;
  dSZ(4) = 1.0;
  const Row6 dS = (sT * dST + sZ * dSZ) / S;
  const Row6 dScale = mu * dFn / S - mu * fn / (S * S) * dS;
  const double ft = -scale * sT;
  const Row6 dFt = -(dScale * sT + scale * dST);
  const Row6 dFz = -(dScale * sZ + scale * dSZ);
  // f_xy = -fn n + ft t.
  Eigen::Matrix<double, 2, 6> dFxy = -n * dFn + t * dFt;
  dFxy.block<2, 2>(0, 0) += -fn * proj + ft * dtdp;
  const int cols[6] = {kX, kY, kX, kY, kZ, kPhi};
  for (int c = 0; c < 6; ++c) {
    Matrix6& target = c < 2 ? dfdq : dfdv;
    target(kX, cols[c]) += dFxy(0, c);
    target(kY, cols[c]) += dFxy(1, c);
    target(kZ, cols[c]) += dFz(c);
    target(kPhi, cols[c]) += law.outerRadius_m * dFt(c);
  }
}

}  // namespace annulus::structure
