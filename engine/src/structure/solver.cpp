#include "annulus/structure/solver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace annulus::structure {

StructureSolver::StructureSolver(StructureModel model, SolverOptions options)
    : model_(std::move(model)),
      options_(options),
      alpha_(GeneralizedAlpha::fromRhoInfinity(options.rhoInfinity)) {
  const int n = model_.nodes;
  if (n < 1 || static_cast<int>(model_.elements.size()) != n - 1)
    throw std::invalid_argument("StructureSolver: model needs nodes >= 1 and nodes - 1 elements");
  fixed_ = constrainedDofs(model_);
  isFixed_.assign(model_.dofs(), 0);
  for (int j : fixed_) isFixed_[j] = 1;

  massBlocks_ = assembleBlocks(model_, [](const BeamSection& e) { return elementMass(e, true); });
  for (const NodalMass& nm : model_.nodalMasses) {
    Matrix6& d = massBlocks_.diag[nm.node];
    d(kX, kX) += nm.mass_kg;
    d(kY, kY) += nm.mass_kg;
    d(kZ, kZ) += nm.mass_kg;
    d(kPhi, kPhi) += nm.polarInertia_kg_m2;
  }
  stiffnessBlocks_ = assembleBlocks(model_, [](const BeamSection& e) {
    return Matrix12(elementStiffness(e) + elementGeometricStiffness(e, e.axialForce_N));
  });
  lumpedMass_ = lumpedMass(model_);
  lateralDamping_ = Eigen::VectorXd::Zero(model_.dofs());
  nodalPolarInertia_ = Eigen::VectorXd::Zero(n);
  gravity_ = Eigen::VectorXd::Zero(model_.dofs());
  for (int i = 0; i < n; ++i) {
    lateralDamping_(6 * i + kX) = model_.lateralDampingRate_1_s * lumpedMass_(6 * i + kX);
    lateralDamping_(6 * i + kY) = model_.lateralDampingRate_1_s * lumpedMass_(6 * i + kY);
    nodalPolarInertia_(i) = lumpedMass_(6 * i + kPhi);
    const double l = model_.nodeTributaryLength_m(i);
    gravity_(6 * i + kY) = -model_.lateralWeight_N_m * l;
    gravity_(6 * i + kZ) = model_.axialWeight_N_m * l;
  }
  gravity_(6 * model_.driveNode + kZ) += model_.topAxialForce_N;
  userLoads_ = Eigen::VectorXd::Zero(model_.dofs());
  s_.q = Eigen::VectorXd::Zero(model_.dofs());
  s_.v = Eigen::VectorXd::Zero(model_.dofs());
  s_.a = Eigen::VectorXd::Zero(model_.dofs());
  contacts_.assign(n, NodeContact{});
  prescribe(0.0, s_.q);
  computeInitialAcceleration();
  updateOutputs();
}

void StructureSolver::setExternalNodalLoads(const Eigen::VectorXd& loads) {
  if (loads.size() != model_.dofs())
    throw std::invalid_argument("setExternalNodalLoads: expected 6 entries per node");
  userLoads_ = loads;
}

void StructureSolver::setNodalLateralDamping(std::vector<Eigen::Matrix2d> damping) {
  if (!damping.empty() && static_cast<int>(damping.size()) != model_.nodes)
    throw std::invalid_argument("setNodalLateralDamping: expected one 2x2 matrix per node");
  nodalDamping_ = std::move(damping);
}

Eigen::Vector3d StructureSolver::nodePosition_m(int node) const {
  double z = 0;
  for (int e = 0; e < node; ++e) z += model_.elements[e].length_m;
  return {s_.q(6 * node + kX), s_.q(6 * node + kY), z + s_.q(6 * node + kZ)};
}

// ---------------------------------------------------------------------------------------------
// Forces

Vector6 StructureSolver::nodalForce(int node, const Vector6& q, const Vector6& v) const {
  Vector6 f = contactForce(model_.contact, q, v);
  if (model_.gyroscopic) {
    // Gyroscopic moments of the spinning section on the bending slopes: skew-symmetric in the
    // slope rates, scaled by the nodal polar inertia and the spin rate (no work, whirl splitting).
    const double h = nodalPolarInertia_(node) * v(kPhi);
    f(kSlopeX) -= h * v(kSlopeY);
    f(kSlopeY) += h * v(kSlopeX);
  }
  if (node == model_.bitNode() && model_.bit.frictionCoefficient > 0 &&
      model_.bit.weightOnBit_N > 0) {
    // Bit-rock friction: uniform pressure on a flat face, T = 2/3 mu W R, regularised in spin.
    const double tBit = 2.0 / 3.0 * model_.bit.frictionCoefficient * model_.bit.weightOnBit_N *
                        model_.bit.faceRadius_m;
    const double eps = model_.contact.slipRegularisation_m_s / model_.bit.faceRadius_m;
    f(kPhi) -= tBit * v(kPhi) / std::sqrt(v(kPhi) * v(kPhi) + eps * eps);
  }
  if (node == model_.driveNode && model_.drive.sealTorque_Nm > 0) {
    const double eps = model_.contact.slipRegularisation_m_s / model_.contact.outerRadius_m;
    f(kPhi) -= model_.drive.sealTorque_Nm * v(kPhi) / std::sqrt(v(kPhi) * v(kPhi) + eps * eps);
  }
  return f;
}

