#pragma once
// Mesh loading by file extension (.ply, .obj; case-insensitive).
#include <filesystem>

#include "mogras/geometry/mesh.hpp"

namespace mogras::io {

geometry::TriMesh read_mesh(const std::filesystem::path& path);
void write_mesh(const std::filesystem::path& path, const geometry::TriMesh& mesh);

}  // namespace mogras::io
