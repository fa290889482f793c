// Soft-string sweep from the bit up (docs/torque-drag.md sec. 2). With u the distance upward
// from the bit: dF/du = w t_z - c f_a mu N, dT/du = f_t mu N r, N = |F dt/ds + w (e_z - t_z t)|,
// c = -1 pulling out, +1 running in; f_a, f_t the axial and tangential shares of the friction
// (the velocity ratio). Classical Runge-Kutta over each cell with the geometry at its ends and
// midpoint (RK4 in u; the torque integrates the same stage normal forces).
#include "annulus/well/torque_drag.hpp"

#include <algorithm>
#include <cmath>

#include "annulus/core/constants.hpp"

namespace annulus::well {
namespace {

struct Motion {
  double axialSign;  // c
  double axialShare;
  double tangentialShare;
};

Motion motionOf(const Operation& op, double radius_m) {
  switch (op.kind) {
    case OperationKind::PickUp:
      return {-1.0, 1.0, 0.0};
    case OperationKind::SlackOff:
    case OperationKind::Sliding:
      return {1.0, 1.0, 0.0};
    case OperationKind::RotatingOffBottom:
    case OperationKind::Drilling:
      return {0.0, 0.0, 1.0};
    case OperationKind::TrippingRotating: {
      const double v = op.tripSpeed_m_s;
      const double vt = op.rotarySpeed_rpm * 2.0 * kPi / 60.0 * radius_m;
      const double mag = std::hypot(v, vt);
      if (!(mag > 0.0)) return {0.0, 0.0, 0.0};
      return {v > 0.0 ? -1.0 : 1.0, std::abs(v) / mag, vt / mag};
    }
  }
  return {0.0, 0.0, 0.0};
}

double normalForce(double F, const StringGrid::Geometry& g, double w) {
  const double n2 = F * F * g.kk_1_m2 + 2.0 * F * w * g.kz_1_m + w * w * (1.0 - g.tz * g.tz);
  return std::sqrt(std::max(0.0, n2));
}

StationResult station(double md, double F, double T, const StringGrid::Cell& c,
                      const StringGrid::Geometry& g) {
  StationResult s{md, F, T, normalForce(F, g, c.weight_N_m), BucklingState::None, 0.0, 0.0};
  // Compression (-F) pushes along -k; it presses the string onto the low side, where its weight
  // does, when -k . (e_z - t_z t) = -k_z > 0 (a build): the curved-hole limit applies there.
  const double inc = std::acos(std::clamp(g.tz, -1.0, 1.0));
  const double kappa = std::sqrt(g.kk_1_m2);
  const BucklingLimits l =
      -g.kz_1_m > 0.0
          ? curvedHoleLimits(c.bendingStiffness_Nm2, c.weight_N_m, inc, c.radialClearance_m, kappa)
          : straightHoleLimits(c.bendingStiffness_Nm2, c.weight_N_m, inc, c.radialClearance_m);
  s.sinusoidalLimit_N = l.sinusoidal_N;
  s.helicalLimit_N = l.helical_N;
  s.buckling = classify(F, l);
  return s;
}

// One RK4 step over cell c from its bottom to its top: F and T at the bottom in, at the top out.
inline void rk4Step(const StringGrid::Cell& c, const Operation& op, double& F, double& T) {
  const Motion m = motionOf(op, c.torqueRadius_m);
  const double w = c.weight_N_m, h = c.length_m;
  const double own = c.cased ? op.casedFriction : op.openFriction;
  const double mu = op.friction >= 0.0 ? op.friction : own >= 0.0 ? own : c.friction;
  const double axial = -m.axialSign * m.axialShare * mu;
  double tors = m.tangentialShare * mu * c.torqueRadius_m;
  if (op.torqueInterval) {
    const double mid = c.topMd_m + 0.5 * h;
    const auto& iv = *op.torqueInterval;
    if (mid > iv.topMd_m && mid < iv.bottomMd_m) tors = 0.0;
  }
  const double n1 = normalForce(F, c.bottom, w);
  const double k1 = w * c.bottom.tz + axial * n1;
  const double n2 = normalForce(F + 0.5 * h * k1, c.mid, w);
  const double k2 = w * c.mid.tz + axial * n2;
  const double n3 = normalForce(F + 0.5 * h * k2, c.mid, w);
  const double k3 = w * c.mid.tz + axial * n3;
  const double n4 = normalForce(F + h * k3, c.top, w);
  const double k4 = w * c.top.tz + axial * n4;
  F += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  T += h / 6.0 * tors * (n1 + 2.0 * n2 + 2.0 * n3 + n4);
  // The interval's own torque joins at its top node.
  if (op.torqueInterval && m.tangentialShare > 0.0 &&
      std::abs(c.topMd_m - op.torqueInterval->topMd_m) < 1e-6)
    T += op.torqueInterval->torque_Nm;
}

double bitTorque(const Operation& op) {
  return op.kind == OperationKind::Drilling ? op.bitTorque_Nm : 0.0;
}

std::vector<BuckledInterval> buckledIntervals(const std::vector<StationResult>& st) {
  std::vector<BuckledInterval> out;
  for (std::size_t i = 0; i < st.size(); ++i) {
    if (st[i].buckling == BucklingState::None) continue;
    const bool extend = !out.empty() && i > 0 && st[i - 1].buckling != BucklingState::None;
    if (!extend) out.push_back({st[i].md_m, st[i].md_m, st[i].buckling});
    out.back().bottomMd_m = st[i].md_m;
    if (st[i].buckling == BucklingState::Helical) out.back().worst = BucklingState::Helical;
  }
  return out;
}

}  // namespace

OperationResult solve(const StringGrid& g, const Operation& op, bool keepStations) {
  OperationResult r;
  r.kind = op.kind;
  double F = -op.weightOnBit_N;
  double T = bitTorque(op);
  if (keepStations) r.stations.reserve(g.cells.size() + 1);
  for (std::size_t i = g.cells.size(); i-- > 0;) {
    const StringGrid::Cell& c = g.cells[i];
    if (keepStations && i + 1 == g.cells.size())
      r.stations.push_back(station(c.topMd_m + c.length_m, F, T, c, c.bottom));
    rk4Step(c, op, F, T);
    if (keepStations) r.stations.push_back(station(c.topMd_m, F, T, c, c.top));
  }
  r.hookload_N = F;
  r.surfaceTorque_Nm = T;
  if (keepStations) {
    std::reverse(r.stations.begin(), r.stations.end());
    r.buckled = buckledIntervals(r.stations);
  }
  return r;
}

std::vector<OperationResult> solveSurface(const StringGrid& g, const std::vector<Operation>& ops) {
  std::vector<double> F(ops.size()), T(ops.size());
  for (std::size_t j = 0; j < ops.size(); ++j) {
    F[j] = -ops[j].weightOnBit_N;
    T[j] = bitTorque(ops[j]);
  }
  for (std::size_t i = g.cells.size(); i-- > 0;)
    for (std::size_t j = 0; j < ops.size(); ++j) rk4Step(g.cells[i], ops[j], F[j], T[j]);
  std::vector<OperationResult> out(ops.size());
  for (std::size_t j = 0; j < ops.size(); ++j) {
    out[j].kind = ops[j].kind;
    out[j].hookload_N = F[j];
    out[j].surfaceTorque_Nm = T[j];
  }
  return out;
}

}  // namespace annulus::well