Eigen::VectorXd StructureSolver::internalForce(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                               std::vector<NodalTangent>* tangents) const {
  Eigen::VectorXd f = stiffnessBlocks_.multiply(q);
  f.array() += lateralDamping_.array() * v.array();
  const int n = model_.nodes;
  if (tangents) {
    tangents->resize(n);
    for (NodalTangent& t : *tangents) {
      t.dq.setZero();
      t.dv.setZero();
    }
  }
  const ContactLaw& law = model_.contact;
  for (int i = 0; i < n; ++i) {
    const Vector6 qi = q.segment<6>(6 * i), vi = v.segment<6>(6 * i);
    const Vector6 fi = nodalForce(i, qi, vi);
    f.segment<6>(6 * i) -= fi;
    if (!nodalDamping_.empty()) f.segment<2>(6 * i + kX) += nodalDamping_[i] * vi.segment<2>(kX);
    if (!tangents) continue;
    NodalTangent& t = (*tangents)[i];
    if (!nodalDamping_.empty()) t.dv.block<2, 2>(kX, kX) += nodalDamping_[i];
    if (law.enabled) {
      Matrix6 dq, dv;
      contactForceJacobian(law, qi, vi, dq, dv);
      t.dq -= dq;
      t.dv -= dv;
    }
    if (model_.gyroscopic) {
      const double jp = nodalPolarInertia_(i);
      t.dv(kSlopeX, kSlopeY) += jp * vi(kPhi);
      t.dv(kSlopeY, kSlopeX) -= jp * vi(kPhi);
      t.dv(kSlopeX, kPhi) += jp * vi(kSlopeY);
      t.dv(kSlopeY, kPhi) -= jp * vi(kSlopeX);
    }
    auto spinDrag = [&](double torque_Nm, double eps) {
      const double w = vi(kPhi);
      t.dv(kPhi, kPhi) += torque_Nm * eps * eps / std::pow(w * w + eps * eps, 1.5);
    };
    if (i == model_.bitNode() && model_.bit.frictionCoefficient > 0 && model_.bit.weightOnBit_N > 0)
      spinDrag(2.0 / 3.0 * model_.bit.frictionCoefficient * model_.bit.weightOnBit_N *
                   model_.bit.faceRadius_m,
               law.slipRegularisation_m_s / model_.bit.faceRadius_m);
    if (i == model_.driveNode && model_.drive.sealTorque_Nm > 0)
      spinDrag(model_.drive.sealTorque_Nm, law.slipRegularisation_m_s / law.outerRadius_m);
  }
  return f;
}

Eigen::VectorXd StructureSolver::externalForce(double t_s) const {
  Eigen::VectorXd f = gravity_ + userLoads_;
  if (model_.drive.mode == DriveMode::PrescribedTorque) {
    (void)t_s;
    f(6 * model_.driveNode + kPhi) += model_.drive.torque_Nm;
  }
  return f;
}

void StructureSolver::prescribe(double t_s, Eigen::VectorXd& q) const {
  for (const DofConstraint& c : model_.constraints) {
    const int j = 6 * c.node + c.dof;
    if (c.kind == DofConstraint::Kind::Fixed)
      q(j) = c.value;
    else if (model_.drive.mode == DriveMode::PrescribedSpeed)
      q(j) = drivePhi_rad(model_.drive, t_s);
  }
}

double StructureSolver::prescribedAcceleration(int dof, double t_s) const {
  for (const DofConstraint& c : model_.constraints)
    if (6 * c.node + c.dof == dof && c.kind == DofConstraint::Kind::PrescribedSpin &&
        model_.drive.mode == DriveMode::PrescribedSpeed && model_.drive.rampTime_s > 0 &&
        t_s < model_.drive.rampTime_s)
      return model_.drive.omega_rad_s / model_.drive.rampTime_s;
  return 0.0;
}

// ---------------------------------------------------------------------------------------------
// Linear algebra

