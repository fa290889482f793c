#pragma once
// The scenario: a typed, validated run description (docs/interfaces.md "Scenario file").
// SI inside; the unit is in every field name. Loaded from YAML by loadScenario*.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "annulus/core/error.hpp"
#include "annulus/scenario/choices.hpp"

namespace annulus {

const char* toString(LateralSupport v);
const char* toString(RheologyModel v);
const char* toString(Integrator v);
const char* toString(LinearSolverPath v);

struct ElasticMaterial {
  double youngsModulus_Pa = 0.0;
  double poissonRatio = 0.0;
  double density_kg_m3 = 0.0;
};

struct WellSpec {
  double holeDiameter_m = 0.0;
  double inclination_deg = 90.0;  // 90 = horizontal
  ElasticMaterial formation;      // density defaults to 2600 kg/m3 (docs/physics.md sec. 1)
};

struct StringSpec {
  double length_m = 0.0;
  double outerDiameter_m = 0.0;
  double innerDiameter_m = 0.0;
  ElasticMaterial material;
  int elements = 0;
};

struct RheologySpec {
  RheologyModel model = RheologyModel::Newtonian;
  double kinematicViscosity_m2_s = 0.0;  // newtonian
  double consistencyIndex_Pa_sn = 0.0;   // power_law, herschel_bulkley: K
  double flowBehaviourIndex = 1.0;       // power_law, herschel_bulkley: n
  double plasticViscosity_Pa_s = 0.0;    // bingham
  double yieldStress_Pa = 0.0;           // bingham, herschel_bulkley
};

struct FluidSpec {
  double density_kg_m3 = 0.0;
  RheologySpec rheology;
  double flowRate_L_min = 0.0;
  double particleSpacing_m = 0.0;
  int strips = 0;
};

struct OperationSpec {
  double rotarySpeed_rpm = 0.0;
  double feedForce_N = 0.0;
  double pumpPressure_Pa = 0.0;
  double sealTorque_Nm = 0.0;  // rig no-load (seal) torque added at the top drive
  double rampTime_s = 0.0;     // top-drive speed ramp from 0 to rotarySpeed_rpm
};

struct ContactSpec {
  double frictionCoefficient = 0.0;
  double bitFrictionCoefficient = 0.0;
  double dampingCoefficient_Ns_m3 = 0.0;    // C in f_n = K d^1.5 + C ddot |ddot|^(m1-1) d^m2
  double dampingExponentVelocity = 1.0;     // m1
  double dampingExponentIndentation = 2.0;  // m2
  double slipRegularisation_m_s = 0.0;      // regularised Coulomb: full mu above this slip speed
};

struct BoundarySpec {
  LateralSupport topLateral = LateralSupport::Centred;
  LateralSupport bitLateral = LateralSupport::Centred;
};

struct SimulationSpec {
  double endTime_s = 0.0;
  double outputInterval_s = 0.0;
  double timeStep_s = 0.0;        // 0: chosen by the solver
  double averagingStart_s = 0.0;  // start of the averaging window for summary statistics
  Integrator integrator = Integrator::GeneralizedAlpha;
  LinearSolverPath linearSolver = LinearSolverPath::Recursive;
  double rhoInfinity = 0.8;  // generalised-alpha spectral radius at infinity
  std::uint64_t seed = 1;    // every random choice derives from this
};

struct ModalSpec {
  int modes = 10;
  double supportAngle_deg = 20.0;      // wellbore as spring supports (docs/physics.md sec. 6)
  double supportStiffness_N_m2 = 0.0;  // lateral spring per unit length; 0 = none
};

struct Scenario {
  std::string name;
  WellSpec well;
  StringSpec string;
  std::optional<FluidSpec> fluid;  // absent: dry run
  OperationSpec operation;
  ContactSpec contact;
  BoundarySpec boundary;
  SimulationSpec simulation;
  ModalSpec modal;
  // Defaults that were applied because the file did not give the key: "key.path = value".
  std::vector<std::string> appliedDefaults;
};

// Parses and validates. Throws InputError listing every problem (key path, value, allowed range).
Scenario loadScenarioFile(const std::string& path);
Scenario loadScenarioText(const std::string& yamlText, const std::string& sourceName = "<text>");

// Stable hash of the resolved scenario (hex), for caching calibration runs and provenance.
std::string scenarioHash(const Scenario& s);

}  // namespace annulus
