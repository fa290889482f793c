// `annulus validate SCENARIO.yaml [--json]`: every problem with its key path (exit 2), or the
// resolved inputs and the derived quantities (exit 0).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "annulus/geometry/derived.hpp"
#include "annulus/scenario/scenario.hpp"
#include "annulus/scenario/scenario_json.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

nlohmann::json derivedJson(const DerivedQuantities& d) {
  const SectionProperties& s = d.section;
  nlohmann::json j = {{"hole_radius_m", s.holeRadius_m},
                      {"outer_radius_m", s.outerRadius_m},
                      {"inner_radius_m", s.innerRadius_m},
                      {"radial_clearance_m", s.radialClearance_m},
                      {"steel_area_m2", s.steelArea_m2},
                      {"second_moment_m4", s.secondMoment_m4},
                      {"polar_moment_m4", s.polarMoment_m4},
                      {"bending_stiffness_EI_N_m2", s.bendingStiffness_Nm2},
                      {"torsional_stiffness_GJ_N_m2", s.torsionalStiffness_Nm2},
                      {"axial_stiffness_EA_N", s.axialStiffness_N},
                      {"steel_mass_per_length_kg_m", s.steelMassPerLength_kg_m},
                      {"equivalent_contact_radius_R0_m", d.contact.equivalentRadius_m},
                      {"effective_modulus_Pa", d.contact.effectiveModulus_Pa},
                      {"hertz_stiffness_K_N_m1_5", d.contact.hertzStiffness_N_m1_5},
                      {"rotary_speed_rad_s", d.omega_rad_s},
                      {"dry_weight_per_length_N_m", d.dryWeightPerLength_N_m},
                      {"buoyed_weight_per_length_N_m", d.buoyedWeightPerLength_N_m},
                      {"soft_string_torque_Nm", d.softStringTorque_Nm},
                      {"sliding_soft_string_torque_Nm", d.slidingSoftStringTorque_Nm},
                      {"euler_buckling_load_N", d.eulerBucklingLoad_N}};
  if (d.fluid) {
    const FluidLoading& f = *d.fluid;
    j["internal_fluid_mass_per_length_kg_m"] = f.internalMassPerLength_kg_m;
    j["confinement_coefficient_Cm"] = f.confinementCoefficient;
    j["annular_added_mass_per_length_kg_m"] = f.annularAddedMassPerLength_kg_m;
    j["flow_rate_m3_s"] = f.flowRate_m3_s;
    j["annular_mean_velocity_m_s"] = f.annularMeanVelocity_m_s;
    j["reference_kinematic_viscosity_m2_s"] = f.referenceKinematicViscosity_m2_s;
    j["couette_reynolds"] = f.couetteReynolds;
    j["taylor_number"] = f.taylorNumber;
    j["axial_reynolds"] = f.axialReynolds;
    j["taylor_vortices_expected"] = f.taylorVorticesExpected;
  }
  return j;
}

struct Row {
  const char* label;
  double value;
  double scale;
  const char* unit;
};

