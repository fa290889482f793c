// Buckling limits of a string in compression (docs/torque-drag.md sec. 3).
#include "annulus/well/buckling.hpp"

#include <algorithm>
#include <cmath>

namespace annulus::well {

const char* toString(BucklingState s) {
  switch (s) {
    case BucklingState::None:
      return "none";
    case BucklingState::Sinusoidal:
      return "sinusoidal";
    case BucklingState::Helical:
      return "helical";
  }
  return "?";
}

BucklingLimits straightHoleLimits(double ei_Nm2, double w_N_m, double inclination_rad,
                                  double rc_m) {
  const double s = 2.0 * std::sqrt(ei_Nm2 * w_N_m * std::abs(std::sin(inclination_rad)) / rc_m);
  const BucklingLimits v = verticalHoleLimits(ei_Nm2, w_N_m);
  return {std::max(s, v.sinusoidal_N), std::max(std::sqrt(2.0) * s, v.helical_N)};
}

BucklingLimits verticalHoleLimits(double ei_Nm2, double w_N_m) {
  const double c = std::cbrt(ei_Nm2 * w_N_m * w_N_m);
  return {2.55 * c, 5.55 * c};
}

BucklingLimits curvedHoleLimits(double ei_Nm2, double w_N_m, double inclination_rad, double rc_m,
                                double k_1_m) {
  if (!(k_1_m > 0.0)) return straightHoleLimits(ei_Nm2, w_N_m, inclination_rad, rc_m);
  const double ws = w_N_m * std::abs(std::sin(inclination_rad));
  const double a = 4.0 * ei_Nm2 * k_1_m / rc_m;
  const double s = a * (1.0 + std::sqrt(1.0 + ws * rc_m / (4.0 * ei_Nm2 * k_1_m * k_1_m)));
  const BucklingLimits v = verticalHoleLimits(ei_Nm2, w_N_m);
  return {std::max(s, v.sinusoidal_N), std::max(std::sqrt(2.0) * s, v.helical_N)};
}

BucklingState classify(double tension_N, const BucklingLimits& l) {
  const double compression_N = -tension_N;
  if (compression_N > l.helical_N) return BucklingState::Helical;
  if (compression_N > l.sinusoidal_N) return BucklingState::Sinusoidal;
  return BucklingState::None;
}

}  // namespace annulus::well
