#pragma once
// Mesh loading by file extension (.ply, .obj; case-insensitive), and the whole-file helpers
// the readers and writers share.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string_view>

#include "mogras/geometry/mesh.hpp"

namespace mogras::io {

/// Reads a .ply (read_ply + mesh_from_ply) or .obj mesh; InputError on other extensions.
geometry::TriMesh read_mesh(const std::filesystem::path& path);
/// Writes a .ply (binary little-endian) or .obj mesh; Error on other extensions.
void write_mesh(const std::filesystem::path& path, const geometry::TriMesh& mesh);

/// The bytes of a whole file (uninitialised buffer filled by one read).
struct FileBytes {
  std::unique_ptr<char[]> data;
  std::size_t size = 0;
  std::string_view view() const { return {data.get(), size}; }
};
/// Throws InputError naming the file if it is missing, a directory or unreadable.
FileBytes read_file_bytes(const std::filesystem::path& path);
/// Writes `bytes` to `<path>.tmp`, then renames it to `path`; on failure removes the
/// temporary file, leaves `path` untouched and throws Error naming the file.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

}  // namespace mogras::io
