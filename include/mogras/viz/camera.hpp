#pragma once
// A pinhole camera for the rendered previews (docs/pictures.md): eye, target, up, vertical
// field of view and the image size; rays through pixel centres and the projection of points,
// which agree (project(ray(x, y) point) = (x, y)). Z is up in mogras scenes.
#include <optional>
#include <vector>

#include "mogras/core/types.hpp"
#include "mogras/geometry/ray_caster.hpp"

namespace mogras::viz {

struct Camera {
  Vec3d eye = Vec3d(0, -3, 1.5), target = Vec3d::Zero(), up = Vec3d::UnitZ();
  double fov_y = 0.8;  ///< rad, vertical field of view
  int width = 640, height = 480;

  /// The unit ray through image point (x, y) in pixels (pixel centres at +0.5), from the eye.
  geometry::Ray ray(double x, double y) const;
  /// Image point of p, or nothing when p is behind the eye.
  std::optional<Vec2d> project(const Vec3d& p) const;
  /// Unit viewing direction (eye to target).
  Vec3d forward() const { return (target - eye).normalized(); }
};

/// A camera looking at `focus` from `direction` (from the focus towards the eye; need not be
/// unit), placed so that the box's bounding sphere fills `fill` of the smaller field of view.
/// Throws mogras::Error for an empty box or a zero direction.
Camera frame_box(const Box3d& focus, const Vec3d& direction, int width, int height,
                 double fov_y = 0.8, double fill = 0.8);

/// The three views of an interaction: from the front-left, the right and above (slightly
/// tilted), each framing `focus`; `facing` is the body's forward direction in the plane (the
/// front view looks against it).
std::vector<Camera> three_views(const Box3d& focus, const Vec2d& facing, int width, int height);

}  // namespace mogras::viz
