#pragma once
// The operating point: the eight inputs a prediction or a run is asked for (geometry is fixed per
// model). SI units, the unit in every name. Vocabulary below both engine/rom and
// engine/advisory; the key table and ranges are in annulus/rom/operating_point.hpp.

namespace annulus {

struct OperatingPoint {
  double rotarySpeed_rpm = 0.0;
  double feedForce_N = 0.0;
  double flowRate_L_min = 0.0;
  double kinematicViscosity_m2_s = 1e-6;
  double density_kg_m3 = 1000.0;
  double frictionCoefficient = 0.3621;
  double formationModulus_Pa = 52e9;
  double pumpPressure_Pa = 0.5e6;
};

}  // namespace annulus
