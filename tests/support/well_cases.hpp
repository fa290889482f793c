#pragma once
// Wells built in code for the torque & drag tests: one pipe, one hole section, a given survey.
#include <cmath>
#include <vector>

#include "annulus/well/torque_drag.hpp"

namespace annulus::test {

inline constexpr double kPi = 3.14159265358979323846;
inline double deg(double d) { return d * kPi / 180.0; }

// A survey station as a well file gives it: MD m, inclination and azimuth in degrees.
struct StationDeg {
  double md_m, inclination_deg, azimuth_deg;
};

// 5 in drill pipe in 8.5 in open hole; mud 1200 kg/m3; the string reaches the survey's end.
inline well::Well simpleWell(const std::vector<StationDeg>& survey, double mu,
                             double mudDensity_kg_m3 = 1200.0) {
  well::Well w;
  w.name = "test";
  for (const StationDeg& s : survey)
    w.survey.push_back({s.md_m, deg(s.inclination_deg), deg(s.azimuth_deg)});
  const double end_m = w.survey.back().md_m;
  w.holeSections.push_back({0.0, end_m, 0.2159, mu, false});
  well::StringComponent c;
  c.name = "pipe";
  c.length_m = end_m;
  c.outerDiameter_m = 0.127;
  c.innerDiameter_m = 0.1086;
  w.stringComponents.push_back(c);
  w.mudDensity_kg_m3 = mudDensity_kg_m3;
  w.bitDepth_m = end_m;
  return w;
}

inline well::OperationResult solveOp(const well::Well& w, well::Operation op,
                                     double maxStep_m = 1.0) {
  const well::Trajectory path(w.survey);
  well::TorqueDragOptions o;
  o.maxStep_m = maxStep_m;
  return well::solve(well::buildGrid(w, path, w.bitDepth_m, o), op);
}

inline well::Operation op(well::OperationKind k, double wob_N = 0.0, double bitTorque_Nm = 0.0) {
  well::Operation o;
  o.kind = k;
  o.weightOnBit_N = wob_N;
  o.bitTorque_Nm = bitTorque_Nm;
  return o;
}

}  // namespace annulus::test
