#include "annulus/telemetry/pipeline.hpp"

#include <cmath>

#include "annulus/core/error.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/units/units.hpp"
#include "annulus/well/surface_friction.hpp"

namespace annulus::telemetry {

namespace {

using units::Quantity;

struct Idx {
  std::size_t rpma, woba, mfia, sppa, mdia, pv, tqa, dbtm, dmea, hkla;
};

const Idx& idx() {
  static const Idx i{*channelIndex("RPMA"), *channelIndex("WOBA"), *channelIndex("MFIA"),
                     *channelIndex("SPPA"), *channelIndex("MDIA"), *channelIndex("PV"),
                     *channelIndex("TQA"),  *channelIndex("DBTM"), *channelIndex("DMEA"),
                     *channelIndex("HKLA")};
  return i;
}

std::string shortNumber(double x) { return formatNumber(std::round(x * 10.0) / 10.0); }

// The well operation whose surface figure a rig state measures; nothing for the others.
std::optional<well::OperationKind> wellOperationOf(RigState s) {
  switch (s) {
    case RigState::RotatingOffBottom:
      return well::OperationKind::RotatingOffBottom;
    case RigState::RotaryDrilling:
      return well::OperationKind::Drilling;
    case RigState::TrippingOut:
      return well::OperationKind::PickUp;
    case RigState::TrippingIn:
      return well::OperationKind::SlackOff;
    default:
      return std::nullopt;
  }
}

// Hookload and torque floors of a figure's 1 sigma (the sensors' resolution).
constexpr double kHookloadSigmaFloor_N = 100.0;
constexpr double kTorqueSigmaFloor_Nm = 1.0;

// What the rig-state detector sees: the channels, and for rotary speed, WOB and flow without a
// value the operating point used (the stream's base point describes the operation then).
ConditionedFrame stateView(const ConditionedFrame& f, const OperatingPoint& p) {
  const Idx& i = idx();
  ConditionedFrame v;
  v.time_unix_ms = f.time_unix_ms;
  v.value_SI = f.value_SI;
  v.fresh = f.fresh;
  if (!v.value_SI[i.rpma])
    v.value_SI[i.rpma] = units::toSI(p.rotarySpeed_rpm, "rpm", Quantity::RotarySpeed);
  if (!v.value_SI[i.woba]) v.value_SI[i.woba] = p.feedForce_N;
  if (!v.value_SI[i.mfia])
    v.value_SI[i.mfia] = units::toSI(p.flowRate_L_min, "L/min", Quantity::FlowRate);
  return v;
}

}  // namespace

void validate(const StreamSettings& s) {
  ProblemList p;
  p.requireRange("interval_s", s.interval_s, 0.0, 3600.0, "s");
  p.requireRange("seal_torque_Nm", s.sealTorque_Nm, 0.0, 1e5, "N m");
  p.requireRange("bit_friction_coefficient", s.bitFrictionCoefficient, 0.0, 2.0, "");
  p.requireRange("bit_radius_m", s.bitRadius_m, 0.0, 1.0, "m");
  p.requireRange("friction_drift_threshold", s.trend.driftThreshold, 0.0, 1.0, "");
  p.requireRange("friction_baseline_frames", s.trend.baselineSamples, 1.0, 1e4, "");
  p.requireRange("friction_smoothing", s.trend.smoothing, 0.0, 1.0, "", true);
  p.requireRange("block_weight_N", s.blockWeight_N, 0.0, 1e7, "N");
  p.throwIfAny();
  rom::validateOperatingPoint(s.base);
}

Pipeline::Pipeline(TelemetryConfig config, StreamSettings settings)
    : config_(std::move(config)),
      settings_(settings),
      conditioner_(config_.conditioning, config_.maxIssuesPerAdvisory),
      rigState_(config_.rigState),
      window_(config_.friction, settings.well != nullptr),
      trend_(settings.trend) {
  validate(settings_);
}

// Channels override the base point; PV becomes the Newtonian kinematic viscosity PV / rho (the
// model takes a Newtonian fluid, docs/physics.md sec. 1; PV is the Bingham high-shear limit).
OperatingPoint Pipeline::operatingPoint(const ConditionedFrame& f) const {
  const Idx& i = idx();
  const auto& v = f.value_SI;
  OperatingPoint p = settings_.base;
  if (v[i.rpma]) p.rotarySpeed_rpm = units::fromSI(*v[i.rpma], "rpm", Quantity::RotarySpeed);
  if (v[i.woba]) p.feedForce_N = *v[i.woba];
  if (v[i.mfia]) p.flowRate_L_min = units::fromSI(*v[i.mfia], "L/min", Quantity::FlowRate);
  if (v[i.sppa]) p.pumpPressure_Pa = *v[i.sppa];
  if (v[i.mdia]) p.density_kg_m3 = *v[i.mdia];
  if (v[i.pv] && p.density_kg_m3 > 0) p.kinematicViscosity_m2_s = *v[i.pv] / p.density_kg_m3;
  return p;
}

void Pipeline::predict(Advisory& a, const Advisor& advisor) const {
  try {
    Prediction p = advisor.predict(a.point);
    if (const std::string bad = firstNonFiniteField(p); !bad.empty()) {
      a.predictionError = "the model gives a non-finite " + bad + " at this point";
      return;
    }
    a.prediction = std::move(p);
  } catch (const InputError& e) {
    a.predictionError = std::string("the model cannot answer at this point: ") + e.what();
  } catch (const std::exception& e) {
    a.predictionError = std::string("prediction failed: ") + e.what();
  }
}

void Pipeline::updateFriction(Advisory& a, const ConditionedFrame& f, const Advisor& advisor) {
  const Idx& i = idx();
  WindowSample s;
  s.state = a.rigState;
  s.rotarySpeed_rpm = a.point.rotarySpeed_rpm;
  if (f.fresh[i.tqa]) s.torque_Nm = *f.value_SI[i.tqa];
  s.feedForce_N = a.point.feedForce_N;
  if (f.fresh[i.hkla]) s.hookload_N = *f.value_SI[i.hkla];
  s.bitDepth_m = f.value_SI[i.dbtm];
  const WindowVerdict v = window_.add(s);
  friction_.latest.reset();
  friction_.wellPoint.reset();
  friction_.skippedReason = v.skippedReason;
  if (!v.estimate) return;
  if (settings_.well) return wellFriction(a, v, advisor);
  advisory::FrictionMeasurement m;
  m.point = a.point;
  m.point.rotarySpeed_rpm = v.meanRotarySpeed_rpm;
  m.point.feedForce_N = v.onBottom ? v.meanFeedForce_N : 0.0;
  m.surfaceTorque_Nm = v.meanTorque_Nm;
  m.sealTorque_Nm = settings_.sealTorque_Nm;
  m.bitFrictionCoefficient = v.onBottom ? settings_.bitFrictionCoefficient : 0.0;
  m.bitRadius_m = settings_.bitRadius_m;
  advisory::FrictionEstimate e;
  try {
    e = advisor.estimateFriction(m);
    e.note = std::string(kNoWellNote) + "; " + e.note;
  } catch (const std::exception& err) {
    friction_.skippedReason = std::string("friction estimate not possible: ") + err.what();
    return;
  }
  if (!std::isfinite(e.frictionCoefficient) || !std::isfinite(e.lower95) ||
      !std::isfinite(e.upper95)) {
    friction_.skippedReason = "the friction estimate is not finite at this point";
    return;
  }
  ++friction_.estimates;
  friction_.latest = e;
  friction_.newest = e;
  if (!e.atBound) friction_.trend = trend_.add(e.frictionCoefficient);
}

namespace {
// The bit torque of a drilling figure: (2/3) mu_bit WOB r_bit when the stream sets the bit, else
// the well file's operations.bit_torque_Nm.
double bitTorqueOf(const StreamSettings& s, double wob_N) {
  if (s.bitFrictionCoefficient > 0.0 && s.bitRadius_m > 0.0)
    return 2.0 / 3.0 * s.bitFrictionCoefficient * wob_N * s.bitRadius_m;
  return s.well->operations.bitTorque_Nm;
}
}  // namespace

void Pipeline::wellFriction(const Advisory& a, const WindowVerdict& v, const Advisor& advisor) {
  const well::Well& w = *settings_.well;
  const well::OperationKind kind = *wellOperationOf(v.state);
  well::SurfaceQuery q;
  q.kind = kind;
  q.bitDepth_m = v.meanBitDepth_m.value_or(w.bitDepth_m);
  q.rotarySpeed_rpm = v.meanRotarySpeed_rpm;
  q.conditions = a.point;
  if (kind == well::OperationKind::Drilling) {
    q.weightOnBit_N = v.meanFeedForce_N;
    q.bitTorque_Nm = bitTorqueOf(settings_, v.meanFeedForce_N);
  }
  const bool torque = v.state == RigState::RotatingOffBottom || v.state == RigState::RotaryDrilling;
  const double measured = torque ? v.meanTorque_Nm - settings_.sealTorque_Nm
                                 : v.meanHookload_N - settings_.blockWeight_N;
  const double sigma =
      torque ? well::measurementSigma(measured, v.torqueStd_Nm, kTorqueSigmaFloor_Nm)
             : well::measurementSigma(measured, v.hookloadStd_N, kHookloadSigmaFloor_N);
  well::SurfaceFrictionEstimate r;
  try {
    r = well::estimateSurfaceFriction(w, &advisor, q, measured, sigma);
  } catch (const std::exception& err) {
    friction_.skippedReason = std::string("well friction estimate not possible: ") + err.what();
    return;
  }
  if (!std::isfinite(r.friction) || !std::isfinite(r.sigma)) {
    friction_.skippedReason = "the " + std::string(well::toString(kind)) +
                              " figure does not depend on the friction of the hole at the bit";
    return;
  }
  advisory::FrictionEstimate e;
  e.frictionCoefficient = r.friction;
  e.lower95 = std::max(0.0, r.friction - 1.959964 * r.sigma);
  e.upper95 = r.friction + 1.959964 * r.sigma;
  e.bitTorque_Nm = r.expected.bitTorque_Nm;
  e.wallTorque_Nm = torque ? measured - r.expected.bitTorque_Nm : 0.0;
  e.atBound = r.atBound;
  e.note = r.note;
  ++friction_.estimates;
  friction_.latest = e;
  friction_.newest = e;
  WellFrictionPoint p;
  p.bitDepth_m = q.bitDepth_m;
  p.operation = well::toString(kind);
  p.openHole = r.openHole;
  p.friction = r.friction;
  p.sigma = r.sigma;
  p.torque = torque;
  p.measured = measured;
  p.expected = r.expected.figure();
  friction_.wellPoint = p;
  friction_.wellNewest = p;
  if (!e.atBound) friction_.trend = trend_.add(e.frictionCoefficient);
}

void Pipeline::wellFigures(Advisory& a, const Advisor& advisor) const {
  const well::Well& w = *settings_.well;
  const auto kind = wellOperationOf(a.rigState);
  if (!kind) return;
  well::SurfaceQuery q;
  q.kind = *kind;
  q.bitDepth_m = a.bitDepth_m.value_or(w.bitDepth_m);
  q.rotarySpeed_rpm = a.point.rotarySpeed_rpm;
  q.conditions = a.point;
  if (*kind == well::OperationKind::Drilling) {
    q.weightOnBit_N = a.point.feedForce_N;
    q.bitTorque_Nm = bitTorqueOf(settings_, a.point.feedForce_N);
  }
  well::SurfaceExpectation e;
  try {
    e = well::expectedAtSurface(w, &advisor, q);
  } catch (const std::exception& err) {
    a.notes.push_back("well " + w.name + ": no expected surface figure: " + err.what());
    return;
  }
  WellFigures f;
  f.operation = well::toString(*kind);
  f.bitDepth_m = q.bitDepth_m;
  f.torque = e.torqueFigure();
  f.expected = e.figure();
  f.expectedSigma = f.torque ? e.surfaceTorqueSigma_Nm : 0.0;
  f.sectionNote = e.sectionNote;
  if (f.torque && a.measuredTorque_Nm) f.measured = *a.measuredTorque_Nm - settings_.sealTorque_Nm;
  if (!f.torque && a.hookload_N) f.measured = *a.hookload_N - settings_.blockWeight_N;
  const std::string unit = f.torque ? " N m" : " N";
  std::string note = "well " + w.name + ", bit at " + shortNumber(f.bitDepth_m) + " m (" +
                     f.operation + "): expected " + (f.torque ? "surface torque " : "hookload ") +
                     shortNumber(f.expected);
  if (f.torque) note += " +- " + shortNumber(f.expectedSigma);
  note += unit + " at the well file's friction";
  if (f.torque)
    note += " (soft-string above, section: " + e.sectionNote + ", bit " +
            shortNumber(e.bitTorque_Nm) + " N m)";
  if (f.measured) note += ", measured " + shortNumber(*f.measured) + unit;
  a.notes.push_back(note);
  a.well = std::move(f);
}

bool Pipeline::due(const std::optional<std::int64_t>& t) const {
  if (settings_.interval_s <= 0.0 || !emittedOnce_ || !t || !lastEmitted_ms_) return true;
  return std::abs(static_cast<double>(*t - *lastEmitted_ms_)) >= 1e3 * settings_.interval_s;
}

void Pipeline::carryIssues(const ConditionedFrame& f) {
  pendingOmitted_ += f.issuesOmitted;
  for (const ChannelIssue& i : f.issues) {
    if (pendingIssues_.size() < config_.maxIssuesPerAdvisory)
      pendingIssues_.push_back(i);
    else
      ++pendingOmitted_;
  }
}

Advisory Pipeline::process(const Frame& frame, const Advisor& advisor) {
  const Idx& i = idx();
  ++frames_;
  const ConditionedFrame f = conditioner_.condition(frame);
  Advisory a;
  a.time_unix_ms = frame.time_unix_ms;
  a.framesReceived = frames_;
  a.point = operatingPoint(f);
  a.rigState = rigState_.update(stateView(f, a.point));
  if (f.fresh[i.tqa]) a.measuredTorque_Nm = f.value_SI[i.tqa];
  a.bitDepth_m = f.value_SI[i.dbtm];
  a.holeDepth_m = f.value_SI[i.dmea];
  a.hookload_N = f.value_SI[i.hkla];
  updateFriction(a, f, advisor);
  a.friction = friction_;
  carryIssues(f);
  if (!due(frame.time_unix_ms)) return a;
  a.emitted = true;
  emittedOnce_ = true;
  lastEmitted_ms_ = frame.time_unix_ms;
  a.issues = std::move(pendingIssues_);
  a.issuesOmitted = pendingOmitted_;
  pendingIssues_.clear();
  pendingOmitted_ = 0;
  predict(a, advisor);
  if (!a.prediction) a.notes.push_back("no prediction: " + a.predictionError);
  if (settings_.well) {
    a.wellName = settings_.well->name;
    wellFigures(a, advisor);
  } else if (a.prediction && a.measuredTorque_Nm) {
    const Estimate& t = a.prediction->frictionTorque_Nm;
    a.notes.push_back("measured torque (TQA) " + shortNumber(*a.measuredTorque_Nm) +
                      " N m vs predicted friction torque " + shortNumber(t.mean) + " +- " +
                      shortNumber(t.std) + " N m");
    a.notes.push_back(kNoWellNote);
  }
  if (friction_.trend && friction_.trend->alert) a.notes.push_back(friction_.trend->message);
  return a;
}

}  // namespace annulus::telemetry
