// The surrogate's section inside the soft-string well (section.hpp; docs/torque-drag.md sec. 7).
#include "annulus/well/section.hpp"

#include <cmath>

#include "annulus/advisory/advisor.hpp"
#include "annulus/core/constants.hpp"
#include "annulus/rom/model.hpp"

namespace annulus::well {
namespace {

// The component holding md (from the bit up, the top one reaching the surface).
const StringComponent& componentAt(const Well& w, double md_m) {
  double bottom = w.bitDepth_m;
  for (const StringComponent& c : w.stringComponents) {
    if (md_m > bottom - c.length_m) return c;
    bottom -= c.length_m;
  }
  return w.stringComponents.back();
}

}  // namespace

SectionGeometry sectionGeometryOf(const Advisor& advisor) {
  const Scenario& s = advisor.model().data().baseScenario;
  return {s.well.holeDiameter_m, s.string.outerDiameter_m, s.string.innerDiameter_m,
          s.string.length_m, s.well.inclination_deg};
}

std::optional<SectionInterval> findSection(const Well& w, const Trajectory& path,
                                           const SectionGeometry& g, const SectionMatchOptions& o,
                                           std::string* why) {
  const double top_m = w.bitDepth_m - g.length_m;
  auto fail = [&](const std::string& msg) {
    if (why) *why = msg;
    return std::nullopt;
  };
  if (top_m < -1e-9) return fail("the string is shorter than the model's section");
  const int n = std::max(1, static_cast<int>(std::ceil(g.length_m / 0.5)));
  for (int i = 0; i <= n; ++i) {
    // Just inside the interval at its ends: the joints above and below may differ.
    const double md = std::clamp(top_m + g.length_m * i / n, top_m + 1e-6, w.bitDepth_m - 1e-6);
    const HoleSection& h = w.sectionAt(md);
    const StringComponent& c = componentAt(w, md);
    const double inc_deg = path.at(md).inclination_rad * 180.0 / kPi;
    if (std::abs(h.innerDiameter_m - g.holeDiameter_m) > o.diameterTolerance_m)
      return fail("hole diameter " + formatNumber(h.innerDiameter_m) + " m at MD " +
                  formatNumber(md) + " m is not the model's " + formatNumber(g.holeDiameter_m) +
                  " m");
    if (std::abs(c.outerDiameter_m - g.outerDiameter_m) > o.diameterTolerance_m ||
        std::abs(c.innerDiameter_m - g.innerDiameter_m) > o.diameterTolerance_m)
      return fail("pipe '" + c.name + "' at MD " + formatNumber(md) + " m is not the model's " +
                  formatNumber(g.outerDiameter_m) + "/" + formatNumber(g.innerDiameter_m) + " m");
    if (std::abs(inc_deg - g.inclination_deg) > o.inclinationTolerance_deg)
      return fail("inclination " + formatNumber(inc_deg) + " deg at MD " + formatNumber(md) +
                  " m is not the model's " + formatNumber(g.inclination_deg) + " deg");
  }
  return SectionInterval{std::max(0.0, top_m), w.bitDepth_m};
}

OperatingPoint sectionConditions(const Advisor& advisor) {
  const Scenario& base = advisor.model().data().baseScenario;
  OperatingPoint c;
  c.flowRate_L_min = base.fluid ? base.fluid->flowRate_L_min : 0.0;
  c.kinematicViscosity_m2_s = base.fluid ? base.fluid->rheology.kinematicViscosity_m2_s : 1e-6;
  c.formationModulus_Pa = base.well.formation.youngsModulus_Pa;
  c.pumpPressure_Pa = base.operation.pumpPressure_Pa;
  return c;
}

WellTorque torqueWithSection(const Well& w, const Advisor& advisor, OperationKind kind,
                             const OperatingPoint& conditions, const TorqueDragOptions& o,
                             const SectionMatchOptions& match) {
  const Trajectory path(w.survey);
  const SectionGeometry geo = sectionGeometryOf(advisor);
  std::string why;
  const auto iv = findSection(w, path, geo, match, &why);
  Operation op = operationFor(kind, w.operations);
  WellTorque out;
  out.bitTorque_Nm = kind == OperationKind::Drilling ? op.bitTorque_Nm : 0.0;
  TorqueDragOptions opts = o;
  if (iv) {
    if (!(w.operations.rotarySpeed_rpm > 0.0))
      throw InputError("operations.rotary_speed_rpm",
                       "value 0 rpm: the surrogate section needs the rotary speed (> 0 rpm)");
    OperatingPoint p = conditions;
    p.rotarySpeed_rpm = w.operations.rotarySpeed_rpm;
    p.feedForce_N = kind == OperationKind::Drilling ? w.operations.weightOnBit_N : 0.0;
    p.density_kg_m3 = w.mudDensity_kg_m3;
    p.frictionCoefficient = w.sectionAt(w.bitDepth_m - 1e-6).frictionCoefficient;
    const Prediction pred = advisor.predict(p);
    SectionTorque& s = out.section;
    s.fromSurrogate = true;
    s.interval = *iv;
    s.modelName = pred.modelName;
    s.modelVersion = pred.modelVersion;
    s.frictionTorque_Nm = pred.frictionTorque_Nm;
    s.contactForce_N = pred.contactForce_N;
    s.point = p;
    s.note = "MD " + formatNumber(iv->topMd_m) + "-" + formatNumber(iv->bottomMd_m) +
             " m from model " + pred.modelName + " " + pred.modelVersion;
    op.torqueInterval =
        Operation::TorqueInterval{iv->topMd_m, iv->bottomMd_m, pred.frictionTorque_Nm.mean};
    opts.extraBreakpoints_m.push_back(iv->topMd_m);
    out.surfaceTorqueSigma_Nm = pred.frictionTorque_Nm.std;
  } else {
    out.section.note = "soft-string throughout: " + why;
  }
  out.operation = solve(buildGrid(w, path, w.bitDepth_m, opts), op);
  out.surfaceTorque_Nm = out.operation.surfaceTorque_Nm;
  out.softStringTorque_Nm =
      out.surfaceTorque_Nm - out.bitTorque_Nm - (iv ? out.section.frictionTorque_Nm.mean : 0.0);
  return out;
}

}  // namespace annulus::well
