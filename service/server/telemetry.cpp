#include "server/telemetry.hpp"

#include <cmath>
#include <numbers>
#include <set>

#include "annulus/units/units.hpp"
#include "server/validation.hpp"

namespace annulus::server {

FrameReading readFrame(const v1::TelemetryFrame& frame, const OperatingPoint& base,
                       ProblemList& problems) {
  FrameReading r;
  r.point = base;
  if (frame.time_unix_ms() < 0)
    problems.add("frame.time_unix_ms", "must be >= 0, got " + std::to_string(frame.time_unix_ms()));
  std::set<std::string> seen;
  std::optional<double> plasticViscosity_Pa_s;
  for (int i = 0; i < frame.channels_size(); ++i) {
    const v1::TelemetryChannel& c = frame.channels(i);
    const std::string path = "frame.channels[" + std::to_string(i) + "]";
    if (!problems.requireFinite(path + ".value", c.value())) continue;
    double si = 0.0;
    try {
      si = units::channelToSI(c.mnemonic(), c.value(), c.unit(), path);
    } catch (const InputError& e) {
      for (const InputProblem& p : e.problems()) problems.add(p.path, p.message);
      continue;
    }
    if (!seen.insert(c.mnemonic()).second) {
      problems.add(path + ".mnemonic", "'" + c.mnemonic() + "' appears twice in one frame");
      continue;
    }
    const std::string& m = c.mnemonic();
    if (m == "RPMA") {
      r.point.rotarySpeed_rpm = si * 60.0 / (2.0 * std::numbers::pi);  // rad/s -> rpm
    } else if (m == "WOBA") {
      r.point.feedForce_N = si;
    } else if (m == "MFIA") {
      r.point.flowRate_L_min = si * 60000.0;  // m3/s -> L/min
    } else if (m == "SPPA") {
      r.point.pumpPressure_Pa = si;
    } else if (m == "MDIA") {
      r.point.density_kg_m3 = si;
    } else if (m == "PV") {
      plasticViscosity_Pa_s = si;
    } else if (m == "TQA") {
      r.measuredTorque_Nm = si;
    } else {
      r.notes.push_back(m + " received; not an input of the model");
    }
  }
  if (plasticViscosity_Pa_s) {
    // The model takes a Newtonian kinematic viscosity (PHYSICS.md sec. 1); PV is the Bingham
    // plastic viscosity, the mud's high-shear Newtonian limit, so nu = PV / rho.
    if (r.point.density_kg_m3 > 0)
      r.point.kinematicViscosity_m2_s = *plasticViscosity_Pa_s / r.point.density_kg_m3;
  }
  checkOperatingPoint(r.point, "frame.point.", problems);
  return r;
}

}  // namespace annulus::server