void StructureSolver::factorTangent(const BlockTridiagonal& a) {
  if (options_.linearSolver == LinearSolverPath::Recursive) {
    thomas_.factor(a);
    return;
  }
  if (!sparse_) sparse_ = std::make_shared<SparseLuSolver>();
  sparse_->factor(a.toSparse());
}

Eigen::VectorXd StructureSolver::solveFactored(const Eigen::VectorXd& b) const {
  return options_.linearSolver == LinearSolverPath::Recursive ? thomas_.solve(b)
                                                              : sparse_->solve(b);
}

Eigen::VectorXd StructureSolver::solveLinear(const BlockTridiagonal& a, const Eigen::VectorXd& b) {
  factorTangent(a);
  return solveFactored(b);
}

void StructureSolver::computeInitialAcceleration() {
  Eigen::VectorXd aPres = Eigen::VectorXd::Zero(model_.dofs());
  for (int j : fixed_) aPres(j) = prescribedAcceleration(j, s_.t_s);
  const bool explicitPath = options_.integrator == Integrator::ExplicitCentralDifference;
  Eigen::VectorXd rhs = externalForce(s_.t_s) - internalForce(s_.q, s_.v, nullptr);
  if (explicitPath) {
    for (int j = 0; j < model_.dofs(); ++j)
      s_.a(j) = isFixed_[j] ? aPres(j) : (lumpedMass_(j) > 0 ? rhs(j) / lumpedMass_(j) : 0.0);
    return;
  }
  rhs -= massBlocks_.multiply(aPres);
  BlockTridiagonal m = massBlocks_;
  for (int j : fixed_) {
    m.eliminateDof(j);
    rhs(j) = 0.0;
  }
  s_.a = solveLinear(m, rhs) + aPres;
}

BlockTridiagonal StructureSolver::effectiveTangent(double h) const {
  std::vector<NodalTangent> tan;
  internalForce(s_.q, s_.v, &tan);
  BlockTridiagonal s(model_.nodes);
  buildTangent(tan, h, s);
  return s;
}

void StructureSolver::buildTangent(const std::vector<NodalTangent>& tan, double h,
                                   BlockTridiagonal& s) const {
  const double am = alpha_.am, af = alpha_.af, gamma = alpha_.gamma, beta = alpha_.beta;
  const double cm = (1 - am) / (beta * h * h), ck = 1 - af, cc = (1 - af) * gamma / (beta * h);
  // S = (1-am)/(b h^2) M + (1-af) (K_T + g/(b h) C_T): block-tridiagonal, nodal parts on the
  // diagonal.
  for (int i = 0; i < model_.nodes; ++i) {
    s.diag[i] =
        cm * massBlocks_.diag[i] + ck * (stiffnessBlocks_.diag[i] + tan[i].dq) + cc * tan[i].dv;
    for (int k = 0; k < 2; ++k) s.diag[i](k, k) += cc * lateralDamping_(6 * i + k);
    if (i + 1 < model_.nodes) {
      s.upper[i] = cm * massBlocks_.upper[i] + ck * stiffnessBlocks_.upper[i];
      s.lower[i] = cm * massBlocks_.lower[i] + ck * stiffnessBlocks_.lower[i];
    }
  }
  for (int j : fixed_) s.eliminateDof(j);
}

// ---------------------------------------------------------------------------------------------
// Generalised-alpha (Chung & Hulbert 1993) with Newton on the end-of-step positions.

