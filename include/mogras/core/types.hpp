#pragma once
// Eigen aliases used across mogras. Units: metres, radians, seconds; +Z up; right-handed.
// See docs/architecture.md, "Modules".
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>

namespace mogras {

using Vec2d = Eigen::Vector2d;
using Vec3d = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Vec3i = Eigen::Vector3i;
using Mat3d = Eigen::Matrix3d;
using Mat4d = Eigen::Matrix4d;
using Face = std::array<std::uint32_t, 3>;

/// Axis-aligned box.
struct Box3d {
  Vec3d lo{Vec3d::Constant(std::numeric_limits<double>::infinity())};
  Vec3d hi{Vec3d::Constant(-std::numeric_limits<double>::infinity())};
  bool empty() const { return (hi.array() < lo.array()).any(); }
  void extend(const Vec3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  Vec3d size() const { return empty() ? Vec3d::Zero() : Vec3d(hi - lo); }
};

}  // namespace mogras
