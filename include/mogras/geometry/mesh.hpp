#pragma once
// Triangle mesh: the common currency of the mesh readers, scenes, objects and the body.
// See docs/architecture.md, "Modules".
#include <string>
#include <vector>

#include "mogras/core/types.hpp"

namespace mogras::geometry {

struct TriMesh {
  std::vector<Vec3f> vertices;                      ///< metres
  std::vector<Face> faces;                          ///< counter-clockwise seen from outside
  std::vector<std::array<std::uint8_t, 4>> colors;  ///< RGBA per vertex, or empty
  std::vector<Vec3f> normals;                       ///< per vertex, or empty

  std::size_t num_vertices() const { return vertices.size(); }
  std::size_t num_faces() const { return faces.size(); }
  Box3d bounds() const;
  /// Throws mogras::Error naming `context` if a face index is out of range or a coordinate is
  /// not finite.
  void validate(const std::string& context) const;
};

/// Area-weighted face normal (unnormalised: length = 2 x area).
Vec3d face_normal_scaled(const TriMesh& m, std::size_t f);
double surface_area(const TriMesh& m);

}  // namespace mogras::geometry
