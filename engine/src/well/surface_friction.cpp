// Expected surface figures of the whole well and the friction a measured one gives
// (surface_friction.hpp; docs/torque-drag.md sec. 12).
#include "annulus/well/surface_friction.hpp"

#include <algorithm>
#include <cmath>

namespace annulus::well {
namespace {

bool torqueKind(OperationKind k) {
  return k == OperationKind::RotatingOffBottom || k == OperationKind::Drilling;
}

void check(const Well& w, const SurfaceQuery& q) {
  ProblemList p;
  const double bottom_m = std::min(w.holeBottom_m(), w.survey.back().md_m);
  p.requireRange("bit_depth_m", q.bitDepth_m, 0.0, bottom_m, "m", true);
  if (!torqueKind(q.kind) && q.kind != OperationKind::PickUp && q.kind != OperationKind::SlackOff)
    p.add("operation", std::string("'") + toString(q.kind) +
                           "' has no surface figure to estimate friction from; one of pick_up, "
                           "slack_off, rotating_off_bottom, drilling");
  if (torqueKind(q.kind)) p.requireRange("rotary_speed_rpm", q.rotarySpeed_rpm, 0.0, 1e4, "rpm");
  p.throwIfAny();
}

const HoleSection& holeAtBit(const Well& w, double bitDepth_m) {
  return w.sectionAt(std::max(0.0, bitDepth_m - 1e-6));
}

}  // namespace

double measurementSigma(double mean, double sampleStd, double floor) {
  return std::max({std::isfinite(sampleStd) ? sampleStd : 0.0, 0.01 * std::abs(mean), floor});
}

SurfaceExpectation expectedAtSurface(const Well& w, const Advisor* advisor, const SurfaceQuery& q) {
  check(w, q);
  Well at = w;
  at.bitDepth_m = q.bitDepth_m;
  SurfaceExpectation e;
  e.kind = q.kind;
  e.bitDepth_m = q.bitDepth_m;
  if (torqueKind(q.kind)) {
    at.operations.rotarySpeed_rpm = q.rotarySpeed_rpm;
    at.operations.weightOnBit_N = q.kind == OperationKind::Drilling ? q.weightOnBit_N : 0.0;
    at.operations.bitTorque_Nm = q.kind == OperationKind::Drilling ? q.bitTorque_Nm : 0.0;
  }
  if (torqueKind(q.kind) && advisor != nullptr && q.rotarySpeed_rpm > 0.0) {
    const WellTorque t = torqueWithSection(at, *advisor, q.kind, q.conditions);
    e.hookload_N = t.operation.hookload_N;
    e.surfaceTorque_Nm = t.surfaceTorque_Nm;
    e.surfaceTorqueSigma_Nm = t.surfaceTorqueSigma_Nm;
    e.bitTorque_Nm = t.bitTorque_Nm;
    e.sectionFromSurrogate = t.section.fromSurrogate;
    e.sectionNote = t.section.note;
    if (t.section.fromSurrogate)
      e.section =
          Operation::TorqueInterval{t.section.interval.topMd_m, t.section.interval.bottomMd_m,
                                    t.section.frictionTorque_Nm.mean};
    return e;
  }
  e.sectionNote = !torqueKind(q.kind)  ? "hookload: soft-string throughout"
                  : advisor == nullptr ? "no model loaded: soft-string throughout"
                                       : "no rotary speed: soft-string throughout";
  const Trajectory path(at.survey);
  const OperationResult r =
      solve(buildGrid(at, path, q.bitDepth_m), operationFor(q.kind, at.operations), false);
  e.hookload_N = r.hookload_N;
  e.surfaceTorque_Nm = r.surfaceTorque_Nm;
  e.bitTorque_Nm = q.kind == OperationKind::Drilling ? q.bitTorque_Nm : 0.0;
  return e;
}

SurfaceFrictionEstimate estimateSurfaceFriction(const Well& w, const Advisor* advisor,
                                                const SurfaceQuery& q, double measured,
                                                double measuredSigma,
                                                const FrictionCalibrationOptions& o) {
  ProblemList p;
  p.requireFinite("measured", measured);
  p.requireRange("measured_sigma", measuredSigma, 0.0, 1e12, "", true);
  p.throwIfAny();
  SurfaceFrictionEstimate r;
  r.expected = expectedAtSurface(w, advisor, q);
  r.measured = measured;
  r.measuredSigma = measuredSigma;
  SurfaceMeasurement m;
  m.bitDepth_m = q.bitDepth_m;
  FrictionCalibrationOptions co = o;
  if (q.kind == OperationKind::PickUp) {
    m.pickUpHookload_N = measured;
    co.hookloadSigma_N = measuredSigma;
  } else if (q.kind == OperationKind::SlackOff) {
    m.slackOffHookload_N = measured;
    co.hookloadSigma_N = measuredSigma;
  } else {
    m.rotatingTorque_Nm = measured;
    if (q.kind == OperationKind::Drilling) {
      m.weightOnBit_N = q.weightOnBit_N;
      m.bitTorque_Nm = q.bitTorque_Nm;
    }
    m.section = r.expected.section;
    co.torqueSigma_Nm = std::hypot(measuredSigma, r.expected.surfaceTorqueSigma_Nm);
  }
  const HoleSection& hole = holeAtBit(w, q.bitDepth_m);
  r.openHole = !hole.cased;
  co.fitCased = !r.openHole;
  co.fitOpen = r.openHole;
  const FrictionCalibration c = calibrateFriction(w, {m}, co);
  r.friction = r.openHole ? c.open : c.cased;
  r.sigma = r.openHole ? c.openSigma : c.casedSigma;
  r.atBound = r.openHole ? c.openAtBound : c.casedAtBound;
  r.heldFriction = r.openHole ? c.cased : c.open;
  const bool torque = r.expected.torqueFigure();
  const std::string unit = torque ? " N m" : " N";
  auto round = [](double x, double step) { return formatNumber(std::round(x / step) * step); };
  r.note = "well " + w.name + ", bit at " + round(q.bitDepth_m, 0.1) + " m in " +
           (r.openHole ? "open" : "cased") + " hole (" + toString(q.kind) +
           "): " + (r.openHole ? "open-hole" : "cased") + " friction " + round(r.friction, 1e-4) +
           " +- " + (std::isfinite(r.sigma) ? round(r.sigma, 1e-4) : std::string("inf")) +
           " from " + (torque ? "surface torque " : "hookload ") + round(measured, 1.0) + unit +
           " (expected " + round(r.expected.figure(), 1.0) + unit + " at the well file's " +
           formatNumber(hole.frictionCoefficient) + "); " + (r.openHole ? "cased" : "open-hole") +
           " friction held at " + formatNumber(r.heldFriction);
  if (torque) r.note += "; section: " + r.expected.sectionNote;
  if (r.atBound)
    r.note += "; at the bound of [" + formatNumber(o.lowerBound) + ", " +
              formatNumber(o.upperBound) + "]";
  return r;
}

}  // namespace annulus::well
