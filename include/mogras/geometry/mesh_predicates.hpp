#pragma once
// Topology and exact-predicate queries on a triangle mesh (CGAL inside; no CGAL types here).
// The definitions (edge, closed, manifold, polygon mesh) are stated at MeshPredicates. All
// queries are const and thread-safe once constructed.
// See docs/architecture.md, "Modules".
#include <memory>
#include <string>

#include "mogras/core/types.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/geometry/ray_caster.hpp"

namespace mogras::geometry {

/// Edge statistics of a face list (plain counting, no CGAL).
struct EdgeStats {
  std::size_t edges = 0;              ///< distinct undirected edges
  std::size_t border_edges = 0;       ///< used by one face
  std::size_t nonmanifold_edges = 0;  ///< used by three or more faces
  std::size_t misoriented_edges = 0;  ///< used twice in the same direction
  std::size_t degenerate_faces = 0;   ///< faces repeating a vertex index
};
EdgeStats edge_stats(const TriMesh& mesh);

/// Definitions used throughout:
/// - edge: an unordered pair of vertex indices used by at least one face.
/// - closed: no edge is used by only one face (no border). Meshes with edges shared by three or
///   more faces can be closed without being manifold.
/// - manifold: every edge is used by exactly two faces that traverse it in opposite directions
///   (consistent orientation), no face repeats a vertex, and the faces around every vertex form
///   a single fan. A manifold mesh here is therefore also closed: a watertight, oriented surface.
/// - polygon mesh: CGAL's notion (is_polygon_soup_a_polygon_mesh): like manifold but borders are
///   allowed. Self-intersection tests need it.
/// All queries are const and thread-safe once constructed.
class MeshPredicates {
 public:
  /// Validates the mesh (throws naming `context`) and builds the CGAL structures: an AABB
  /// tree over all faces always, a Surface_mesh when the faces form a polygon mesh.
  explicit MeshPredicates(const TriMesh& mesh, const std::string& context = "mesh");
  ~MeshPredicates();
  MeshPredicates(MeshPredicates&&) noexcept;
  MeshPredicates& operator=(MeshPredicates&&) noexcept;
  MeshPredicates(const MeshPredicates&) = delete;
  MeshPredicates& operator=(const MeshPredicates&) = delete;

  const EdgeStats& stats() const;
  bool is_closed() const;
  bool is_polygon_mesh() const;
  bool is_manifold() const;

  /// PMP::does_self_intersect (faces sharing a vertex or an edge only there do not count;
  /// degenerate faces count as intersecting). Throws mogras::Error unless is_polygon_mesh().
  bool has_self_intersections() const;

  /// Enclosed volume (PMP::volume), positive when faces are counter-clockwise seen from
  /// outside. Throws mogras::Error unless is_manifold().
  double volume() const;

  /// Closest point on the surface by the AABB tree (face and barycentrics filled in).
  /// Throws mogras::Error for an empty mesh.
  ClosestPoint closest_point(const Vec3d& p) const;
  double squared_distance(const Vec3d& p) const;

  /// -1 inside, 0 on the surface, +1 outside (CGAL::Side_of_triangle_mesh).
  /// Throws mogras::Error unless is_manifold().
  int side(const Vec3d& p) const;
  /// Distance to the surface, negative inside. Throws mogras::Error unless is_manifold().
  double signed_distance(const Vec3d& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mogras::geometry
