#pragma once
// Mesh loading by file extension (.ply via read_ply_mesh, .obj; case-insensitive), and the
// whole-file helpers the readers and writers share.
// Mesh files of objects: docs/objects.md; of scenes: docs/scenes.md.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string_view>
#include <utility>

#include "mogras/geometry/mesh.hpp"

namespace mogras::io {

/// Reads a .ply (read_ply + mesh_from_ply) or .obj mesh; InputError on other extensions.
geometry::TriMesh read_mesh(const std::filesystem::path& path);
/// Writes a .ply (binary little-endian) or .obj mesh; Error on other extensions.
void write_mesh(const std::filesystem::path& path, const geometry::TriMesh& mesh);

/// The bytes of a whole file: a read-only memory mapping of a regular file (populated in one
/// go), or a buffer filled by reading (pipes, empty files). Move-only.
class FileBytes {
 public:
  FileBytes() = default;
  FileBytes(FileBytes&& o) noexcept { swap(o); }
  FileBytes& operator=(FileBytes&& o) noexcept {
    FileBytes tmp(std::move(o));
    swap(tmp);
    return *this;
  }
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes();

  std::string_view view() const { return {data_, size_}; }
  std::size_t size() const { return size_; }

 private:
  friend FileBytes read_file_bytes(const std::filesystem::path& path);
  void swap(FileBytes& o) noexcept;
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  void* map_ = nullptr;  ///< mmap base, or null
  std::unique_ptr<char[]> buffer_;
};

/// Throws InputError naming the file if it is missing, a directory or unreadable.
FileBytes read_file_bytes(const std::filesystem::path& path);
/// Throws InputError naming the file if it does not exist or is a directory.
void require_regular_file(const std::filesystem::path& path);
/// Writes `bytes` to `<path>.tmp`, then renames it to `path`; on failure removes the
/// temporary file, leaves `path` untouched and throws Error naming the file.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

}  // namespace mogras::io
