#pragma once
// Buckling of a string in compression lying in an inclined, possibly curved hole
// (docs/torque-drag.md sec. 3): sinusoidal after Dawson & Paslay (1984), helical after Chen, Lin
// & Cheatham (1990), with the curved-hole form where compression presses the string onto the
// low side (Mitchell; He & Kyllingstad 1995).
namespace annulus::well {

enum class BucklingState { None, Sinusoidal, Helical };
const char* toString(BucklingState s);  // "none", "sinusoidal", "helical"

struct BucklingLimits {
  double sinusoidal_N;  // compressive force (positive) at the onset
  double helical_N;
};

// Near-vertical hole, where the inclined forms vanish with sin a (Wu, Juvkam-Wold & Lu 1993,
// after Lubinski): F_s = 2.55 (E I w^2)^(1/3), F_h = 5.55 (E I w^2)^(1/3).
BucklingLimits verticalHoleLimits(double bendingStiffness_Nm2, double weight_N_m);
// Straight hole: F_s = 2 sqrt(E I w sin a / r_c), F_h = 2 sqrt(2) sqrt(E I w sin a / r_c), each
// at least the near-vertical limit.
BucklingLimits straightHoleLimits(double bendingStiffness_Nm2, double weight_N_m,
                                  double inclination_rad, double radialClearance_m);
// Curved hole, compression pushing the string to the outside of the curve (build or turn
// sections): F_s = (4 E I k / r_c) (1 + sqrt(1 + w r_c sin a / (4 E I k^2))); reduces to the
// straight form as k -> 0. The helical limit keeps the straight-hole ratio sqrt(2). Both at least
// the near-vertical limit.
BucklingLimits curvedHoleLimits(double bendingStiffness_Nm2, double weight_N_m,
                                double inclination_rad, double radialClearance_m,
                                double curvature_1_m);
// tension_N < 0 is compression.
BucklingState classify(double tension_N, const BucklingLimits& l);

}  // namespace annulus::well
