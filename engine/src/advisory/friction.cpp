#include "annulus/advisory/friction.hpp"

#include <algorithm>
#include <cmath>

#include "annulus/core/error.hpp"

namespace annulus::advisory {

namespace {

// Finds mu in [lo, hi] with predicted(mu) = target, assuming predicted increases with mu.
// Returns nullopt-like flag through atBound when the target is outside [f(lo), f(hi)].
double invert(const std::function<double(double)>& f, double target, double lo, double hi,
              bool& atBound) {
  const double flo = f(lo), fhi = f(hi);
  atBound = false;
  if (target <= flo) return atBound = true, lo;
  if (target >= fhi) return atBound = true, hi;
  double a = lo, b = hi, fa = flo;
  for (int i = 0; i < 60 && b - a > 1e-7; ++i) {
    const double m = 0.5 * (a + b);
    const double fm = f(m);
    if ((fm - target) * (fa - target) <= 0) {
      b = m;
    } else {
      a = m;
      fa = fm;
    }
  }
  return 0.5 * (a + b);
}

}  // namespace

FrictionEstimate estimateFriction(const FrictionMeasurement& m, const PredictFn& predict,
                                  double muMin, double muMax) {
  ProblemList pl;
  pl.requireRange("surface_torque_Nm", m.surfaceTorque_Nm, 0, 1e6, "N.m");
  pl.requireRange("seal_torque_Nm", m.sealTorque_Nm, 0, 1e5, "N.m");
  pl.requireRange("bit_friction_coefficient", m.bitFrictionCoefficient, 0, 2, "");
  pl.requireRange("bit_radius_m", m.bitRadius_m, 0, 2, "m");
  pl.requireRange("torque_noise_Nm", m.torqueNoise_Nm, 0, 1e5, "N.m");
  pl.requireRange("point.rotary_speed_rpm", m.point.rotarySpeed_rpm, 0, 3000, "rpm", true);
  pl.requireRange("point.feed_force_N", m.point.feedForce_N, 0, 2e6, "N");
  if (!(muMin >= 0 && muMax > muMin)) pl.add("friction_range", "invalid model friction range");
  pl.throwIfAny();

  FrictionEstimate e;
  e.bitTorque_Nm = 2.0 / 3.0 * m.bitFrictionCoefficient * m.point.feedForce_N * m.bitRadius_m;
  e.wallTorque_Nm = m.surfaceTorque_Nm - m.sealTorque_Nm - e.bitTorque_Nm;

  // Predicted wall-friction torque at mu, shifted by k predictive sigmas for the interval.
  auto torqueAt = [&](double mu, double kSigma) {
    OperatingPoint p = m.point;
    p.frictionCoefficient = mu;
    const Prediction pr = predict(p);
    return pr.frictionTorque_Nm.mean + kSigma * pr.frictionTorque_Nm.std;
  };
  bool atBound = false, b1 = false, b2 = false;
  e.frictionCoefficient =
      invert([&](double mu) { return torqueAt(mu, 0.0); }, e.wallTorque_Nm, muMin, muMax, atBound);
  // The 95% band: the model sd and the measurement noise add in quadrature; a high model curve
  // (mean + 1.96 sd) explains the measurement with a lower mu, and vice versa.
  const double z = 1.959964;
  const double sigmaModelAtEstimate = [&] {
    OperatingPoint p = m.point;
    p.frictionCoefficient = e.frictionCoefficient;
    return predict(p).frictionTorque_Nm.std;
  }();
  const double sigmaTotal = std::hypot(sigmaModelAtEstimate, m.torqueNoise_Nm);
  const double kEff = sigmaModelAtEstimate > 0 ? sigmaTotal / sigmaModelAtEstimate : 0.0;
  if (sigmaModelAtEstimate > 0) {
    e.lower95 = invert([&](double mu) { return torqueAt(mu, +z * kEff); }, e.wallTorque_Nm, muMin,
                       muMax, b1);
    e.upper95 = invert([&](double mu) { return torqueAt(mu, -z * kEff); }, e.wallTorque_Nm, muMin,
                       muMax, b2);
  } else {
    // Noise only: invert the mean curve at the shifted torques.
    e.lower95 = invert([&](double mu) { return torqueAt(mu, 0.0); },
                       e.wallTorque_Nm - z * m.torqueNoise_Nm, muMin, muMax, b1);
    e.upper95 = invert([&](double mu) { return torqueAt(mu, 0.0); },
                       e.wallTorque_Nm + z * m.torqueNoise_Nm, muMin, muMax, b2);
  }
  e.atBound = atBound;
  if (atBound)
    e.note = "measured torque outside what the model spans for friction coefficient in [" +
             formatNumber(muMin) + ", " + formatNumber(muMax) +
             "]: the estimate is clamped to the bound; check seal torque, bit torque and units, "
             "or request a recomputation";
  return e;
}

FrictionTrend::State FrictionTrend::add(double mu) {
  State s;
  if (!std::isfinite(mu)) throw InputError("friction_coefficient", "not a finite number");
  ++count_;
  smoothed_ = count_ == 1 ? mu : cfg_.smoothing * mu + (1.0 - cfg_.smoothing) * smoothed_;
  if (!baseline_) {
    sum_ += mu;
    if (count_ >= cfg_.baselineSamples) baseline_ = sum_ / count_;
  }
  s.smoothed = smoothed_;
  s.baseline = baseline_;
  if (baseline_) {
    s.drift = smoothed_ - *baseline_;
    s.alert = std::abs(s.drift) > cfg_.driftThreshold;
    if (s.alert)
      s.message = s.drift > 0
                      ? "friction coefficient rising: " +
                            formatNumber(std::round(smoothed_ * 1000) / 1000) + " vs baseline " +
                            formatNumber(std::round(*baseline_ * 1000) / 1000) +
                            " (cuttings bed or differential-sticking risk: check hole cleaning)"
                      : "friction coefficient falling: " +
                            formatNumber(std::round(smoothed_ * 1000) / 1000) + " vs baseline " +
                            formatNumber(std::round(*baseline_ * 1000) / 1000) +
                            " (lubricant effect, or washout/measurement change)";
  }
  return s;
}

}  // namespace annulus::advisory
