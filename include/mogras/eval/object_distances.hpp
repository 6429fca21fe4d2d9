#pragma once
// The exact distance queries of one object for the grasp benchmark (eval::score_sample), built
// once per object and shared by every grasp of it: its closed mesh in Embree (exact
// closest-point and any-within queries), the side of a point near the surface from its closest
// face, and a lower bound on the distance from the object's support function.
//
// Why the bound: score_sample decides a vertex's contact label (exact distance <= band) from
// the grid where it can, from bounds given by the 8 grid centres around the vertex where the
// grid's value cannot, and by an Embree query where the bounds cannot either. Most of those
// queries answer "no face within the band" and pay for it by visiting much of a small object's
// tree. The object lies in every half-space n.x <= h(n), h(n) = max over its vertices of n.v
// (its support function), so n.p - h(n) is a lower bound on the distance from any p to it; with
// n near the direction from the closest point to p (the grid's gradient there) it is the exact
// distance to the object's convex hull, which is the distance itself for the convex parts of
// an object. h is tabulated on a cube map of directions once per object. A bound above the
// band proves the query's answer, so the labels and the values do not change.
// See docs/evaluation.md, "Speed".
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "mogras/core/types.hpp"
#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/geometry/ray_caster.hpp"

namespace mogras::eval {

class ObjectDistances {
 public:
  /// Directions per cube-map face edge (6 kCells^2 directions in all; odd, so that the axes
  /// are cell centres: exact for the faces of a box in the object's frame).
  static constexpr int kCells = 33;

  /// `sdf` is the object's distance grid (kept by reference: it must outlive this), `mesh`
  /// the closed mesh it was built from (the object's frame). `bounds` false leaves the support
  /// table out (lower_bound() then returns -inf: every open label goes to Embree; for tests and
  /// comparisons). Throws mogras::Error for an empty grid or a bad mesh (naming `context`).
  ObjectDistances(const geometry::DistanceField& sdf, const geometry::TriMesh& mesh,
                  const std::string& context, bool bounds = true);

  const geometry::DistanceField& sdf() const { return *sdf_; }
  const geometry::RayCaster& mesh() const { return *mesh_; }

  /// A lower bound on the distance from p (object frame) to the mesh, valid for every p (not
  /// merely for p outside): max of n.p - h(n) over two tabulated unit directions n, the one
  /// nearest `hint` (any non-zero vector; the grid's gradient at p is a good one) and the one
  /// nearest p - the mesh's centre, less 1e-9 m for rounding; -inf without the table.
  double lower_bound(const Vec3d& p, const Vec3d& hint) const;

  /// The side of p from its closest point c on the mesh (mesh().closest_point(p)): when c lies
  /// inside a face (every barycentric weight > 0) and p off that face's plane (more than
  /// 1e-9 m), the face's outward normal decides it exactly for a closed, consistently oriented
  /// mesh: +1 outside, -1 inside; 0 (unknown: ask the ray parity) otherwise.
  int side(const Vec3d& p, const geometry::ClosestPoint& c) const;

 private:
  struct Plane {
    Vec3d n;   ///< unit direction
    double h;  ///< max over the mesh's vertices of n.v
  };
  std::size_t cell(const Vec3d& u) const;

  const geometry::DistanceField* sdf_;
  std::unique_ptr<const geometry::RayCaster> mesh_;
  std::vector<Vec3d> normals_;  ///< outward unit normal per face (0 for a degenerate face)
  std::vector<Plane> planes_;   ///< per cube-map cell; empty without the table
  Vec3d centre_ = Vec3d::Zero();
};

}  // namespace mogras::eval
