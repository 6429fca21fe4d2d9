#pragma once
// Wavefront OBJ reader: `v x y z [w] [r g b]`, `vt`, `vn`, polygon `f` with a, a/b, a//c,
// a/b/c and negative (relative) indices; polygons fan-triangulated (0,i,i+1). `#` comments,
// backslash line continuation and CRLF line endings are handled. Other statements (o, g, s,
// usemtl, mtllib, l, p, ...) are accepted and ignored. Texture coordinates and normals are
// validated (and face references to them checked) but not stored: TriMesh has no per-corner
// attributes. Vertex colours are kept when every vertex has them (values <= 1 are read as
// 0..1, otherwise as 0..255). Errors name the file and the line.
// Object meshes (the main OBJ user): docs/objects.md.
#include <filesystem>

#include "mogras/geometry/mesh.hpp"

namespace mogras::io {

geometry::TriMesh read_obj(const std::filesystem::path& path);
/// Writes `v` (with `r g b` in 0..1 if the mesh has colours) and `f` lines (1-based
/// indices), via `<path>.tmp` and a rename.
void write_obj(const std::filesystem::path& path, const geometry::TriMesh& mesh);

}  // namespace mogras::io
