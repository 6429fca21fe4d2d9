#include "mogras/io/mesh_io.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/io/obj.hpp"
#include "mogras/io/ply.hpp"

namespace mogras::io {

namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

geometry::TriMesh read_mesh(const std::filesystem::path& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return read_ply_mesh(path).mesh;
  if (ext == ".obj") return read_obj(path);
  throw InputError(path.string(), "",
                   "unknown mesh file extension '" + ext + "', expected .ply or .obj");
}

void write_mesh(const std::filesystem::path& path, const geometry::TriMesh& mesh) {
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return write_ply(path, mesh);
  if (ext == ".obj") return write_obj(path, mesh);
  throw Error("cannot write " + path.string() + ": unknown mesh file extension '" + ext +
              "', expected .ply or .obj");
}

void write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  std::FILE* f = std::fopen(tmp.string().c_str(), "wb");
  if (!f)
    throw Error("cannot write " + path.string() + ": cannot create " + tmp.string() + ": " +
                std::strerror(errno));
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  int err = ok ? 0 : errno;
  if (std::fflush(f) != 0 && ok) ok = false, err = errno;
  if (std::fclose(f) != 0 && ok) ok = false, err = errno;
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    throw Error("cannot write " + path.string() + ": writing " + tmp.string() +
                " failed: " + std::strerror(err));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw Error("cannot write " + path.string() + ": renaming " + tmp.string() +
                " failed: " + ec.message());
  }
}

}  // namespace mogras::io
