#pragma once
// The x-y footprint of a receptacle for walk alignment: its surface faces projected onto the
// floor plane, with their heights kept, so a walk can end "within reach" of the surface and
// face it.
// Details: docs/alignment.md; the rules in full at the top of motion/receptacle_footprint.cpp.
#include <array>
#include <vector>

#include "mogras/core/types.hpp"
#include "mogras/scene/receptacles.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::motion {

struct ReceptacleFootprint {
  std::vector<std::array<Vec3d, 3>> triangles;  ///< the receptacle's faces (scene coordinates)
  Box3d bounds;                                 ///< of the triangles' vertices

  /// Distance in the plane from p to the footprint; `target` = the nearest point lifted onto
  /// its face. Throws mogras::Error for an empty footprint.
  double nearest(const Vec2d& p, Vec3d& target) const;
};

/// The receptacle's faces. Throws InputError (naming the scene) for a face index out of range.
ReceptacleFootprint make_footprint(const scene::Scene& scene, const scene::Receptacle& receptacle);

/// Closest point of the closed 2-D triangle (a, b, c) to p, with barycentric coordinates
/// (w_a, w_b, w_c) of that point (any valid ones for a degenerate triangle). Exposed for tests.
Vec2d closest_point_triangle_2d(const Vec2d& p, const Vec2d& a, const Vec2d& b, const Vec2d& c,
                                Vec3d& barycentric);

}  // namespace mogras::motion