bool StructureSolver::tryGeneralizedAlpha(double h) {
  const double am = alpha_.am, af = alpha_.af, gamma = alpha_.gamma, beta = alpha_.beta;
  const double t1 = s_.t_s + h;

  const Eigen::VectorXd f0 = internalForce(s_.q, s_.v, nullptr);
  const Eigen::VectorXd fext = (1 - af) * externalForce(t1) + af * externalForce(s_.t_s);
  const Eigen::VectorXd ma0 = massBlocks_.multiply(s_.a);
  const Eigen::VectorXd qBase = s_.q + h * s_.v + h * h * (0.5 - beta) * s_.a;
  const Eigen::VectorXd vBase = s_.v + h * (1 - gamma) * s_.a;

  Eigen::VectorXd q1 = s_.q + h * s_.v + 0.5 * h * h * s_.a;
  prescribe(t1, q1);
  Eigen::VectorXd a1, v1;
  std::vector<NodalTangent>& tan = tangentBuffer_;
  BlockTridiagonal& s = tangentBlocks_;
  if (s.nodes() != model_.nodes) s = BlockTridiagonal(model_.nodes);
  // Modified Newton: the tangent is factored at the first iteration and again only when the
  // increments stop shrinking fast (ratio > 0.1), e.g. when the contact set changes.
  bool refactor = true;
  double errPrev = 0;
  for (int it = 1; it <= options_.maxNewtonIterations; ++it) {
    a1 = (q1 - qBase) / (beta * h * h);
    v1 = vBase + h * gamma * a1;
    const Eigen::VectorXd f1 = internalForce(q1, v1, refactor ? &tan : nullptr);
    Eigen::VectorXd res =
        (1 - am) * massBlocks_.multiply(a1) + am * ma0 + (1 - af) * f1 + af * f0 - fext;
    for (int j : fixed_) res(j) = 0.0;
    if (!res.allFinite()) return false;
    Eigen::VectorXd dq;
    try {
      if (refactor) {
        buildTangent(tan, h, s);
        factorTangent(s);
        ++stats_.factorizations;
      }
      dq = solveFactored(-res);
    } catch (const std::runtime_error&) {
      return false;
    }
    if (!dq.allFinite()) return false;
    q1 += dq;
    ++stats_.newtonIterations;
    double err = 0;
    for (int j = 0; j < model_.dofs(); ++j)
      err = std::max(err, std::abs(dq(j)) / (1e-3 + std::abs(q1(j))));
    if (err < options_.newtonTolerance) {
      stats_.maxNewtonIterations = std::max(stats_.maxNewtonIterations, it);
      s_.a = (q1 - qBase) / (beta * h * h);
      s_.v = vBase + h * gamma * s_.a;
      s_.q = q1;
      s_.t_s = t1;
      return true;
    }
    refactor = it > 1 && err > 0.1 * errPrev;
    errPrev = err;
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Explicit central difference (leapfrog), lumped mass: the benchmark's baseline.

void StructureSolver::stepExplicit(double h) {
  // State: s_.q = q_n, vHalf = s_.v{n-1/2} kept in s_.v between steps, s_.a = s_.a{n-1}.
  if (!s_.haveExplicitHalfVelocity) {
    s_.v -= 0.5 * h * s_.a;
    s_.haveExplicitHalfVelocity = true;
  }
  const Eigen::VectorXd vEstimate = s_.v + 0.5 * h * s_.a;
  const Eigen::VectorXd rhs = externalForce(s_.t_s) - internalForce(s_.q, vEstimate, nullptr);
  for (int j = 0; j < model_.dofs(); ++j)
    s_.a(j) = isFixed_[j] ? prescribedAcceleration(j, s_.t_s)
                          : (lumpedMass_(j) > 0 ? rhs(j) / lumpedMass_(j) : 0.0);
  const Eigen::VectorXd qOld = s_.q;
  s_.v += h * s_.a;
  s_.q += h * s_.v;
  prescribe(s_.t_s + h, s_.q);
  for (int j : fixed_) s_.v(j) = (s_.q(j) - qOld(j)) / h;
  s_.t_s += h;
}

// ---------------------------------------------------------------------------------------------

double StructureSolver::defaultTimeStep_s() const {
  if (options_.integrator == Integrator::ExplicitCentralDifference)
    return stableExplicitTimeStep_s();
  // Resolve the period of a node resting on the wall under its own weight: k_c = 1.5 K sqrt(d)
  // at the static indentation d = (w l / K)^(2/3), ten steps per period (Hertz, docs/physics.md
  // sec. 3).
  double h = 1e-3;
  const ContactLaw& c = model_.contact;
  if (c.enabled && c.hertzStiffness_N_m1_5 > 0 && model_.lateralWeight_N_m > 0) {
    for (int i = 0; i < model_.nodes; ++i) {
      const double m = lumpedMass_(6 * i + kY);
      const double w = model_.lateralWeight_N_m * model_.nodeTributaryLength_m(i);
      if (m <= 0 || w <= 0) continue;
      const double d = std::pow(w / c.hertzStiffness_N_m1_5, 2.0 / 3.0);
      const double kc = 1.5 * c.hertzStiffness_N_m1_5 * std::sqrt(d);
      h = std::min(h, 2 * kPi * std::sqrt(m / kc) / 10.0);
    }
  }
  return std::max(h, 1e-6);
}

double StructureSolver::stableExplicitTimeStep_s() const {
  // Central difference is stable for h < 2 / omega_max; omega_max^2 is the largest eigenvalue of
  // M_l^{-1/2} (K + Kg + K_contact) M_l^{-1/2}, estimated by power iteration (deterministic start).
  const int nd = model_.dofs();
  Eigen::VectorXd kc = Eigen::VectorXd::Zero(nd);
  const ContactLaw& c = model_.contact;
  for (int i = 0; i < model_.nodes; ++i) {
    if (!c.enabled || c.hertzStiffness_N_m1_5 <= 0) break;
    const double w = std::max(model_.lateralWeight_N_m * model_.nodeTributaryLength_m(i), 1e-12);
    // Four times the static indentation, or the current one if larger: margin for impacts.
    const double d = std::max(4.0 * std::pow(w / c.hertzStiffness_N_m1_5, 2.0 / 3.0),
                              contacts_[i].indentation_m);
    kc(6 * i + kX) = kc(6 * i + kY) = 1.5 * c.hertzStiffness_N_m1_5 * std::sqrt(d);
  }
  Eigen::VectorXd sInv(nd);
  for (int j = 0; j < nd; ++j)
    sInv(j) = (isFixed_[j] || lumpedMass_(j) <= 0) ? 0.0 : 1.0 / std::sqrt(lumpedMass_(j));
  Eigen::VectorXd x(nd);
  for (int j = 0; j < nd; ++j) x(j) = sInv(j) > 0 ? 1.0 + 0.5 * std::sin(1.0 + 3.7 * j) : 0.0;
  if (x.norm() == 0) return 1e-3;
  x.normalize();
  double lambda = 0;
  for (int it = 0; it < 300; ++it) {
    Eigen::VectorXd y = stiffnessBlocks_.multiply(sInv.cwiseProduct(x));
    y.array() += kc.array() * sInv.array() * x.array();
    y.array() *= sInv.array();
    lambda = x.dot(y);  // Rayleigh quotient of the symmetric scaled operator
    const double nrm = y.norm();
    if (nrm == 0) break;
    x = y / nrm;
  }
  const double omegaMax = std::sqrt(std::max(lambda, 1e-12));
  // Velocity-proportional terms limit the step too (h < 2 m / c for a damper alone): the
  // regularised Coulomb laws act as dampers of slope mu f_n / eps below the slip regularisation
  // speed, the bit-rock torque as T_bit / eps_omega on the bit spin.
  double hDamp = 1e300;
  auto limit = [&](int dof, double c) {
    if (c > 0 && !isFixed_[dof] && lumpedMass_(dof) > 0)
      hDamp = std::min(hDamp, 2.0 * lumpedMass_(dof) / c);
  };
  for (int i = 0; i < model_.nodes; ++i) {
    const double fn =
        c.enabled ? 4.0 * std::max(model_.lateralWeight_N_m * model_.nodeTributaryLength_m(i), 0.0)
                  : 0.0;
    const double cw =
        c.slipRegularisation_m_s > 0 ? c.frictionCoefficient * fn / c.slipRegularisation_m_s : 0.0;
    for (int k : {int(kX), int(kY), int(kZ)}) limit(6 * i + k, cw + lateralDamping_(6 * i + k));
    limit(6 * i + kPhi, cw * c.outerRadius_m * c.outerRadius_m);
  }
  const BitSpec& b = model_.bit;
  if (b.frictionCoefficient > 0 && b.weightOnBit_N > 0 && c.slipRegularisation_m_s > 0)
    limit(6 * model_.bitNode() + kPhi, 2.0 / 3.0 * b.frictionCoefficient * b.weightOnBit_N *
                                           b.faceRadius_m * b.faceRadius_m /
                                           c.slipRegularisation_m_s);
  // lambda converges from below: keep a 0.8 safety factor.
  return 0.8 * std::min(2.0 / omegaMax, hDamp);
}

void StructureSolver::advance(double dt_s) {
  if (!(dt_s > 0)) throw std::invalid_argument("advance: dt must be positive");
  if (options_.integrator == Integrator::ExplicitCentralDifference) {
    if (s_.substep_s <= 0) s_.substep_s = stableExplicitTimeStep_s();
    const long long n = static_cast<long long>(std::ceil(dt_s / s_.substep_s - 1e-9));
    const double h = dt_s / static_cast<double>(n);
    for (long long k = 0; k < n; ++k) {
      stepExplicit(h);
      accumulateEnergy(h);
    }
    stats_.steps += n;
    stats_.minSubstep_s = stats_.minSubstep_s > 0 ? std::min(stats_.minSubstep_s, h) : h;
    if (!auditOn_) updateOutputs();  // the audit already did, after the last step
    return;
  }
  if (s_.substep_s <= 0 || s_.substep_s > dt_s) s_.substep_s = dt_s;
  const double hMin = dt_s / std::pow(2.0, options_.maxStepHalvings);
  double remaining = dt_s;
  while (remaining > 1e-12 * dt_s) {
    // Equal substeps over what is left of dt: no sliver step at the end of the interval.
    const double pieces = std::ceil(remaining / s_.substep_s - 1e-9);
    const double h = remaining / std::max(pieces, 1.0);
    const Eigen::VectorXd q0 = s_.q, v0 = s_.v, a0 = s_.a;
    const double t0 = s_.t_s;
    // Back to the substep's start, to take it again shorter.
    const auto rewind = [&] {
      s_.q = q0;
      s_.v = v0;
      s_.a = a0;
      s_.t_s = t0;
      s_.successfulSinceHalving = 0;
    };
    if (tryGeneralizedAlpha(h)) {
      // Step control around contact events: a node that hits the wall during this step must see
      // its Hertz impact resolved by impactStepsPerContact steps (contact duration
      // 2.94 delta_max / v, delta_max = (5 m v^2 / (4 K))^(2/5), docs/physics.md sec. 3).
      const double hImpact = impactStepLimit_s(q0, v0);
      if (hImpact < h && h > hMin) {
        rewind();
        ++stats_.impactRejections;
        s_.substep_s = std::max(hImpact, hMin);
        // Hold the short step over the whole contact (with margin): growing it back mid-contact
        // would integrate the stiff end of the Hertz law coarsely again.
        s_.impactHoldUntil_s = t0 + 1.5 * hImpact * options_.impactStepsPerContact;
        continue;
      }
      remaining -= h;
      accumulateEnergy(h);
      ++stats_.steps;
      stats_.minSubstep_s = stats_.minSubstep_s > 0 ? std::min(stats_.minSubstep_s, h) : h;
      if (s_.t_s >= s_.impactHoldUntil_s && ++s_.successfulSinceHalving >= 4 &&
          s_.substep_s < dt_s) {
        s_.substep_s = std::min(2 * s_.substep_s, dt_s);
        s_.successfulSinceHalving = 0;
      }
    } else {
      rewind();
      ++stats_.rejectedSteps;
      s_.substep_s = 0.5 * h;
      if (s_.substep_s < hMin)
        throw std::runtime_error(
            "structure: Newton did not converge at t = " + std::to_string(s_.t_s) +
            " s even with substep " + std::to_string(s_.substep_s) + " s");
    }
  }
  if (!auditOn_) updateOutputs();  // the audit already did, after the last accepted step
}

double StructureSolver::impactStepLimit_s(const Eigen::VectorXd& q0,
                                          const Eigen::VectorXd& v0) const {
  const ContactLaw& c = model_.contact;
  if (!c.enabled || options_.impactStepsPerContact <= 0 || c.hertzStiffness_N_m1_5 <= 0)
    return 1e300;
  double limit = 1e300;
  for (int i = 0; i < model_.nodes; ++i) {
    const double r0 = std::hypot(q0(6 * i + kX), q0(6 * i + kY));
    const double r1 = std::hypot(s_.q(6 * i + kX), s_.q(6 * i + kY));
    if (r0 > c.clearance_m || r1 <= c.clearance_m || r0 == 0.0) continue;  // no new contact
    const double approach =
        (v0(6 * i + kX) * q0(6 * i + kX) + v0(6 * i + kY) * q0(6 * i + kY)) / r0;
    const double m = lumpedMass_(6 * i + kX);
    if (approach <= 0 || m <= 0) continue;
    const double deltaMax =
        std::pow(5.0 * m * approach * approach / (4.0 * c.hertzStiffness_N_m1_5), 0.4);
    const double duration = 2.94 * deltaMax / approach;
    limit = std::min(limit, duration / options_.impactStepsPerContact);
  }
  return limit;
}

void StructureSolver::setState(double t_s, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  if (q.size() != model_.dofs() || v.size() != model_.dofs())
    throw std::invalid_argument("setState: expected 6 entries per node");
  s_.t_s = t_s;
  s_.q = q;
  s_.v = v;
  prescribe(s_.t_s, s_.q);
  s_.haveExplicitHalfVelocity = false;
  computeInitialAcceleration();
  updateOutputs();
}

void StructureSolver::restore(const State& s) {
  s_ = s;
  updateOutputs();
}

StructureSolver::Extras StructureSolver::extras() const {
  return {userLoads_, reactions_, nodalDamping_, contacts_, auditOn_, stats_};
}

void StructureSolver::setExtras(const Extras& e) {
  if (e.userLoads.size() != model_.dofs() || e.reactions.size() != reactions_.size() ||
      e.contacts.size() != contacts_.size() ||
      (!e.nodalDamping.empty() && static_cast<int>(e.nodalDamping.size()) != model_.nodes))
    throw std::invalid_argument("StructureSolver::setExtras: sizes do not match the model");
  userLoads_ = e.userLoads;
  reactions_ = e.reactions;
  nodalDamping_ = e.nodalDamping;
  contacts_ = e.contacts;
  auditOn_ = e.auditOn;
  stats_ = e.stats;
}

bool StructureSolver::settleStatic() {
  const ContactLaw& c = model_.contact;
  Eigen::VectorXd q = s_.q;
  const Eigen::VectorXd zeroV = Eigen::VectorXd::Zero(model_.dofs());
  for (int i = 0; i < model_.nodes; ++i) {
    const double w = model_.lateralWeight_N_m * model_.nodeTributaryLength_m(i);
    const double d =
        c.hertzStiffness_N_m1_5 > 0 && w > 0 ? std::pow(w / c.hertzStiffness_N_m1_5, 2.0 / 3.0) : 0;
    if (c.enabled && model_.lateralWeight_N_m > 0) {
      q(6 * i + kX) = 0;
      q(6 * i + kY) = -(c.clearance_m + d);
    }
  }
  prescribe(s_.t_s, q);
  std::vector<NodalTangent> tan;
  const Eigen::VectorXd fext = externalForce(s_.t_s);
  for (int it = 0; it < 200; ++it) {
    Eigen::VectorXd res = internalForce(q, zeroV, &tan) - fext;
    for (int j : fixed_) res(j) = 0.0;
    BlockTridiagonal s = stiffnessBlocks_;
    for (int i = 0; i < model_.nodes; ++i) s.diag[i] += tan[i].dq;
    for (int j : fixed_) s.eliminateDof(j);
    Eigen::VectorXd dq;
    try {
      dq = solveRecursive(s, -res);
    } catch (const std::runtime_error&) {
      return false;
    }
    if (!dq.allFinite()) return false;
    // Limit lateral moves to a quarter of the clearance per iteration: the Hertz law is stiff and
    // one-sided, a full Newton step from a lifted node can overshoot deep into the wall.
    double maxLat = 0;
    for (int i = 0; i < model_.nodes; ++i)
      maxLat = std::max({maxLat, std::abs(dq(6 * i + kX)), std::abs(dq(6 * i + kY))});
    const double limit = c.enabled ? 0.25 * c.clearance_m : 1e300;
    if (maxLat > limit) dq *= limit / maxLat;
    q += dq;
    double err = 0;
    for (int j = 0; j < model_.dofs(); ++j)
      err = std::max(err, std::abs(dq(j)) / (1e-3 + std::abs(q(j))));
    if (err < 1e-11) {
      s_.q = q;
      s_.v.setZero();
      for (int j : fixed_) s_.v(j) = 0.0;
      s_.haveExplicitHalfVelocity = false;
      computeInitialAcceleration();
      updateOutputs();
      return true;
    }
  }
  return false;
}

void StructureSolver::updateOutputs() {
  for (int i = 0; i < model_.nodes; ++i)
    contactForce(model_.contact, s_.q.segment<6>(6 * i), s_.v.segment<6>(6 * i), &contacts_[i]);
  // Multipliers: lambda = M a + F(q, v) - f_ext on each constrained row (instantaneous balance).
  const bool explicitPath = options_.integrator == Integrator::ExplicitCentralDifference;
  const Eigen::VectorXd ma =
      explicitPath ? Eigen::VectorXd(lumpedMass_.cwiseProduct(s_.a)) : massBlocks_.multiply(s_.a);
  const Eigen::VectorXd bal = ma + internalForce(s_.q, s_.v, nullptr) - externalForce(s_.t_s);
  reactions_.resize(static_cast<Eigen::Index>(fixed_.size()));
  for (std::size_t k = 0; k < fixed_.size(); ++k)
    reactions_(static_cast<Eigen::Index>(k)) = bal(fixed_[k]);
}

double StructureSolver::frictionTorque_Nm() const {
  double t = 0;
  for (const NodeContact& c : contacts_) t -= c.frictionTorque_Nm;
  return t;
}

double StructureSolver::totalContactForce_N() const {
  double f = 0;
  for (const NodeContact& c : contacts_) f += c.normalForce_N;
  return f;
}

double StructureSolver::bitTorque_Nm() const {
  const BitSpec& b = model_.bit;
  if (b.frictionCoefficient <= 0 || b.weightOnBit_N <= 0) return 0.0;
  const double w = spinRate_rad_s(model_.bitNode());
  const double eps = model_.contact.slipRegularisation_m_s / b.faceRadius_m;
  return 2.0 / 3.0 * b.frictionCoefficient * b.weightOnBit_N * b.faceRadius_m * w /
         std::sqrt(w * w + eps * eps);
}

double StructureSolver::driveTorque_Nm() const {
  if (model_.drive.mode == DriveMode::PrescribedTorque) return model_.drive.torque_Nm;
  const int j = 6 * model_.driveNode + kPhi;
  for (std::size_t k = 0; k < fixed_.size(); ++k)
    if (fixed_[k] == j) return reactions_(static_cast<Eigen::Index>(k));
  return 0.0;
}

double StructureSolver::kineticEnergy_J() const {
  if (options_.integrator == Integrator::ExplicitCentralDifference)
    return 0.5 * s_.v.dot(lumpedMass_.cwiseProduct(s_.v));
  return 0.5 * s_.v.dot(massBlocks_.multiply(s_.v));
}

double StructureSolver::strainEnergy_J() const {
  return 0.5 * s_.q.dot(stiffnessBlocks_.multiply(s_.q));
}

StructureSolver::Power StructureSolver::powerAtState() const {
  Power p;
  const ContactLaw& law = model_.contact;
  const int n = model_.nodes;
  p.damping = -s_.v.dot(lateralDamping_.cwiseProduct(s_.v));
  for (std::size_t i = 0; i < nodalDamping_.size(); ++i) {
    const Eigen::Vector2d vi = s_.v.segment<2>(6 * static_cast<Eigen::Index>(i) + kX);
    p.damping -= vi.dot(nodalDamping_[i] * vi);
  }
  p.gravity = gravity_.dot(s_.v);
  p.external = userLoads_.dot(s_.v);
  for (int i = 0; i < n; ++i) {
    const Vector6 qi = s_.q.segment<6>(6 * i), vi = s_.v.segment<6>(6 * i);
    NodeContact c;
    const Vector6 fc = contactForce(law, qi, vi, &c);
    const double pc = fc.dot(vi);
    // The normal force -f_n n does -f_n (n . v) of it; the rest is friction's (f_t s_t + f_a s_a).
    const double r = std::hypot(qi(kX), qi(kY));
    const double pn = r > 0 ? -c.normalForce_N * (qi(kX) * vi(kX) + qi(kY) * vi(kY)) / r : 0.0;
    p.normal += pn;
    p.friction += pc - pn;
    // (The gyroscopic moments are skew in the slope rates: no power.)
    if (i == model_.bitNode() && model_.bit.frictionCoefficient > 0 &&
        model_.bit.weightOnBit_N > 0) {
      const double tBit = 2.0 / 3.0 * model_.bit.frictionCoefficient * model_.bit.weightOnBit_N *
                          model_.bit.faceRadius_m;
      const double eps = law.slipRegularisation_m_s / model_.bit.faceRadius_m;
      p.bit -= tBit * vi(kPhi) * vi(kPhi) / std::sqrt(vi(kPhi) * vi(kPhi) + eps * eps);
    }
    if (i == model_.driveNode && model_.drive.sealTorque_Nm > 0) {
      const double eps = law.slipRegularisation_m_s / law.outerRadius_m;
      p.seal -= model_.drive.sealTorque_Nm * vi(kPhi) * vi(kPhi) /
                std::sqrt(vi(kPhi) * vi(kPhi) + eps * eps);
    }
  }
  // The constraints' power: only the driven spin moves (fixed supports have v = 0).
  p.drive = driveTorque_Nm() * s_.v(6 * model_.driveNode + kPhi);
  return p;
}

void StructureSolver::accumulateEnergy(double h) {
  if (!auditOn_) return;
  updateOutputs();  // reactions (the drive torque) at the new state
  const Power p1 = powerAtState();
  const Power& p0 = s_.power;
  s_.audit.drive_J += 0.5 * h * (p0.drive + p1.drive);
  s_.audit.gravity_J += 0.5 * h * (p0.gravity + p1.gravity);
  s_.audit.externalLoads_J += 0.5 * h * (p0.external + p1.external);
  s_.audit.wallFriction_J += 0.5 * h * (p0.friction + p1.friction);
  s_.audit.wallNormal_J += 0.5 * h * (p0.normal + p1.normal);
  s_.audit.damping_J += 0.5 * h * (p0.damping + p1.damping);
  s_.audit.bit_J += 0.5 * h * (p0.bit + p1.bit);
  s_.audit.seal_J += 0.5 * h * (p0.seal + p1.seal);
  s_.audit.duration_s += h;
  s_.power = p1;
}

void StructureSolver::resetEnergyAudit() {
  updateOutputs();
  auditOn_ = true;
  s_.audit = EnergyAudit{};
  s_.audit.kineticStart_J = kineticEnergy_J();
  s_.audit.strainStart_J = strainEnergy_J();
  s_.power = powerAtState();
}

EnergyAudit StructureSolver::energyAudit() const {
  EnergyAudit a = s_.audit;
  a.kinetic_J = kineticEnergy_J();
  a.strain_J = strainEnergy_J();
  return a;
}

}  // namespace annulus::structure
