#include "mogras/geometry/mesh.hpp"

#include <cmath>

#include "mogras/core/error.hpp"

namespace mogras::geometry {

Box3d TriMesh::bounds() const {
  Box3d b;
  for (const auto& v : vertices) b.extend(v.cast<double>());
  return b;
}

void TriMesh::validate(const std::string& context) const {
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (!vertices[i].allFinite())
      throw InputError(context, "vertex " + std::to_string(i), "coordinate is not finite");
  const auto n = vertices.size();
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (auto idx : faces[f])
      if (idx >= n)
        throw InputError(
            context, "face " + std::to_string(f),
            "vertex index " + std::to_string(idx) + " out of range [0, " + std::to_string(n) + ")");
  if (!colors.empty() && colors.size() != n)
    throw InputError(context, "", "color count differs from vertex count");
  if (!normals.empty() && normals.size() != n)
    throw InputError(context, "", "normal count differs from vertex count");
}

Vec3d face_normal_scaled(const TriMesh& m, std::size_t f) {
  const Vec3d a = m.vertices[m.faces[f][0]].cast<double>();
  const Vec3d b = m.vertices[m.faces[f][1]].cast<double>();
  const Vec3d c = m.vertices[m.faces[f][2]].cast<double>();
  return (b - a).cross(c - a);
}

double surface_area(const TriMesh& m) {
  double a = 0;
  for (std::size_t f = 0; f < m.faces.size(); ++f) a += 0.5 * face_normal_scaled(m, f).norm();
  return a;
}

}  // namespace mogras::geometry
