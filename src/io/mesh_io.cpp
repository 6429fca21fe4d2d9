#include "mogras/io/mesh_io.hpp"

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

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

geometry::TriMesh read_mesh(const std::filesystem::path& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return mesh_from_ply(read_ply(path), path.string());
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

FileBytes read_file_bytes(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) throw InputError(file, "", "file not found");
  if (std::filesystem::is_directory(st))
    throw InputError(file, "", "is a directory, expected a file");
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(file.c_str(), "rb"));
  if (!f) throw InputError(file, "", std::string("cannot open: ") + std::strerror(errno));

  FileBytes out;
  long long size = -1;
  if (std::fseek(f.get(), 0, SEEK_END) == 0) {
    size = std::ftell(f.get());
    if (std::fseek(f.get(), 0, SEEK_SET) != 0) size = -1;
  }
  if (size >= 0) {
    out.size = static_cast<std::size_t>(size);
    out.data = std::make_unique_for_overwrite<char[]>(out.size ? out.size : 1);
    const std::size_t got = std::fread(out.data.get(), 1, out.size, f.get());
    if (got != out.size)
      throw InputError(
          file, "",
          "read error after " + std::to_string(got) + " of " + std::to_string(out.size) + " bytes");
    return out;
  }
  // Not seekable (a pipe): read in chunks.
  std::vector<char> buf;
  char chunk[1 << 16];
  std::size_t got = 0;
  while ((got = std::fread(chunk, 1, sizeof chunk, f.get())) > 0)
    buf.insert(buf.end(), chunk, chunk + got);
  if (std::ferror(f.get())) throw InputError(file, "", "read error");
  out.size = buf.size();
  out.data = std::make_unique_for_overwrite<char[]>(out.size ? out.size : 1);
  std::copy(buf.begin(), buf.end(), out.data.get());
  return out;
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
