#pragma once
// Soft-string torque & drag along the minimum-curvature path (docs/torque-drag.md sec. 2,
// after Johancsik, Friesen & Dawson 1984): the string lies on the wall, the normal force per
// metre is N = |F dt/ds + w (e_z - (e_z.t) t)|, friction mu N splits between the axial and the
// tangential direction by the velocity ratio; integrated from the bit up.
// The API is plain structs so that a service (an RPC) is a thin adapter over it.
#include <optional>
#include <string>
#include <vector>

#include "annulus/well/buckling.hpp"
#include "annulus/well/trajectory.hpp"
#include "annulus/well/well.hpp"

namespace annulus::well {

enum class OperationKind {
  PickUp,
  SlackOff,
  RotatingOffBottom,
  Drilling,
  Sliding,
  TrippingRotating
};
const char* toString(OperationKind k);  // "pick_up", "slack_off", ... (the JSON keys)
const std::vector<OperationKind>& allOperations();

struct Operation {
  OperationKind kind = OperationKind::PickUp;
  double weightOnBit_N = 0.0;    // drilling, sliding
  double bitTorque_Nm = 0.0;     // drilling
  double tripSpeed_m_s = 0.0;    // tripping_rotating: > 0 pulling out, < 0 running in
  double rotarySpeed_rpm = 0.0;  // tripping_rotating
  double friction = -1.0;        // >= 0: this coefficient in every cell (broomstick)
  double casedFriction = -1.0;   // >= 0: in every cased cell (calibration); after `friction`
  double openFriction = -1.0;    // >= 0: in every open-hole cell
  // An interval whose friction torque comes from elsewhere (the surrogate, section.hpp): no
  // soft-string torque inside it; torque_Nm is added at its top. Its ends must be grid nodes
  // (TorqueDragOptions::extraBreakpoints_m).
  struct TorqueInterval {
    double topMd_m = 0.0, bottomMd_m = 0.0, torque_Nm = 0.0;
  };
  std::optional<TorqueInterval> torqueInterval;
};
// The operation with the well file's operating parameters.
Operation operationFor(OperationKind kind, const WellOperations& p);

struct TorqueDragOptions {
  // Largest integration step; cells also break at survey stations, hole-section joints and
  // component joints. 1 m converges the surface figures to < 1e-7 relative
  // (tests/verification/well_convergence_test.cpp).
  double maxStep_m = 1.0;
  // Friction coefficients used instead of the hole sections' (broomstick, calibration);
  // negative = the section's own.
  double casedFriction = -1.0;
  double openFriction = -1.0;
  // More MDs where cells must break (a surrogate interval's ends).
  std::vector<double> extraBreakpoints_m;
};

// The string at one bit depth, cut into integration cells with everything an operation needs
// (geometry at the nodes and cell midpoints, weight, friction, radii, buckling limits): built
// once, then each operation is a cheap sweep from the bit up.
struct StringGrid {
  // What the normal force needs of the path at a point: with t the tangent and k = dt/ds
  // (k is normal to t), |F k + w (e_z - t_z t)|^2 = F^2 |k|^2 + 2 F w k_z + w^2 (1 - t_z^2).
  struct Geometry {
    double tz;       // t . e_z = cos(inclination)
    double kz_1_m;   // k . e_z (< 0: the path curves toward the high side, a build)
    double kk_1_m2;  // |k|^2, the curvature squared
  };
  struct Cell {
    double topMd_m;
    double length_m;
    Geometry top, mid, bottom;  // evaluated inside the cell's own arc
    double weight_N_m;          // buoyed
    double friction;            // mu
    double torqueRadius_m;
    double bendingStiffness_Nm2;
    double radialClearance_m;
    int component;    // index into Well::stringComponents (from the bit up)
    int holeSection;  // index into Well::holeSections
    bool cased;
  };
  std::vector<Cell> cells;  // from the surface down
  double bitDepth_m = 0.0;
};

// The string with its bit at bitDepth_m (the top component lengthened or shortened to reach the
// surface). bitDepth_m must be within (0, hole bottom].
StringGrid buildGrid(const Well& w, const Trajectory& path, double bitDepth_m,
                     const TorqueDragOptions& o = {});

struct StationResult {
  double md_m;
  double tension_N;  // effective tension (compression negative)
  double torque_Nm;
  double sideForce_N_m;  // wall contact force per length
  BucklingState buckling;
  double sinusoidalLimit_N;  // compressive force at which the string buckles sinusoidally
  double helicalLimit_N;
};

struct BuckledInterval {
  double topMd_m, bottomMd_m;
  BucklingState worst;
};

struct OperationResult {
  OperationKind kind;
  double hookload_N = 0.0;  // block weight excluded
  double surfaceTorque_Nm = 0.0;
  std::vector<StationResult> stations;  // from the surface down, one per grid node
  std::vector<BuckledInterval> buckled;
};

// One operation; when stations is false only the surface figures are kept.
OperationResult solve(const StringGrid& g, const Operation& op, bool stations = true);
// Several operations over the same grid in one sweep, surface figures only (the broomstick):
// the same arithmetic as solve(), interleaved so that the sweeps overlap in the CPU.
std::vector<OperationResult> solveSurface(const StringGrid& g, const std::vector<Operation>& ops);

struct TorqueDragReport {
  double bitDepth_m = 0.0;
  std::vector<OperationResult> operations;  // allOperations() order; tripping_rotating only
                                            // when the well gives a trip speed and rpm
};
TorqueDragReport analyse(const Well& w, const TorqueDragOptions& o = {});

}  // namespace annulus::well
