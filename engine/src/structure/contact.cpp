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
  // Hertz with indentation damping, PHYSICS.md sec. 3.
  double fn = law.hertzStiffness_N_m1_5 * delta * std::sqrt(delta);
  if (law.damping_N_s_m3 != 0.0) {
    const double m1 = law.dampingExponentVelocity, m2 = law.dampingExponentIndentation;
    const double rateTerm = m1 == 1.0 ? deltaRate : deltaRate * std::pow(std::abs(deltaRate), m1 - 1.0);
    const double indentTerm = m2 == 2.0 ? delta * delta : std::pow(delta, m2);
    fn += law.damping_N_s_m3 * rateTerm * indentTerm;
  }
  fn = std::max(fn, 0.0);
  // Circumferential unit vector t = e_z x n = (-ny, nx); the surface point R2 n moves at phi' R2 t.
  const double tx = -ny, ty = nx;
  const double slipT = v(kX) * tx + v(kY) * ty + v(kPhi) * law.outerRadius_m;
  const double slipZ = v(kZ);
  const double eps = law.slipRegularisation_m_s;
  const double scale = law.frictionCoefficient * fn / std::sqrt(slipT * slipT + slipZ * slipZ + eps * eps);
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

}  // namespace annulus::structure
