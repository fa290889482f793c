// Broomstick sweep (docs/torque-drag.md sec. 4): one grid per bit depth, every friction
// coefficient and operation swept over it without station output.
#include "annulus/well/broomstick.hpp"

#include <cmath>

namespace annulus::well {

std::vector<double> depthRange(double from_m, double to_m, double step_m, const std::string& path) {
  if (!(std::isfinite(from_m) && std::isfinite(to_m) && std::isfinite(step_m)))
    throw InputError(path, "FROM, TO and STEP must be finite numbers");
  if (!(step_m > 0.0)) throw InputError(path, "STEP " + formatNumber(step_m) + " m must be > 0");
  if (to_m < from_m)
    throw InputError(
        path, "TO " + formatNumber(to_m) + " m is above FROM " + formatNumber(from_m) + " m");
  const double n = std::floor((to_m - from_m) / step_m + 1e-9);
  if (n > 100000.0) throw InputError(path, "more than 100000 depths; allowed up to 100000");
  std::vector<double> d;
  for (int i = 0; i <= static_cast<int>(n); ++i) d.push_back(from_m + i * step_m);
  return d;
}

std::vector<BroomstickPoint> broomstick(const Well& w, const std::vector<double>& frictions,
                                        const std::vector<double>& depths_m,
                                        const TorqueDragOptions& o) {
  const Trajectory path(w.survey);
  std::vector<BroomstickPoint> out;
  out.reserve(frictions.size() * depths_m.size());
  for (double d : depths_m) {
    const StringGrid g = buildGrid(w, path, d, o);
    std::vector<Operation> ops;
    for (double mu : frictions)
      for (OperationKind k :
           {OperationKind::PickUp, OperationKind::SlackOff, OperationKind::RotatingOffBottom}) {
        Operation op;
        op.kind = k;
        op.friction = mu;
        ops.push_back(op);
      }
    const std::vector<OperationResult> r = solveSurface(g, ops);
    for (std::size_t m = 0; m < frictions.size(); ++m)
      out.push_back({d, frictions[m], r[3 * m].hookload_N, r[3 * m + 1].hookload_N,
                     r[3 * m + 2].hookload_N, r[3 * m + 2].surfaceTorque_Nm});
  }
  return out;
}

}  // namespace annulus::well
