#pragma once
// Shared by the accuracy report's single- and two-level parts (report.cpp, report_levels.cpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "annulus/geometry/derived.hpp"
#include "annulus/rom/features.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/rom/parameters_from_scenario.hpp"

namespace annulus::rom::detail {

// A GP's standardised target back in output units at one operating point: the soft-string
// baseline plus the work scale times the de-standardised target (docs/design.md,
// "Reduced-order model").
struct OutputScale {
  double base = 0.0, work = 1.0, targetMean = 0.0, targetScale = 1.0;
  double value(double t) const { return base + work * (targetMean + targetScale * t); }
  double std(double variance) const {
    return work * targetScale * std::sqrt(std::max(0.0, variance));
  }
};

inline OutputScale outputScale(const ModelData& d, const OperatingPoint& p, int output) {
  const OutputModel& o = d.outputs.at(static_cast<std::size_t>(output));
  const Scenario s = applyOperatingPoint(d.baseScenario, p);
  const FeatureParameters fp = featureParametersFromScenario(s, derive(s));
  return {softStringBaseline(fp)[static_cast<std::size_t>(output)],
          o.workScale(outputWorkScale(fp), output), o.targetMean, o.targetScale};
}

inline std::string fmt(double v, const char* f = "%.4g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace annulus::rom::detail
