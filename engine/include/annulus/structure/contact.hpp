#pragma once
// String-wellbore contact at one node: Hertz with indentation damping and regularised Coulomb
// friction (docs/physics.md sec. 3).
#include "annulus/structure/beam_element.hpp"

namespace annulus::structure {

struct NodeContact {
  double indentation_m = 0;              // delta = |r| - (R1 - R2) when positive, else 0
  double normalForce_N = 0;              // f_n >= 0 (pushes the string back toward the axis)
  double frictionForceTangential_N = 0;  // along t = e_z x n (circumferential)
  double frictionForceAxial_N = 0;       // along +z
  double frictionTorque_Nm = 0;          // moment of friction about +z on the string (R2 f_t)
  double contactAngle_rad =
      0;  // direction of the contact point, atan2(x, -y) convention of Deviation
  bool inContact = false;
};

// Generalised nodal force (x, y, z, sx, sy, phi) that the wall applies to a node whose centre is
// at (q[kX], q[kY]) with velocities v; `detail` (optional) receives the contact quantities.
//  - normal: f_n = K d^1.5 + C d' |d'|^(m1-1) d^m2, clipped at 0 (no adhesion);
//  - slip velocity of the contact point: tangential v.t + phi' R2, axial z';
//  - friction: -mu f_n s / sqrt(|s|^2 + eps^2) (regularised Coulomb on the slip vector).
Vector6 contactForce(const ContactLaw& law, const Vector6& q, const Vector6& v,
                     NodeContact* detail = nullptr);

// Analytic derivatives of contactForce with respect to q and v (zero out of contact); the
// tangent is non-symmetric (friction) and block-diagonal (one node).
void contactForceJacobian(const ContactLaw& law, const Vector6& q, const Vector6& v, Matrix6& dfdq,
                          Matrix6& dfdv);

// Deviation angle (docs/interfaces.md): from the downward vertical to the line hole centre ->
// string centre, positive to the right looking downhole. With x pointing left looking downhole (see
// model.hpp), right is -x: angle = atan2(-x, -y).
double deviationAngle_rad(double x_m, double y_m);

}  // namespace annulus::structure
