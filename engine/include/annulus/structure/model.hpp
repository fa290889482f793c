#pragma once
// The constant model of a drill string as a chain of beam nodes (Pinocchio style: this is the
// Model; solver workspaces are separate). docs/physics.md sec. 2, 3; docs/design.md "Structure".
//
// Axis convention (right-handed): z along the string axis, downhole, from the top drive
// (node 0) to the bit (last node); y up (gravity acts along -y in a horizontal well); x = y x z,
// which points to the LEFT when looking downhole. Positive spin phi is about +z, i.e. clockwise
// looking downhole (right-hand drilling rotation).
//
// Per node 6 DOF, in this order: x, y, z (m), sx = dx/dz, sy = dy/dz (bending slopes, rad,
// small), phi (spin angle, rad, large: it is just a coordinate; torsional strain is the
// difference between neighbours). Coordinates are displacements from the straight, centred,
// unstressed reference, so x, y are the lateral position of the centre relative to the hole axis.
#include <array>
#include <vector>

#include "annulus/core/constants.hpp"

namespace annulus::structure {

inline constexpr int kDofPerNode = 6;
enum Dof : int { kX = 0, kY = 1, kZ = 2, kSlopeX = 3, kSlopeY = 4, kPhi = 5 };

// One beam element between node e and node e+1 (Euler-Bernoulli bending in two planes, bar,
// torsion shaft). Bodies of a chain (pipe, BHA, ...) are runs of elements with their own section;
// rigid joints between bodies are shared nodes.
struct BeamSection {
  double length_m = 0;
  double bendingStiffness_Nm2 = 0;            // EI
  double torsionalStiffness_Nm2 = 0;          // GJ
  double axialStiffness_N = 0;                // EA
  double massPerLength_kg_m = 0;              // steel (moves in every translational direction)
  double lateralAddedMassPerLength_kg_m = 0;  // internal fluid + confined-annulus added mass
  double polarInertiaPerLength_kg_m = 0;      // rho J (spin inertia)
  double axialForce_N =
      0;  // effective tension (positive) in the reference state: geometric stiffness
};

// Rigid bodies lumped at a node (top drive rotor, bit): extra mass and spin inertia.
struct NodalMass {
  int node = 0;
  double mass_kg = 0;
  double polarInertia_kg_m2 = 0;
};

// A DOF held by a Lagrange multiplier. With a single-DOF constraint q_j = g(t) the multiplier is
// exactly the reaction of row j, so the solvers eliminate the row (keeping the 6x6 block
// structure) and report lambda from the residual (see StructureSolver::constraintReaction).
struct DofConstraint {
  enum class Kind { Fixed, PrescribedSpin };  // PrescribedSpin: phi(t) of the top-drive ramp
  int node = 0;
  int dof = 0;
  Kind kind = Kind::Fixed;
  double value = 0;  // Fixed: the held value
};

struct ContactLaw {
  double clearance_m = 0;                 // R1 - R2: the centre may move this far without contact
  double outerRadius_m = 0;               // R2: lever arm of the friction force
  double holeRadius_m = 0;                // R1
  double hertzStiffness_N_m1_5 = 0;       // K = 4/3 E* sqrt(R0), docs/physics.md sec. 3
  double damping_N_s_m3 = 0;              // C
  double dampingExponentVelocity = 1;     // m1
  double dampingExponentIndentation = 2;  // m2
  double frictionCoefficient = 0;         // string-wall mu
  double slipRegularisation_m_s = 0.01;   // Coulomb regularised: mu s / sqrt(s^2 + eps^2)
  bool enabled = true;
};

enum class DriveMode { PrescribedSpeed, PrescribedTorque };

struct DriveSpec {
  DriveMode mode = DriveMode::PrescribedSpeed;
  double omega_rad_s = 0;    // target spin rate (PrescribedSpeed)
  double rampTime_s = 0;     // linear ramp 0 -> omega
  double torque_Nm = 0;      // PrescribedTorque
  double sealTorque_Nm = 0;  // rig no-load torque opposing spin at the top drive
};

struct BitSpec {
  bool axiallySupported = true;    // bit face on rock: z of the bit is held; reaction = WOB
  double weightOnBit_N = 0;        // used for the bit-rock friction torque
  double frictionCoefficient = 0;  // bit-rock mu
  double faceRadius_m = 0;         // uniform pressure on a flat face: T = 2/3 mu W R
};

struct StructureModel {
  int nodes = 0;
  std::vector<BeamSection> elements;  // nodes - 1 entries
  std::vector<NodalMass> nodalMasses;
  std::vector<DofConstraint> constraints;
  ContactLaw contact;
  DriveSpec drive;
  BitSpec bit;
  int driveNode = 0;  // top drive
  // Distributed loads (per unit length, lumped to nodes by tributary length).
  double lateralWeight_N_m = 0;  // buoyed weight component along -y
  double axialWeight_N_m = 0;    // buoyed weight component along +z (downhole)
  double topAxialForce_N = 0;    // feed force applied at the top, along +z
  // Mass-proportional damping on the lateral translations only (c = rate * m): a small ambient
  // damping that does not act on rigid spin or axial motion, so it adds no torque.
  double lateralDampingRate_1_s = 0;
  bool gyroscopic = true;  // nodal gyroscopic moments rho J l Omega on the bending slopes

  int dofs() const { return kDofPerNode * nodes; }
  int bitNode() const { return nodes - 1; }
  double length_m() const;
  double nodeTributaryLength_m(int node) const;
};

// A model built from a scenario: structureModelFromScenario
// (annulus/run/physics_from_scenario.hpp).

// A uniform chain of `elements` equal elements with the given section (its length_m is ignored),
// total length length_m; no constraints, no loads, contact disabled. For tests and for callers
// that build their own boundary conditions.
StructureModel makeUniformChain(int elements, double length_m, const BeamSection& section);

// Mass-proportional lateral damping rate giving damping ratio zeta at the first pinned-pinned
// bending frequency of a uniform beam (docs/physics.md sec. 7).
double lateralDampingRateFor(double zeta, double length_m, double bendingStiffness_Nm2,
                             double massPerLength_kg_m);

// Spin angle and rate of the top-drive ramp at time t (PrescribedSpeed).
double drivePhi_rad(const DriveSpec& d, double t_s);
double driveOmega_rad_s(const DriveSpec& d, double t_s);

}  // namespace annulus::structure
