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

FileBytes::~FileBytes() {
  if (map_) ::munmap(map_, size_);
}

void FileBytes::swap(FileBytes& o) noexcept {
  std::swap(data_, o.data_);
  std::swap(size_, o.size_);
  std::swap(map_, o.map_);
  std::swap(buffer_, o.buffer_);
}

void require_regular_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) throw InputError(file, "", "file not found");
  if (std::filesystem::is_directory(st))
    throw InputError(file, "", "is a directory, expected a file");
}

FileBytes read_file_bytes(const std::filesystem::path& path) {
  const std::string file = path.string();
  require_regular_file(path);
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(file, "", std::string("cannot open: ") + std::strerror(errno));
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};

  FileBytes out;
  struct stat sb {};
  if (::fstat(fd, &sb) == 0 && S_ISREG(sb.st_mode) && sb.st_size > 0) {
    // A regular file: map it, populating the page tables at once (no fault per page).
    const auto size = static_cast<std::size_t>(sb.st_size);
    void* m = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (m != MAP_FAILED) {
      out.map_ = m;
      out.data_ = static_cast<const char*>(m);
      out.size_ = size;
      return out;
    }
  }
  // Not mappable (a pipe, an empty or special file): read until the end.
  std::vector<char> buf;
  char chunk[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, chunk, sizeof chunk);
    if (got < 0) {
      if (errno == EINTR) continue;
      throw InputError(file, "", std::string("read error: ") + std::strerror(errno));
    }
    if (got == 0) break;
    buf.insert(buf.end(), chunk, chunk + got);
  }
  out.buffer_ = std::make_unique_for_overwrite<char[]>(buf.size() + 1);
  std::copy(buf.begin(), buf.end(), out.buffer_.get());
  out.data_ = out.buffer_.get();
  out.size_ = buf.size();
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
