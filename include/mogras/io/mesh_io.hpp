#pragma once
// Mesh loading by file extension (.ply via read_ply_mesh, .obj; case-insensitive), and the
// whole-file helpers the readers and writers share.
// Mesh files of objects: docs/objects.md; of scenes: docs/scenes.md.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string_view>
#include <utility>

#include "mogras/core/file_read.hpp"
#include "mogras/geometry/mesh.hpp"

namespace mogras::io {

// The bounded, validated whole-file reads (mogras/core/file_read.hpp), as the readers name them.
using mogras::FileBytes;
using mogras::read_file_bytes;
using mogras::read_text_file;
using mogras::RegularFile;
using mogras::require_regular_file;

/// The most vertices one polygon of a PLY or OBJ face may have (faces are fanned into
/// triangles): a larger polygon is refused with its face number. One vertex shared by a
/// million-triangle fan made the mesh checks of an object (CGAL's polygon-soup test) run
/// for hours; real meshes' polygons have a handful of vertices.
inline constexpr std::size_t kMaxPolygonVertices = 4096;

/// Reads a .ply (read_ply + mesh_from_ply) or .obj mesh; InputError on other extensions.
geometry::TriMesh read_mesh(const std::filesystem::path& path);
/// Writes a .ply (binary little-endian) or .obj mesh; Error on other extensions.
void write_mesh(const std::filesystem::path& path, const geometry::TriMesh& mesh);

/// Writes `bytes` to `<path>.tmp`, then renames it to `path`; on failure removes the
/// temporary file, leaves `path` untouched and throws Error naming the file.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

}  // namespace mogras::io
