#pragma once
// The whole well at the surface during a rig operation, and the friction a measured figure gives
// (docs/torque-drag.md sec. 12): the one path the telemetry pipeline (StreamAdvisories, replay,
// WITS0) and the EstimateFriction RPC take when a well is configured. Expected figures: the
// soft-string above, the slim-hole section from the surrogate where it matches (torque), the bit
// torque when drilling, at the frame's bit depth. The estimate: the well's friction calibration
// (friction_calibration.hpp) of the coefficient of the hole at the bit from the one figure, the
// other coefficient held at the well file's.
#include <optional>
#include <string>

#include "annulus/advisory/types.hpp"
#include "annulus/well/friction_calibration.hpp"
#include "annulus/well/section.hpp"

namespace annulus::well {

struct SurfaceQuery {
  // PickUp or SlackOff (the figure is the hookload, block weight excluded), RotatingOffBottom or
  // Drilling (the figure is the surface torque).
  OperationKind kind = OperationKind::RotatingOffBottom;
  double bitDepth_m = 0.0;       // (0, hole bottom]
  double rotarySpeed_rpm = 0.0;  // rotating kinds: the surrogate's rpm
  double weightOnBit_N = 0.0;    // drilling
  double bitTorque_Nm = 0.0;     // drilling
  OperatingPoint conditions;     // the surrogate's flow, viscosity, formation, pump pressure
};

struct SurfaceExpectation {
  OperationKind kind = OperationKind::RotatingOffBottom;
  double bitDepth_m = 0.0;
  double hookload_N = 0.0;
  double surfaceTorque_Nm = 0.0;
  double surfaceTorqueSigma_Nm = 0.0;  // the section's sigma
  double bitTorque_Nm = 0.0;
  bool sectionFromSurrogate = false;
  std::string sectionNote;  // which model gave the section, or why soft-string throughout
  std::optional<Operation::TorqueInterval> section;
  bool torqueFigure() const {
    return kind == OperationKind::RotatingOffBottom || kind == OperationKind::Drilling;
  }
  double figure() const { return torqueFigure() ? surfaceTorque_Nm : hookload_N; }
};

// At the well file's friction. advisor may be null (soft-string throughout). InputError naming
// bit_depth_m outside (0, hole bottom], or kind not one of the four above.
SurfaceExpectation expectedAtSurface(const Well& w, const Advisor* advisor, const SurfaceQuery& q);

struct SurfaceFrictionEstimate {
  double friction = 0.0;      // the coefficient of the hole at the bit
  double sigma = 0.0;         // 1 sigma from the measurement's (and the section's) sigma
  bool openHole = false;      // which coefficient: the bit in open hole (else cased)
  double heldFriction = 0.0;  // the other coefficient, held at the well file's
  bool atBound = false;       // the figure lies outside what [lower, upper] spans
  double measured = 0.0;      // the figure (N or N m)
  double measuredSigma = 0.0;
  SurfaceExpectation expected;  // at the well file's friction
  std::string note;
};

// `measured`: hookload (block weight excluded) or surface torque (seal torque removed), with its
// 1 sigma. InputError for a non-finite figure or sigma <= 0; the estimate's sigma is infinite
// when the figure does not depend on the coefficient (nothing of the string in that hole).
SurfaceFrictionEstimate estimateSurfaceFriction(const Well& w, const Advisor* advisor,
                                                const SurfaceQuery& q, double measured,
                                                double measuredSigma,
                                                const FrictionCalibrationOptions& o = {});

// A figure's 1 sigma from a window of samples: their standard deviation, at least 1 % of the
// mean and at least `floor` (a perfectly steady window still carries the sensor's accuracy).
double measurementSigma(double mean, double sampleStd, double floor);

}  // namespace annulus::well
