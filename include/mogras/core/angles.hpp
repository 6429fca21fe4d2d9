#pragma once
// Angles: pi, degree/radian conversion and wrapping, spelled once for the whole code base.
// Angles are radians everywhere in the library; degrees appear only at the edges (BVH
// channels, option structs that say so in their member names, printed tables).
// See docs/architecture.md, "Modules".
#include <cmath>
#include <numbers>

namespace mogras {

inline constexpr double kPi = std::numbers::pi;

/// Degrees to radians.
constexpr double radians(double deg) {
  return deg * kPi / 180.0;
}
/// Radians to degrees.
constexpr double degrees(double rad) {
  return rad * 180.0 / kPi;
}

/// The angle a wrapped into (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2 * kPi : a;
}

}  // namespace mogras
