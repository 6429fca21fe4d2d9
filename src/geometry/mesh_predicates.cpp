#include "mogras/geometry/mesh_predicates.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "mogras/core/error.hpp"

namespace mogras::geometry {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using TriangleList = std::vector<Triangle>;
using SoupPrimitive = CGAL::AABB_triangle_primitive<K, TriangleList::const_iterator>;
using SoupTree = CGAL::AABB_tree<CGAL::AABB_traits<K, SoupPrimitive>>;
using SideOf = CGAL::Side_of_triangle_mesh<SurfaceMesh, K>;
namespace PMP = CGAL::Polygon_mesh_processing;

Point to_cgal(const Vec3d& p) {
  return Point(p.x(), p.y(), p.z());
}
Vec3d from_cgal(const Point& p) {
  return Vec3d(p.x(), p.y(), p.z());
}

}  // namespace

EdgeStats edge_stats(const TriMesh& mesh) {
  // Per undirected edge (lo, hi): number of uses in the lo->hi and hi->lo directions.
  std::unordered_map<std::uint64_t, std::array<std::uint32_t, 2>> uses;
  uses.reserve(mesh.faces.size() * 2);
  EdgeStats s;
  for (const auto& f : mesh.faces) {
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) {
      ++s.degenerate_faces;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = f[k], b = f[(k + 1) % 3];
      const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      ++uses[key][a < b ? 0 : 1];
    }
  }
  s.edges = uses.size();
  for (const auto& [key, u] : uses) {
    const std::uint32_t n = u[0] + u[1];
    if (n == 1) ++s.border_edges;
    if (n >= 3) ++s.nonmanifold_edges;
    if (n == 2 && u[0] != 1) ++s.misoriented_edges;
  }
  return s;
}

struct MeshPredicates::Impl {
  std::vector<Vec3d> vertices;
  std::vector<Face> faces;
  EdgeStats stats;
  bool polygon_mesh = false;
  TriangleList triangles;               // non-degenerate faces, for the AABB tree
  std::vector<std::uint32_t> tri_face;  // triangles[i] is faces[tri_face[i]]
  SoupTree tree;
  std::optional<SurfaceMesh> surface;  // when polygon_mesh
  std::optional<SideOf> side_of;       // when manifold

  bool manifold() const {
    return polygon_mesh && stats.border_edges == 0 && stats.nonmanifold_edges == 0 &&
           stats.misoriented_edges == 0 && stats.degenerate_faces == 0 && !faces.empty();
  }
};

MeshPredicates::MeshPredicates(const TriMesh& mesh, const std::string& context)
    : impl_(std::make_unique<Impl>()) {
  mesh.validate(context);
  Impl& m = *impl_;
  m.vertices.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) m.vertices.push_back(v.cast<double>());
  m.faces = mesh.faces;
  m.stats = edge_stats(mesh);

  std::vector<std::array<std::size_t, 3>> polygons;
  polygons.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces) polygons.push_back({f[0], f[1], f[2]});
  m.polygon_mesh = PMP::is_polygon_soup_a_polygon_mesh(polygons);

  m.triangles.reserve(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Triangle t(to_cgal(m.vertices[mesh.faces[f][0]]), to_cgal(m.vertices[mesh.faces[f][1]]),
                     to_cgal(m.vertices[mesh.faces[f][2]]));
    if (t.is_degenerate()) continue;
    m.triangles.push_back(t);
    m.tri_face.push_back(static_cast<std::uint32_t>(f));
  }
  m.tree.insert(m.triangles.begin(), m.triangles.end());
  if (!m.triangles.empty()) {
    m.tree.build();
    m.tree.accelerate_distance_queries();
  }

  if (m.polygon_mesh) {
    std::vector<Point> points;
    points.reserve(m.vertices.size());
    for (const auto& v : m.vertices) points.push_back(to_cgal(v));
    m.surface.emplace();
    PMP::polygon_soup_to_polygon_mesh(points, polygons, *m.surface);
    if (m.manifold()) {
      m.side_of.emplace(*m.surface);
      (void)(*m.side_of)(to_cgal(m.vertices.front()));  // builds its AABB tree now
    }
  }
}

MeshPredicates::~MeshPredicates() = default;
MeshPredicates::MeshPredicates(MeshPredicates&&) noexcept = default;
MeshPredicates& MeshPredicates::operator=(MeshPredicates&&) noexcept = default;

const EdgeStats& MeshPredicates::stats() const {
  return impl_->stats;
}
bool MeshPredicates::is_closed() const {
  return impl_->stats.border_edges == 0 && !impl_->faces.empty();
}
bool MeshPredicates::is_polygon_mesh() const {
  return impl_->polygon_mesh;
}
bool MeshPredicates::is_manifold() const {
  return impl_->manifold();
}

bool MeshPredicates::has_self_intersections() const {
  if (!impl_->polygon_mesh)
    throw Error(
        "has_self_intersections needs a polygon mesh (every edge in at most two faces, "
        "consistently oriented, manifold vertices); this mesh is not one");
  return PMP::does_self_intersect(*impl_->surface);
}

double MeshPredicates::volume() const {
  if (!impl_->manifold())
    throw Error("volume needs a closed manifold mesh; this mesh has " +
                std::to_string(impl_->stats.border_edges) + " border, " +
                std::to_string(impl_->stats.nonmanifold_edges) + " non-manifold and " +
                std::to_string(impl_->stats.misoriented_edges) + " misoriented edges");
  return PMP::volume(*impl_->surface);
}

ClosestPoint MeshPredicates::closest_point(const Vec3d& p) const {
  MOGRAS_CHECK(p.allFinite(), "closest_point needs a finite query point, got " << p.transpose());
  if (impl_->triangles.empty()) throw Error("closest_point on a mesh without non-degenerate faces");
  const auto [point, prim] = impl_->tree.closest_point_and_primitive(to_cgal(p));
  const auto idx = static_cast<std::size_t>(prim - impl_->triangles.begin());
  const std::uint32_t f = impl_->tri_face[idx];
  const Face& fv = impl_->faces[f];
  // Barycentrics from the exact Voronoi-region projection on the face CGAL found.
  ClosestPoint r = closest_point_on_triangle(p, impl_->vertices[fv[0]], impl_->vertices[fv[1]],
                                             impl_->vertices[fv[2]]);
  r.point = from_cgal(point);
  r.distance = (p - r.point).norm();
  r.face = f;
  return r;
}

double MeshPredicates::squared_distance(const Vec3d& p) const {
  MOGRAS_CHECK(p.allFinite(), "squared_distance needs a finite query point, got " << p.transpose());
  if (impl_->triangles.empty())
    throw Error("squared_distance on a mesh without non-degenerate faces");
  return impl_->tree.squared_distance(to_cgal(p));
}

int MeshPredicates::side(const Vec3d& p) const {
  MOGRAS_CHECK(p.allFinite(), "side needs a finite query point, got " << p.transpose());
  if (!impl_->side_of) throw Error("inside/outside needs a closed manifold mesh");
  switch ((*impl_->side_of)(to_cgal(p))) {
    case CGAL::ON_BOUNDED_SIDE:
      return -1;
    case CGAL::ON_BOUNDARY:
      return 0;
    default:
      return 1;
  }
}

double MeshPredicates::signed_distance(const Vec3d& p) const {
  const int s = side(p);
  return s < 0 ? -std::sqrt(squared_distance(p)) : std::sqrt(squared_distance(p));
}

}  // namespace mogras::geometry
