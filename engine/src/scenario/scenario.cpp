// YAML scenario loader: schema, ranges, did-you-mean for unknown keys (docs/interfaces.md).
#include "annulus/scenario/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "annulus/scenario/scenario_json.hpp"
#include "annulus/units/units.hpp"
#include "core/yaml_reader.hpp"

namespace annulus {

const char* toString(LateralSupport v) { return v == LateralSupport::Centred ? "centred" : "free"; }
const char* toString(RheologyModel v) {
  switch (v) {
    case RheologyModel::Newtonian:
      return "newtonian";
    case RheologyModel::PowerLaw:
      return "power_law";
    case RheologyModel::Bingham:
      return "bingham";
    case RheologyModel::HerschelBulkley:
      return "herschel_bulkley";
  }
  return "?";
}
const char* toString(Integrator v) {
  return v == Integrator::GeneralizedAlpha ? "generalized_alpha" : "explicit";
}
const char* toString(LinearSolverPath v) {
  return v == LinearSolverPath::Recursive ? "recursive" : "sparse";
}

namespace {

using yamlio::MapReader;

void readMaterial(MapReader& r, ElasticMaterial& m, std::optional<double> defaultDensity) {
  m.youngsModulus_Pa = r.number("youngs_modulus_Pa", 1e6, 1e13, "Pa", std::nullopt, true);
  m.poissonRatio = r.number("poisson_ratio", 0.0, 0.5, "", std::nullopt, false, true);
  m.density_kg_m3 = r.number("density_kg_m3", 100.0, 30000.0, "kg/m3", defaultDensity);
}

void readRheology(MapReader& rh, RheologySpec& r) {
  const int model =
      rh.choice("model", {"newtonian", "power_law", "bingham", "herschel_bulkley"}, std::nullopt);
  switch (model) {
    case 0:
      r.model = RheologyModel::Newtonian;
      r.kinematicViscosity_m2_s =
          rh.number("kinematic_viscosity_m2_s", 0.0, 1.0, "m2/s", std::nullopt, true);
      break;
    case 1:
      r.model = RheologyModel::PowerLaw;
      r.consistencyIndex_Pa_sn =
          rh.number("consistency_index_Pa_sn", 0.0, 100.0, "Pa.s^n", std::nullopt, true);
      r.flowBehaviourIndex = rh.number("flow_behaviour_index", 0.0, 2.0, "", std::nullopt, true);
      break;
    case 2:
      r.model = RheologyModel::Bingham;
      r.plasticViscosity_Pa_s =
          rh.number("plastic_viscosity_Pa_s", 0.0, 10.0, "Pa.s", std::nullopt, true);
      r.yieldStress_Pa = rh.number("yield_stress_Pa", 0.0, 1000.0, "Pa", std::nullopt);
      break;
    case 3:
      r.model = RheologyModel::HerschelBulkley;
      r.consistencyIndex_Pa_sn =
          rh.number("consistency_index_Pa_sn", 0.0, 100.0, "Pa.s^n", std::nullopt, true);
      r.flowBehaviourIndex = rh.number("flow_behaviour_index", 0.0, 2.0, "", std::nullopt, true);
      r.yieldStress_Pa = rh.number("yield_stress_Pa", 0.0, 1000.0, "Pa", std::nullopt);
      break;
    default:
      break;
  }
}

void readWell(MapReader& top, Scenario& s) {
  if (auto w = top.child("well", true)) {
    s.well.holeDiameter_m = w->number("hole_diameter_m", 0.0, 2.0, "m", std::nullopt, true);
    s.well.inclination_deg = w->number("inclination_deg", 0.0, 180.0, "deg", 90.0);
    if (auto f = w->child("formation", true)) {
      readMaterial(*f, s.well.formation, 2600.0);
      f->finish();
    }
    w->finish();
  }
}

void readString(MapReader& top, Scenario& s) {
  if (auto st = top.child("string", true)) {
    s.string.length_m = st->number("length_m", 0.0, 20000.0, "m", std::nullopt, true);
    s.string.outerDiameter_m = st->number("outer_diameter_m", 0.0, 2.0, "m", std::nullopt, true);
    s.string.innerDiameter_m = st->number("inner_diameter_m", 0.0, 2.0, "m", std::nullopt);
    if (auto m = st->child("material", true)) {
      readMaterial(*m, s.string.material, std::nullopt);
      m->finish();
    }
    s.string.elements = st->integer("elements", 2, 100000, std::nullopt);
    st->finish();
  }
}

void readFluid(MapReader& top, Scenario& s) {
  if (auto fl = top.child("fluid", false)) {
    FluidSpec f;
    f.density_kg_m3 = fl->number("density_kg_m3", 0.0, 5000.0, "kg/m3", std::nullopt, true);
    if (auto rh = fl->child("rheology", true)) {
      readRheology(*rh, f.rheology);
      rh->finish();
    }
    f.flowRate_L_min = fl->number("flow_rate_L_min", 0.0, 20000.0, "L/min", std::nullopt);
    f.particleSpacing_m = fl->number("particle_spacing_m", 0.0, 0.1, "m", std::nullopt, true);
    f.strips = fl->integer("strips", 1, 10000, std::nullopt);
    fl->finish();
    s.fluid = f;
  }
}

void readOperation(MapReader& top, Scenario& s) {
  if (auto op = top.child("operation", true)) {
    s.operation.rotarySpeed_rpm = op->number("rotary_speed_rpm", 0.0, 3000.0, "rpm", std::nullopt);
    s.operation.feedForce_N = op->number("feed_force_N", 0.0, 2e6, "N", std::nullopt);
    s.operation.pumpPressure_Pa = op->number("pump_pressure_Pa", 0.0, 2e8, "Pa", 0.0);
    s.operation.sealTorque_Nm = op->number("seal_torque_Nm", 0.0, 1e5, "N.m", 0.0);
    s.operation.rampTime_s = op->number("ramp_time_s", 0.0, 1e5, "s", 0.2);
    op->finish();
  }
}

void readContact(MapReader& top, Scenario& s) {
  if (auto c = top.child("contact", true)) {
    s.contact.frictionCoefficient = c->number("friction_coefficient", 0.0, 2.0, "", std::nullopt);
    s.contact.bitFrictionCoefficient =
        c->number("bit_friction_coefficient", 0.0, 2.0, "", s.contact.frictionCoefficient);
    s.contact.dampingCoefficient_Ns_m3 =
        c->number("damping_coefficient_N_s_m3", 0.0, 1e20, "N.s/m3", 1.0e13);
    s.contact.dampingExponentVelocity = c->number("damping_exponent_velocity", 0.0, 3.0, "", 1.0);
    s.contact.dampingExponentIndentation =
        c->number("damping_exponent_indentation", 0.0, 3.0, "", 2.0);
    s.contact.slipRegularisation_m_s =
        c->number("slip_regularisation_m_s", 0.0, 10.0, "m/s", 0.01, true);
    c->finish();
  }
}

void readBoundary(MapReader& top, Scenario& s) {
  if (auto b = top.child("boundary", false)) {
    const int t = b->choice("top_lateral", {"centred", "free"}, 0);
    const int bit = b->choice("bit_lateral", {"centred", "free"}, 0);
    s.boundary.topLateral = t == 1 ? LateralSupport::Free : LateralSupport::Centred;
    s.boundary.bitLateral = bit == 1 ? LateralSupport::Free : LateralSupport::Centred;
    b->finish();
  } else {
    s.appliedDefaults.push_back("boundary.top_lateral = centred");
    s.appliedDefaults.push_back("boundary.bit_lateral = centred");
  }
}

void readSimulation(MapReader& top, Scenario& s) {
  if (auto sim = top.child("simulation", true)) {
    SimulationSpec& m = s.simulation;
    m.endTime_s = sim->number("end_time_s", 0.0, 1e6, "s", std::nullopt, true);
    m.outputInterval_s = sim->number("output_interval_s", 0.0, 1e6, "s", std::nullopt, true);
    m.timeStep_s = sim->number("time_step_s", 0.0, 1.0, "s", 0.0);
    const double endT = std::isfinite(m.endTime_s) ? m.endTime_s : 0.0;
    m.averagingStart_s = sim->number("averaging_start_s", 0.0, 1e6, "s", 0.5 * endT);
    const int integ = sim->choice("integrator", {"generalized_alpha", "explicit"}, 0);
    m.integrator =
        integ == 1 ? Integrator::ExplicitCentralDifference : Integrator::GeneralizedAlpha;
    const int ls = sim->choice("linear_solver", {"recursive", "sparse"}, 0);
    m.linearSolver = ls == 1 ? LinearSolverPath::Sparse : LinearSolverPath::Recursive;
    m.rhoInfinity = sim->number("rho_infinity", 0.0, 1.0, "", 0.8);
    m.seed = sim->unsignedInteger("seed", 1);
    sim->finish();
  }
}

void readModal(MapReader& top, Scenario& s) {
  if (auto mo = top.child("modal", false)) {
    s.modal.modes = mo->integer("modes", 1, 500, 10);
    s.modal.supportAngle_deg = mo->number("support_angle_deg", 0.0, 180.0, "deg", 20.0);
    s.modal.supportStiffness_N_m2 = mo->number("support_stiffness_N_m2", 0.0, 1e13, "N/m2", 0.0);
    mo->finish();
  }
}

// Cross-field checks, once every field has been read without a problem.
void checkAcrossFields(const Scenario& s, ProblemList& problems) {
  if (!(s.string.outerDiameter_m < s.well.holeDiameter_m))
    problems.add("string.outer_diameter_m", "value " + formatNumber(s.string.outerDiameter_m) +
                                                " must be smaller than well.hole_diameter_m = " +
                                                formatNumber(s.well.holeDiameter_m) + " m");
  if (!(s.string.innerDiameter_m < s.string.outerDiameter_m))
    problems.add("string.inner_diameter_m", "value " + formatNumber(s.string.innerDiameter_m) +
                                                " must be smaller than string.outer_diameter_m = " +
                                                formatNumber(s.string.outerDiameter_m) + " m");
  if (s.simulation.outputInterval_s > s.simulation.endTime_s)
    problems.add("simulation.output_interval_s", "value " +
                                                     formatNumber(s.simulation.outputInterval_s) +
                                                     " must not exceed simulation.end_time_s = " +
                                                     formatNumber(s.simulation.endTime_s) + " s");
  if (s.simulation.averagingStart_s >= s.simulation.endTime_s)
    problems.add("simulation.averaging_start_s", "value " +
                                                     formatNumber(s.simulation.averagingStart_s) +
                                                     " must be before simulation.end_time_s = " +
                                                     formatNumber(s.simulation.endTime_s) + " s");
  if (s.fluid) {
    const double clearance = 0.5 * (s.well.holeDiameter_m - s.string.outerDiameter_m);
    if (s.fluid->particleSpacing_m > 0.5 * clearance)
      problems.add("fluid.particle_spacing_m",
                   "value " + formatNumber(s.fluid->particleSpacing_m) +
                       " m leaves fewer than 2 particles across the radial clearance of " +
                       formatNumber(clearance) + " m; allowed (0, " +
                       formatNumber(0.5 * clearance) + "] m");
  }
}

Scenario parse(const YAML::Node& root, ProblemList& problems) {
  Scenario s;
  MapReader top(root, "", problems, s.appliedDefaults);
  s.name = top.text("name", std::string("unnamed"));
  // Block by block, in the file's documented order (the applied defaults are listed in it).
  readWell(top, s);
  readString(top, s);
  readFluid(top, s);
  readOperation(top, s);
  readContact(top, s);
  readBoundary(top, s);
  readSimulation(top, s);
  readModal(top, s);
  top.finish();
  if (problems.empty()) checkAcrossFields(s, problems);
  return s;
}

Scenario loadFromNode(const YAML::Node& root, const std::string& source) {
  ProblemList problems;
  if (!root.IsMap()) throw InputError(source, "scenario must be a YAML mapping of blocks");
  Scenario s = parse(root, problems);
  problems.throwIfAny();
  return s;
}

}  // namespace

Scenario loadScenarioText(const std::string& yamlText, const std::string& sourceName) {
  YAML::Node root;
  try {
    root = YAML::Load(yamlText);
  } catch (const YAML::Exception& e) {
    throw InputError(sourceName, std::string("not valid YAML: ") + e.what());
  }
  return loadFromNode(root, sourceName);
}

Scenario loadScenarioFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  return loadScenarioText(ss.str(), path);
}

std::string scenarioHash(const Scenario& s) {
  // FNV-1a 64 over the canonical JSON of the resolved scenario (sorted keys, shortest doubles).
  const std::string canon = scenarioToJsonText(s, /*includeDefaults=*/false);
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : canon) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace annulus
