// Uses the installed public headers only: units, scenario, derived quantities, rules.
#include <annulus/advisory/rules.hpp>
#include <annulus/geometry/derived.hpp>
#include <annulus/scenario/scenario.hpp>
#include <annulus/units/units.hpp>
#include <annulus/version.hpp>
#include <cstdio>

int main(int argc, char** argv) {
  if (argc < 3) return 2;
  const annulus::Scenario s = annulus::loadScenarioFile(argv[1]);
  const annulus::DerivedQuantities d = annulus::derive(s);
  const auto rules = annulus::advisory::RuleSet::fromFile(argv[2]);
  annulus::advisory::RuleContext ctx;
  ctx.point.frictionCoefficient = s.contact.frictionCoefficient;
  ctx.point.formationModulus_Pa = s.well.formation.youngsModulus_Pa;
  const auto fired = rules.evaluate(ctx);
  const double tq = annulus::units::toSI(1.0, "kft.lbf", annulus::units::Quantity::Torque);
  std::printf("annulus %s R0_mm=%.1f rules_fired=%zu kft.lbf=%.3f\n", annulus::kVersion,
              d.contact.equivalentRadius_m * 1e3, fired.size(), tq);
  return 0;
}
