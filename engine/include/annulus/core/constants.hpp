#pragma once
// Physical and mathematical constants, for every module (no dependencies).

namespace annulus {

inline constexpr double kGravity_m_s2 = 9.80665;
inline constexpr double kPi = 3.14159265358979323846;

}  // namespace annulus
