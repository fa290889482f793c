// Setpoint search: a deterministic start set (current point + Halton samples of the box) followed
// by a compass (pattern) search from the best candidate, with step halving, within a wall-clock
// and evaluation budget. The model is cheap (microseconds) but not free, so the search is bounded
// rather than exhaustive; it is derivative-free because the risk constraint is discontinuous.
#include "annulus/advisory/recommend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "annulus/core/error.hpp"
#include "annulus/rom/operating_point.hpp"

namespace annulus::advisory {

const char* toString(Objective o) { return o == Objective::Tree ? "tree_J" : "friction_torque_Nm"; }

double scaledPumpPressure_Pa(const OperatingPoint& c, const OperatingPoint& x) {
  const double q = x.flowRate_L_min / std::max(c.flowRate_L_min, 1e-9);
  const double rho = x.density_kg_m3 / std::max(c.density_kg_m3, 1e-9);
  const double mu = (x.kinematicViscosity_m2_s * x.density_kg_m3) /
                    std::max(c.kinematicViscosity_m2_s * c.density_kg_m3, 1e-30);
  return c.pumpPressure_Pa * std::pow(rho, 0.75) * std::pow(mu, 0.25) * std::pow(q, 1.75);
}

namespace {

constexpr int kDims = 4;  // rpm, flow, log10(viscosity), density
const std::array<const char*, kDims> kNames = {"rotary_speed_rpm", "flow_rate_L_min",
                                               "kinematic_viscosity_m2_s", "density_kg_m3"};

struct Box {
  std::array<double, kDims> lo{}, hi{};
};

std::array<double, kDims> toVector(const OperatingPoint& p) {
  return {p.rotarySpeed_rpm, p.flowRate_L_min, std::log10(p.kinematicViscosity_m2_s),
          p.density_kg_m3};
}

OperatingPoint fromVector(const OperatingPoint& base, const std::array<double, kDims>& v) {
  OperatingPoint p = base;
  p.rotarySpeed_rpm = v[0];
  p.flowRate_L_min = v[1];
  p.kinematicViscosity_m2_s = std::pow(10.0, v[2]);
  p.density_kg_m3 = v[3];
  return p;
}

double getSetpoint(const OperatingPoint& p, int d) {
  switch (d) {
    case 0:
      return p.rotarySpeed_rpm;
    case 1:
      return p.flowRate_L_min;
    case 2:
      return p.kinematicViscosity_m2_s;
    default:
      return p.density_kg_m3;
  }
}

void setSetpoint(OperatingPoint& p, int d, double x) {
  switch (d) {
    case 0:
      p.rotarySpeed_rpm = x;
      break;
    case 1:
      p.flowRate_L_min = x;
      break;
    case 2:
      p.kinematicViscosity_m2_s = x;
      break;
    default:
      p.density_kg_m3 = x;
      break;
  }
}

double halton(int index, int base) {
  double f = 1.0, r = 0.0;
  for (int i = index; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

struct Evaluated {
  OperatingPoint point;
  Prediction prediction;
  double objective = 0.0;  // mean of the objective output
  double objectiveStd = 0.0;
  double violation = 0.0;        // 0 when feasible
  std::vector<std::string> why;  // which constraints fail
  bool feasible() const { return violation == 0.0; }
  // Lexicographic: any feasible point beats any infeasible one; feasible points compare by
  // objective, infeasible ones by how far they violate the constraints.
  bool betterThan(const Evaluated& o) const {
    if (feasible() != o.feasible()) return feasible();
    return feasible() ? objective < o.objective : violation < o.violation;
  }
};

class Search {
 public:
  Search(const RecommendRequest& req, const PredictFn& predict)
      : req_(req), predict_(predict), start_(std::chrono::steady_clock::now()) {}

  bool exhausted() const {
    return evaluations_ >= req_.maxEvaluations ||
           std::chrono::steady_clock::now() - start_ >= req_.budget;
  }

  Evaluated evaluate(const OperatingPoint& p) {
    ++evaluations_;
    Evaluated e;
    e.point = p;
    e.prediction = predict_(p);
    const Estimate& o =
        req_.objective == Objective::Tree ? e.prediction.tree_J : e.prediction.frictionTorque_Nm;
    e.objective = o.mean;
    e.objectiveStd = o.std;
    if (e.prediction.risk.level != RiskLevel::Low) {
      e.violation += 1.0 + e.prediction.risk.score;
      e.why.push_back(std::string("resonance risk ") + toString(e.prediction.risk.level));
    }
    if (!e.prediction.inEnvelope) {
      e.violation += 1.0;
      e.why.push_back("outside the model's calibrated envelope");
    }
    const RigLimits& L = req_.limits;
    if (L.maxPumpPressure_Pa > 0) {
      const double pp = scaledPumpPressure_Pa(req_.current, p);
      if (pp > L.maxPumpPressure_Pa) {
        e.violation += pp / L.maxPumpPressure_Pa - 1.0;
        e.why.push_back("pump pressure ~" + formatNumber(std::round(pp / 1e3)) + " kPa over the " +
                        formatNumber(L.maxPumpPressure_Pa / 1e3) + " kPa limit");
      }
    }
    if (L.minAnnularVelocity_m_s > 0) {
      const double v = p.flowRate_L_min / 60000.0 / req_.geometry.annularArea_m2;
      if (v < L.minAnnularVelocity_m_s) {
        e.violation += 1.0 - v / L.minAnnularVelocity_m_s;
        e.why.push_back("annular velocity " + formatNumber(v) +
                        " m/s below the hole-cleaning minimum");
      }
    }
    if (L.maxAbsDeviationAngle_deg > 0) {
      const double dev = std::abs(e.prediction.deviationAngle_deg.mean);
      if (dev > L.maxAbsDeviationAngle_deg) {
        e.violation += dev / L.maxAbsDeviationAngle_deg - 1.0;
        e.why.push_back("|deviation angle| " + formatNumber(dev) + " deg over the limit");
      }
    }
    return e;
  }

  int evaluations() const { return evaluations_; }
  double elapsed_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  const RecommendRequest& req_;
  const PredictFn& predict_;
  std::chrono::steady_clock::time_point start_;
  int evaluations_ = 0;
};

void validate(const RecommendRequest& r) {
  ProblemList pl;
  // The point and the setpoint bands are checked against the one table of admissible ranges
  // (annulus/rom/operating_point.hpp), so that a point Predict accepts is one Recommend accepts.
  rom::checkOperatingPoint(r.current, "current.", pl);
  const auto& fields = rom::operatingPointFields();
  auto range = [&](const char* key, const Range& rg) {
    const auto& f = fields[static_cast<std::size_t>(rom::operatingPointFieldIndex(key))];
    const std::string name = std::string("limits.") + key;
    const bool a = pl.requireRange(name + ".min", rg.min, f.lo, f.hi, f.unit, f.loExclusive);
    const bool b = pl.requireRange(name + ".max", rg.max, f.lo, f.hi, f.unit, f.loExclusive);
    if (a && b && rg.min > rg.max)
      pl.add(name, "min " + formatNumber(rg.min) + " exceeds max " + formatNumber(rg.max));
  };
  range("rotary_speed_rpm", r.limits.rotarySpeed_rpm);
  range("flow_rate_L_min", r.limits.flowRate_L_min);
  range("kinematic_viscosity_m2_s", r.limits.kinematicViscosity_m2_s);
  range("density_kg_m3", r.limits.density_kg_m3);
  pl.requireRange("limits.max_pump_pressure_Pa", r.limits.maxPumpPressure_Pa, 0, 2e8, "Pa");
  pl.requireRange("limits.min_annular_velocity_m_s", r.limits.minAnnularVelocity_m_s, 0, 100,
                  "m/s");
  pl.requireRange("limits.max_abs_deviation_angle_deg", r.limits.maxAbsDeviationAngle_deg, 0, 180,
                  "deg");
  if (r.limits.minAnnularVelocity_m_s > 0 && !(r.geometry.annularArea_m2 > 0))
    pl.add("geometry.annular_area_m2", "must be positive when a minimum annular velocity is set");
  if (r.budget.count() <= 0 || r.budget.count() > 10'000'000)
    pl.add("budget_us",
           "value " + std::to_string(r.budget.count()) + " out of range; allowed (0, 1e7] us");
  if (r.maxEvaluations < 1 || r.maxEvaluations > 1'000'000)
    pl.add("max_evaluations",
           "value " + std::to_string(r.maxEvaluations) + " out of range; allowed [1, 1e6]");
  pl.throwIfAny();
}

std::string describePoint(const Evaluated& e, Objective obj) {
  const Prediction& p = e.prediction;
  std::string s = std::string(obj == Objective::Tree ? "TREE " : "friction torque ") +
                  formatNumber(std::round(e.objective * 100) / 100) + " +- " +
                  formatNumber(std::round(e.objectiveStd * 100) / 100) +
                  (obj == Objective::Tree ? " J" : " N m") + ", resonance risk " +
                  toString(p.risk.level);
  if (p.risk.level != RiskLevel::Low && p.risk.nearestMode > 0)
    s += " (mode " + std::to_string(p.risk.nearestMode) + " at " +
         formatNumber(std::round(p.risk.nearestModeFrequency_Hz * 100) / 100) + " Hz, " +
         p.risk.nearestExcitation + " excitation within " +
         formatNumber(std::round(p.risk.margin * 1000) / 10) + "%)";
  s += ", deviation " + formatNumber(std::round(p.deviationAngle_deg.mean * 10) / 10) + " deg";
  return s;
}

// The search box: the rig's limits, in log10 for viscosity.
Box searchBox(const RigLimits& L) {
  Box box;
  const std::array<Range, kDims> ranges = {L.rotarySpeed_rpm, L.flowRate_L_min,
                                           L.kinematicViscosity_m2_s, L.density_kg_m3};
  for (int d = 0; d < kDims; ++d) {
    box.lo[d] = d == 2 ? std::log10(ranges[d].min) : ranges[d].min;
    box.hi[d] = d == 2 ? std::log10(ranges[d].max) : ranges[d].max;
  }
  return box;
}

std::array<double, kDims> clampToBox(std::array<double, kDims> v, const Box& box) {
  for (int d = 0; d < kDims; ++d) v[d] = std::clamp(v[d], box.lo[d], box.hi[d]);
  return v;
}

// The best setpoints within the box: the current point pulled inside the rig limits, a Halton
// start set over the box, then a compass search from the best of those, halving its step until
// 1/64 of the first (or until the evaluation budget runs out).
Evaluated searchBest(Search& search, const RecommendRequest& req, const Box& box,
                     const Evaluated& current) {
  Evaluated best = current;
  auto consider = [&](const Evaluated& e) {
    if (e.betterThan(best)) best = e;
  };
  const std::array<double, kDims> x0 = clampToBox(toVector(req.current), box);
  if (x0 != toVector(req.current) && !search.exhausted())
    consider(search.evaluate(fromVector(req.current, x0)));
  constexpr int kStartPoints = 32;
  constexpr std::array<int, kDims> kBases = {2, 3, 5, 7};
  for (int i = 1; i <= kStartPoints && !search.exhausted(); ++i) {
    std::array<double, kDims> v{};
    for (int d = 0; d < kDims; ++d)
      v[d] = box.lo[d] + halton(i, kBases[d]) * (box.hi[d] - box.lo[d]);
    consider(search.evaluate(fromVector(req.current, v)));
  }
  std::array<double, kDims> step{};
  for (int d = 0; d < kDims; ++d) step[d] = 0.25 * (box.hi[d] - box.lo[d]);
  double scale = 1.0;
  while (scale > 1.0 / 64 && !search.exhausted()) {
    bool improved = false;
    for (int d = 0; d < kDims && !search.exhausted(); ++d) {
      if (step[d] <= 0) continue;
      for (double sgn : {+1.0, -1.0}) {
        if (search.exhausted()) break;
        std::array<double, kDims> v = toVector(best.point);
        v[d] += sgn * step[d] * scale;
        v = clampToBox(v, box);
        if (v == toVector(best.point)) continue;
        const Evaluated e = search.evaluate(fromVector(req.current, v));
        if (e.betterThan(best)) {
          best = e;
          improved = true;
        }
      }
    }
    if (!improved) scale *= 0.5;
  }
  return best;
}

// Single-parameter changes toward the best point, ranked by their own improvement (at most one
// evaluation per setpoint after the search, the best three kept).
std::vector<SingleChange> singleChanges(Search& search, const RecommendRequest& req,
                                        const Evaluated& current, const Evaluated& best) {
  std::vector<SingleChange> changes;
  for (int d = 0; d < kDims; ++d) {
    const double from = getSetpoint(req.current, d), to = getSetpoint(best.point, d);
    if (std::abs(to - from) <= 1e-12 * std::max(1.0, std::abs(from))) continue;
    OperatingPoint p = req.current;
    setSetpoint(p, d, to);
    const Evaluated e = search.evaluate(p);
    const Estimate imp{current.objective - e.objective,
                       std::hypot(current.objectiveStd, e.objectiveStd)};
    if (imp.mean > 0) changes.push_back({kNames[d], from, to, imp});
  }
  std::sort(changes.begin(), changes.end(), [](const SingleChange& a, const SingleChange& b) {
    return a.improvement.mean > b.improvement.mean;
  });
  if (changes.size() > 3) changes.resize(3);
  return changes;
}

// The reasons a person reads: where the current point stands, what was recommended and why.
std::vector<std::string> reasons(const Recommendation& out, const Evaluated& current,
                                 const Evaluated& best, const RecommendRequest& req) {
  std::vector<std::string> r;
  r.push_back("current point: " + describePoint(current, req.objective));
  if (!current.feasible()) {
    std::string w = "current point violates:";
    for (const auto& s : current.why) w += " " + s + ";";
    r.push_back(w);
  }
  if (out.outsideEnvelope)
    r.push_back(
        "the current point is outside the model's calibrated envelope: its prediction is an "
        "extrapolation with widened uncertainty; only setpoints inside the envelope are "
        "recommended, and a full recomputation at the current point is suggested");
  if (best.feasible()) {
    r.push_back("recommended point: " + describePoint(best, req.objective));
    r.push_back("expected improvement " +
                formatNumber(std::round(out.improvement.mean * 100) / 100) + " +- " +
                formatNumber(std::round(out.improvement.std * 100) / 100) + " (" +
                formatNumber(std::round(out.improvementFraction * 1000) / 10) + "%)");
  } else {
    std::string w =
        "no setpoint within the limits meets every constraint; the least-violating one fails:";
    for (const auto& s : best.why) w += " " + s + ";";
    r.push_back(w);
  }
  return r;
}

}  // namespace

Recommendation recommend(const RecommendRequest& req, const PredictFn& predict,
                         const RuleSet* rules) {
  validate(req);
  Search search(req, predict);
  Recommendation out;

  const Evaluated current = search.evaluate(req.current);
  out.currentPrediction = current.prediction;
  out.currentObjective = {current.objective, current.objectiveStd};
  out.currentFeasible = current.feasible();
  out.outsideEnvelope = !current.prediction.inEnvelope;

  const Evaluated best = searchBest(search, req, searchBox(req.limits), current);
  out.feasibleFound = best.feasible();
  out.best = best.point;
  out.bestPrediction = best.prediction;
  out.bestObjective = {best.objective, best.objectiveStd};
  // Independent-error approximation for the difference of two GP predictions (conservative when
  // the two points are close and their errors are positively correlated).
  out.improvement = {current.objective - best.objective,
                     std::hypot(current.objectiveStd, best.objectiveStd)};
  out.improvementFraction =
      current.objective != 0 ? out.improvement.mean / std::abs(current.objective) : 0.0;
  out.singleChanges = singleChanges(search, req, current, best);

  if (rules) {
    RuleContext ctx{req.current, current.prediction, std::nullopt};
    for (const FiredRule& f : rules->evaluate(ctx))
      out.rules.push_back({f.rule->id, f.rule->title, toString(f.rule->severity), f.rule->action,
                           f.rule->rationale, f.rule->source, f.matched});
  }
  out.recomputationSuggested = out.outsideEnvelope;
  out.reasons = reasons(out, current, best, req);
  out.evaluations = search.evaluations();
  out.elapsed_s = search.elapsed_s();
  return out;
}

}  // namespace annulus::advisory
