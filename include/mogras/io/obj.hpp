#pragma once
// Wavefront OBJ reader: `v` (optional vertex colours ignored), `vt`, `vn`, polygon `f` with
// a, a/b, a//c, a/b/c and negative (relative) indices; polygons fan-triangulated. Other
// statements (o, g, s, usemtl, mtllib, l, p) are accepted and ignored.
#include <filesystem>

#include "mogras/geometry/mesh.hpp"

namespace mogras::io {

geometry::TriMesh read_obj(const std::filesystem::path& path);
/// Writes `v` and `f` lines (1-based indices).
void write_obj(const std::filesystem::path& path, const geometry::TriMesh& mesh);

}  // namespace mogras::io
