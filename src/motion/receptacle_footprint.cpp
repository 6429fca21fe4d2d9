#include "mogras/motion/receptacle_footprint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "mogras/core/error.hpp"

// The rules in full (moved here from mogras/motion/receptacle_footprint.hpp; docs/ has the
// user-facing description).
//
// The x-y footprint of a receptacle for walk alignment: its surface faces projected onto the
// floor plane, with their heights kept, so a walk can end "within reach" of the surface and
// face it (docs/alignment.md).
//
// Rules:
// - The footprint is the union of the x-y projections of the receptacle's faces (closed
//   triangles; a degenerate projection is a segment or a point).
// - nearest(p): the point of the footprint nearest to p in the plane (p itself when p lies
//   over the surface), its distance (0 over the surface), and the *target point*: that point
//   lifted onto the face it lies on (z from the face's plane by barycentric interpolation).
//   Ties between faces: the lowest face index wins (strictly nearer replaces), so the result
//   is deterministic.
// - The distance from the footprint is the distance "from the receptacle's surface edge" for
//   points outside it.

namespace mogras::motion {

namespace {

// Closest point of segment [a, b] to p; t in [0, 1] its parameter.
Vec2d closest_on_segment(const Vec2d& p, const Vec2d& a, const Vec2d& b, double& t) {
  const Vec2d ab = b - a;
  const double l2 = ab.squaredNorm();
  t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

double cross2(const Vec2d& u, const Vec2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

}  // namespace

Vec2d closest_point_triangle_2d(const Vec2d& p, const Vec2d& a, const Vec2d& b, const Vec2d& c,
                                Vec3d& bary) {
  const double area2 = cross2(b - a, c - a);
  if (area2 != 0) {
    const double wa = cross2(b - p, c - p) / area2, wb = cross2(c - p, a - p) / area2;
    const double wc = 1.0 - wa - wb;
    if (wa >= 0 && wb >= 0 && wc >= 0) {
      bary = Vec3d(wa, wb, wc);
      return p;
    }
  }
  // Outside (or degenerate): the nearest of the three edges; ties keep the first edge.
  double best = std::numeric_limits<double>::infinity();
  Vec2d q = a;
  bary = Vec3d(1, 0, 0);
  const Vec2d v[3] = {a, b, c};
  for (int e = 0; e < 3; ++e) {
    double t;
    const Vec2d s = closest_on_segment(p, v[e], v[(e + 1) % 3], t);
    const double d = (p - s).squaredNorm();
    if (d < best) {
      best = d;
      q = s;
      bary = Vec3d::Zero();
      bary[e] = 1 - t;
      bary[(e + 1) % 3] = t;
    }
  }
  return q;
}

double ReceptacleFootprint::nearest(const Vec2d& p, Vec3d& target) const {
  MOGRAS_CHECK(!triangles.empty(), "receptacle footprint without faces");
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : triangles) {
    // Cheap bound: distance to the triangle's bounding box.
    const Vec2d lo = t[0].head<2>().cwiseMin(t[1].head<2>()).cwiseMin(t[2].head<2>());
    const Vec2d hi = t[0].head<2>().cwiseMax(t[1].head<2>()).cwiseMax(t[2].head<2>());
    const Vec2d dbox = (lo - p).cwiseMax(p - hi).cwiseMax(Vec2d::Zero());
    if (dbox.squaredNorm() >= best) continue;
    Vec3d w;
    const Vec2d q = closest_point_triangle_2d(p, t[0].head<2>(), t[1].head<2>(), t[2].head<2>(), w);
    const double d = (p - q).squaredNorm();
    if (d < best) {
      best = d;
      target = Vec3d(q.x(), q.y(), w[0] * t[0].z() + w[1] * t[1].z() + w[2] * t[2].z());
    }
  }
  return std::sqrt(best);
}

ReceptacleFootprint make_footprint(const scene::Scene& scene, const scene::Receptacle& r) {
  ReceptacleFootprint fp;
  const auto& V = scene.mesh.vertices;
  for (std::uint32_t f : r.faces) {
    if (f >= scene.mesh.faces.size())
      throw InputError(scene.id, "receptacle face " + std::to_string(f),
                       "a face index below " + std::to_string(scene.mesh.faces.size()));
    std::array<Vec3d, 3> tri;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = scene.mesh.faces[f][k];
      if (v >= V.size())
        throw InputError(scene.id, "face " + std::to_string(f), "vertex indices in range");
      tri[k] = V[v].cast<double>();
      fp.bounds.extend(tri[k]);
    }
    fp.triangles.push_back(tri);
  }
  return fp;
}

}  // namespace mogras::motion
