#pragma once
// Ray casting, occlusion and closest-point queries on a triangle mesh (Embree 3 inside).
//
// A RayCaster copies the mesh into an Embree scene once (single precision, as Embree stores
// it) and then answers queries. Every query is const and thread-safe: call it from any number
// of OpenMP threads at once. Embree errors become mogras::Error carrying the Embree error code
// name and message.
// See docs/architecture.md, "Modules".
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mogras/core/types.hpp"
#include "mogras/geometry/mesh.hpp"

namespace mogras::geometry {

inline constexpr std::uint32_t kNoFace = std::numeric_limits<std::uint32_t>::max();

/// A ray origin + t * direction, t in [tnear, tfar]. The direction need not be unit length;
/// t is then in units of |direction| (with a unit direction, t is the distance in metres).
struct Ray {
  Vec3d origin = Vec3d::Zero();
  Vec3d direction = Vec3d::UnitX();
  double tnear = 0.0;
  double tfar = std::numeric_limits<double>::infinity();
};

/// First hit of a ray.
struct RayHit {
  bool hit = false;
  double t = std::numeric_limits<double>::infinity();  ///< ray parameter of the hit
  std::uint32_t face = kNoFace;                        ///< index into TriMesh::faces
  /// Barycentrics of the hit: point = (1-u-v) * v0 + u * v1 + v * v2 of the hit face.
  double u = 0.0, v = 0.0;
  /// Unit geometric normal of the hit face, oriented by the face's vertex order
  /// (counter-clockwise seen from outside = outward), not towards the ray.
  Vec3d normal = Vec3d::Zero();
};

/// Closest point of a query point on a triangle or a mesh.
struct ClosestPoint {
  Vec3d point = Vec3d::Zero();
  double distance = std::numeric_limits<double>::infinity();
  std::uint32_t face = kNoFace;  ///< mesh queries: the face holding `point`; kNoFace if none
  /// Barycentric weights of `point` on that face's vertices (sum 1, each >= 0).
  Vec3d barycentric = Vec3d::Zero();
};

/// Exact closest point on triangle (a, b, c) to p, by Voronoi regions (vertex, edge, face).
/// Handles degenerate (zero-area) triangles. `face` is left as kNoFace.
ClosestPoint closest_point_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b,
                                       const Vec3d& c);

class RayCaster {
 public:
  /// Builds the acceleration structure (validates the mesh; throws mogras::Error on bad
  /// indices or non-finite coordinates, naming `context`). The mesh is copied.
  explicit RayCaster(const TriMesh& mesh, const std::string& context = "mesh");
  ~RayCaster();
  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  std::size_t num_faces() const;

  /// First hit along the ray (both face sides count).
  RayHit intersect(const Ray& ray) const;
  /// Batched first hits, equal to intersect() per ray (packet traversal, OpenMP over chunks).
  std::vector<RayHit> intersect(std::span<const Ray> rays) const;

  /// True if anything is hit with t in [tnear, tfar].
  bool occluded(const Ray& ray) const;
  /// Batched occlusion (1 = occluded), equal to occluded() per ray.
  std::vector<std::uint8_t> occluded(std::span<const Ray> rays) const;

  /// Closest point on the mesh within `max_distance` of p; distance = inf and face = kNoFace
  /// if nothing lies within it (or the mesh is empty).
  ClosestPoint closest_point(const Vec3d& p,
                             double max_distance = std::numeric_limits<double>::infinity()) const;

  /// Whether some face lies within `distance` of p: closest_point(p).distance <= distance,
  /// decided as soon as one such face is found (cheaper than the closest point when the
  /// answer is yes).
  bool any_within(const Vec3d& p, double distance) const;
  /// Number of surface crossings of the ray (hits at the same point, e.g. on a shared edge,
  /// count once).
  int count_crossings(const Ray& ray) const;

  /// Inside a closed mesh, by crossing parity: majority over three fixed, non-axis-aligned
  /// directions (robust to rays that graze an edge). Meaningless for open meshes.
  bool inside(const Vec3d& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mogras::geometry