int run(const Args& args) {
  const std::string path = args.positional(0, "SCENARIO.yaml");
  const Scenario s = loadScenarioFile(path);
  const DerivedQuantities d = derive(s);
  if (args.has("json")) {
    nlohmann::json out;
    out["valid"] = true;
    out["scenario"] = nlohmann::json::parse(scenarioToJsonText(s));
    out["scenario_hash"] = scenarioHash(s);
    out["derived"] = derivedJson(d);
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << "scenario '" << s.name << "' (" << path << ") is valid; hash " << scenarioHash(s)
            << "\n\n";
  std::cout << "inputs (SI, resolved):\n"
            << nlohmann::json::parse(scenarioToJsonText(s, false)).dump(2) << "\n\n";
  if (!s.appliedDefaults.empty()) {
    std::cout << "defaults applied (not in the file):\n";
    for (const auto& x : s.appliedDefaults) std::cout << "  " << x << "\n";
    std::cout << "\n";
  }
  std::vector<Row> rows = {
      {"hole radius R1", d.section.holeRadius_m, 1e3, "mm"},
      {"pipe outer radius R2", d.section.outerRadius_m, 1e3, "mm"},
      {"pipe inner radius Ri", d.section.innerRadius_m, 1e3, "mm"},
      {"radial clearance R1-R2", d.section.radialClearance_m, 1e3, "mm"},
      {"steel area A_s", d.section.steelArea_m2, 1e4, "cm2"},
      {"second moment I", d.section.secondMoment_m4, 1e8, "cm4"},
      {"bending stiffness EI", d.section.bendingStiffness_Nm2, 1, "N m2"},
      {"torsional stiffness GJ", d.section.torsionalStiffness_Nm2, 1, "N m2"},
      {"axial stiffness EA", d.section.axialStiffness_N, 1, "N"},
      {"steel mass per length", d.section.steelMassPerLength_kg_m, 1, "kg/m"},
      {"equivalent contact radius R0", d.contact.equivalentRadius_m, 1e3, "mm"},
      {"effective modulus E*", d.contact.effectiveModulus_Pa, 1e-9, "GPa"},
      {"Hertz stiffness K", d.contact.hertzStiffness_N_m1_5, 1, "N/m^1.5"},
      {"rotary speed omega", d.omega_rad_s, 1, "rad/s"},
      {"dry weight per length", d.dryWeightPerLength_N_m, 1, "N/m"},
      {"buoyed weight per length w_b", d.buoyedWeightPerLength_N_m, 1, "N/m"},
      {"soft-string torque mu w_b L R2", d.softStringTorque_Nm, 1, "N m"},
      {"  sliding (contact at atan mu)", d.slidingSoftStringTorque_Nm, 1, "N m"},
      {"Euler buckling load (pinned)", d.eulerBucklingLoad_N, 1, "N"},
  };
  if (d.fluid) {
    const FluidLoading& f = *d.fluid;
    rows.push_back({"internal fluid mass", f.internalMassPerLength_kg_m, 1, "kg/m"});
    rows.push_back({"confinement coefficient C_m", f.confinementCoefficient, 1, "-"});
    rows.push_back({"annular added mass C_m rho A_o", f.annularAddedMassPerLength_kg_m, 1, "kg/m"});
    rows.push_back({"flow rate Q", f.flowRate_m3_s * 6e4, 1, "L/min"});
    rows.push_back({"annular mean velocity", f.annularMeanVelocity_m_s, 1, "m/s"});
    rows.push_back(
        {"reference kinematic viscosity", f.referenceKinematicViscosity_m2_s, 1, "m2/s"});
    rows.push_back({"Couette Reynolds omega R2 c/nu", f.couetteReynolds, 1, "-"});
    rows.push_back({"Taylor number omega^2 R2 c^3/nu^2", f.taylorNumber, 1, "-"});
    rows.push_back({"axial Reynolds V 2c/nu", f.axialReynolds, 1, "-"});
  }
  std::cout << "derived quantities:\n";
  for (const Row& r : rows) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "  %-36s %14.6g %s\n", r.label, r.value * r.scale, r.unit);
    std::cout << buf;
  }
  if (d.fluid) {
    std::cout
        << "  regime: "
        << (d.fluid->taylorVorticesExpected
                ? "Ta > 1700: Taylor vortices expected, a laminar 2-D strip is outside its validity"
                : "Ta <= 1700: laminar Couette flow, 2-D strips valid")
        << "\n";
  }
  return kExitOk;
}

const Registrar reg({"validate",
                     "annulus validate SCENARIO.yaml [--json]",
                     "Checks a scenario; prints every problem with its key path (exit 2), or the "
                     "resolved inputs and derived quantities (exit 0).",
                     {},
                     {"json"},
                     run});

}  // namespace
}  // namespace annulus::cli
