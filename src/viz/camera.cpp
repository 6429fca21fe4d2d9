#include "mogras/viz/camera.hpp"

#include <cmath>

#include "mogras/core/error.hpp"

namespace mogras::viz {

namespace {

struct Basis {
  Vec3d f, r, u;  ///< forward, right, up (unit, orthogonal)
};
Basis basis(const Camera& c) {
  Basis b;
  b.f = c.forward();
  Vec3d up = c.up.normalized();
  if (std::abs(b.f.dot(up)) > 0.999) up = std::abs(b.f.z()) < 0.9 ? Vec3d::UnitZ() : Vec3d::UnitY();
  b.r = b.f.cross(up).normalized();
  b.u = b.r.cross(b.f);
  return b;
}

}  // namespace

geometry::Ray Camera::ray(double x, double y) const {
  const Basis b = basis(*this);
  const double t = std::tan(0.5 * fov_y);
  const double sx = (2.0 * x / width - 1.0) * t * width / height;
  const double sy = (1.0 - 2.0 * y / height) * t;
  geometry::Ray r;
  r.origin = eye;
  r.direction = (b.f + sx * b.r + sy * b.u).normalized();
  r.tnear = 0.0;
  return r;
}

std::optional<Vec2d> Camera::project(const Vec3d& p) const {
  const Basis b = basis(*this);
  const Vec3d d = p - eye;
  const double z = d.dot(b.f);
  if (!(z > 1e-12)) return std::nullopt;
  const double t = std::tan(0.5 * fov_y);
  const double sx = d.dot(b.r) / z, sy = d.dot(b.u) / z;
  return Vec2d(0.5 * width * (1.0 + sx / (t * width / height)), 0.5 * height * (1.0 - sy / t));
}

Camera frame_box(const Box3d& focus, const Vec3d& direction, int width, int height, double fov_y,
                 double fill) {
  if (focus.empty()) throw Error("camera: nothing to frame (an empty box)");
  if (!(direction.norm() > 0)) throw Error("camera: the view direction is zero");
  Camera c;
  c.width = width;
  c.height = height;
  c.fov_y = fov_y;
  c.target = 0.5 * (focus.lo + focus.hi);
  const double radius = std::max(0.5 * focus.size().norm(), 1e-3);
  const double fov_x = 2.0 * std::atan(std::tan(0.5 * fov_y) * width / height);
  const double half = 0.5 * std::min(fov_x, fov_y) * fill;
  const double dist = radius / std::sin(half);
  c.eye = c.target + dist * direction.normalized();
  return c;
}

std::vector<Camera> three_views(const Box3d& focus, const Vec2d& facing, int width, int height) {
  Vec2d f = facing.norm() > 0 ? facing.normalized() : Vec2d(0, 1);
  const Vec2d left(-f.y(), f.x());
  std::vector<Camera> out;
  // Front-left, the right side, and from above (tilted towards the front so "up" is defined).
  out.push_back(
      frame_box(focus, Vec3d(f.x() + 0.6 * left.x(), f.y() + 0.6 * left.y(), 0.5), width, height));
  out.push_back(frame_box(focus, Vec3d(-left.x(), -left.y(), 0.3), width, height));
  out.push_back(frame_box(focus, Vec3d(0.25 * f.x(), 0.25 * f.y(), 1.0), width, height));
  return out;
}

}  // namespace mogras::viz
