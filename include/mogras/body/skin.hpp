#pragma once
// The built-in body's skin: a closed, manifold, self-intersection-free triangle mesh of the
// rest (T-) pose in SMPL-X's canonical frame (+Y up, facing +Z, left at +X), built from a
// smooth signed distance function (tapered capsules, ellipsoids and rounded boxes per bone,
// radii from adult girths) polygonised by marching tetrahedra on a rectilinear grid that is
// fine around the hands, simplified by edge collapse (CGAL) to the target vertex count and
// mirrored, so the mesh is exactly left/right symmetric. Soles are flat at floor_y.
// See docs/body.md, "Built-in skin".
#include "mogras/body/rest_pose.hpp"
#include "mogras/geometry/mesh.hpp"

namespace mogras::body {

struct SkinOptions {
  double coarse_spacing = 0.008;  ///< m, marching grid spacing away from the hands
  double fine_spacing = 0.0015;   ///< m, around the fingers (gaps ~4 mm); twice that over the hand
  int target_vertices = 10000;    ///< after simplification (approximate, +-10 %)
  /// Edge-collapse cost = length^2 / (s0 s1) with s = (local part radius)^detail_exponent:
  /// 0 gives uniform edges, 1 edges proportional to the part radius.
  double detail_exponent = 0.75;
};

/// Figures of one run.
struct SkinStats {
  std::size_t grid_points = 0;       ///< of the rectilinear grid (half body)
  std::size_t evaluated_points = 0;  ///< where the distance function was evaluated
  std::size_t raw_vertices = 0;      ///< marching-tetrahedra half mesh
  std::size_t raw_faces = 0;
  int retries = 0;              ///< simplifications redone after a self-intersection
  double march_seconds = 0;     ///< distance function and marching tetrahedra
  double simplify_seconds = 0;  ///< edge collapse
  double seconds = 0;           ///< total
};

/// The skin of `rest` (which must be rest_pose(shape, ...)); `shape` supplies the girth and
/// the length scale of the radii. Deterministic: the same input gives the same bytes.
geometry::TriMesh make_skin(const RestPose& rest, const RestShape& shape,
                            const SkinOptions& options = {}, SkinStats* stats = nullptr);

/// The signed distance function the skin is the zero set of (negative inside; a lower bound
/// of the true distance, 1-Lipschitz away from the part bounding boxes). For tests.
double skin_distance(const RestPose& rest, const RestShape& shape, const Vec3d& p);

}  // namespace mogras::body
