#pragma once
// Constructed scenes for tests and benchmarks: an axis-aligned box of one label.
#include <array>
#include <cstdint>

#include "mogras/core/types.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::test {

/// Appends the closed axis-aligned box [lo, hi] (12 triangles, outward faces), every vertex
/// labelled `label`.
inline void add_box(scene::Scene& s, const Vec3d& lo, const Vec3d& hi, scene::Label label) {
  const auto base = static_cast<std::uint32_t>(s.mesh.vertices.size());
  for (int k = 0; k < 8; ++k) {
    s.mesh.vertices.push_back(
        Vec3d(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z())
            .cast<float>());
    s.labels.push_back(label);
  }
  const std::array<std::array<std::uint32_t, 4>, 6> quads = {
      {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
  for (const auto& q : quads) {
    s.mesh.faces.push_back({base + q[0], base + q[1], base + q[2]});
    s.mesh.faces.push_back({base + q[0], base + q[2], base + q[3]});
  }
}

}  // namespace mogras::test
