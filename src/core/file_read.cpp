#include "mogras/core/file_read.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "mogras/core/error.hpp"

namespace mogras {

std::string file_type_name(unsigned mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISREG(mode)) return "a regular file";
  return "a special file";
}

namespace {

[[noreturn]] void refuse_type(const std::string& file, unsigned mode) {
  throw InputError(file, "", "is " + file_type_name(mode) + ", expected a regular file");
}

}  // namespace

void require_regular_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  struct stat sb {};
  if (::stat(file.c_str(), &sb) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) throw InputError(file, "", "file not found");
    throw InputError(file, "", std::string("cannot stat: ") + std::strerror(errno));
  }
  if (!S_ISREG(sb.st_mode)) refuse_type(file, sb.st_mode);
}

RegularFile::RegularFile(const std::filesystem::path& path, std::uint64_t max_bytes,
                         std::string_view what)
    : file_(path.string()) {
  // O_NONBLOCK: opening a FIFO without a writer must not block; O_NOCTTY: a terminal given
  // as input does not become the controlling terminal. Both are irrelevant for regular files.
  fd_ = ::open(file_.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd_ < 0) {
    const int e = errno;
    if (e == ENOENT || e == ENOTDIR) throw InputError(file_, "", "file not found");
    throw InputError(file_, "", std::string("cannot open: ") + std::strerror(e));
  }
  struct stat sb {};
  if (::fstat(fd_, &sb) != 0) {
    const int e = errno;
    ::close(fd_);
    throw InputError(file_, "", std::string("cannot stat: ") + std::strerror(e));
  }
  if (!S_ISREG(sb.st_mode)) {
    ::close(fd_);
    refuse_type(file_, sb.st_mode);
  }
  size_ = static_cast<std::uint64_t>(sb.st_size);
  if (size_ > max_bytes) {
    ::close(fd_);
    throw InputError(file_, "",
                     "file of " + std::to_string(size_) + " bytes; expected " +
                         (what.empty() ? std::string("a file") : std::string(what)) +
                         " of at most " + std::to_string(max_bytes) + " bytes");
  }
}

RegularFile::~RegularFile() {
  if (fd_ >= 0) ::close(fd_);
}

void RegularFile::read_at(std::uint64_t offset, void* dst, std::size_t n,
                          const std::string& where) const {
  auto* out = static_cast<char*>(dst);
  std::size_t done = 0;
  while (done < n) {
    const ssize_t got = ::pread(fd_, out + done, n - done, static_cast<off_t>(offset + done));
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw InputError(file_, where, std::string("read error: ") + std::strerror(errno));
    }
    if (got == 0) throw InputError(file_, where, "unexpected end of file (the file shrank?)");
    done += static_cast<std::size_t>(got);
  }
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

FileBytes read_file_bytes(const std::filesystem::path& path, std::uint64_t max_bytes) {
  const RegularFile f(path, max_bytes);
  FileBytes out;
  if (f.size() == 0) return out;
  const auto size = static_cast<std::size_t>(f.size());
  // Map the file, populating the page tables at once (no fault per page).
  void* m = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, f.fd(), 0);
  if (m != MAP_FAILED) {
    out.map_ = m;
    out.data_ = static_cast<const char*>(m);
    out.size_ = size;
    return out;
  }
  // Not mappable (some network or FUSE file systems): read the st_size bytes.
  out.buffer_ = std::make_unique_for_overwrite<char[]>(size + 1);
  f.read_at(0, out.buffer_.get(), size, "");
  out.data_ = out.buffer_.get();
  out.size_ = size;
  return out;
}

std::string read_text_file(const std::filesystem::path& path, std::uint64_t max_bytes,
                           std::string_view what) {
  const RegularFile f(path, max_bytes, what);
  std::string s(static_cast<std::size_t>(f.size()), '\0');
  if (!s.empty()) f.read_at(0, s.data(), s.size(), "");
  return s;
}

}  // namespace mogras
