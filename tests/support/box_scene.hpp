#pragma once
// Constructed scenes for tests and benchmarks: axis-aligned boxes as meshes, or of one label in
// a scene.
#include <array>
#include <cstdint>

#include "mogras/core/types.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::test {

/// Appends the closed axis-aligned box [lo, hi] to `m`: 8 vertices (corner k at x = hi if bit 0
/// of k, y = hi if bit 1, z = hi if bit 2) and 12 triangles with outward normals.
inline void add_box(geometry::TriMesh& m, const Vec3d& lo, const Vec3d& hi) {
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (int k = 0; k < 8; ++k)
    m.vertices.push_back(
        Vec3d(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z())
            .cast<float>());
  const std::array<std::array<std::uint32_t, 4>, 6> quads = {
      {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
  for (const auto& q : quads) {
    m.faces.push_back({base + q[0], base + q[1], base + q[2]});
    m.faces.push_back({base + q[0], base + q[2], base + q[3]});
  }
}

/// The closed axis-aligned box [lo, hi] alone (add_box).
inline geometry::TriMesh box_mesh(const Vec3d& lo, const Vec3d& hi) {
  geometry::TriMesh m;
  add_box(m, lo, hi);
  return m;
}

/// Appends the box [lo, hi] to a scene's mesh (add_box), every vertex labelled `label`.
inline void add_box(scene::Scene& s, const Vec3d& lo, const Vec3d& hi, scene::Label label) {
  add_box(s.mesh, lo, hi);
  s.labels.insert(s.labels.end(), 8, label);
}

}  // namespace mogras::test
