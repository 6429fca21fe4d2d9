#pragma once
// Bounded, validated reads of regular files: the one way every reader of input files (PLY,
// OBJ, BVH, npy/npz, JSON, TOML, scene lists, ScanNet side files) opens what it reads.
// A path that is not a regular file after resolving symlinks (a FIFO, a character or block
// device such as /dev/zero, a directory, a socket) is refused with an InputError naming the
// file, without blocking: the file is opened with O_NONBLOCK and checked with fstat on the
// open descriptor (no window between the check and the open). At most the file's real size
// (st_size) is read, and callers state a bound on that size.
// Used through mogras/io/mesh_io.hpp by the io readers. See docs/robustness.md.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

namespace mogras {

/// No bound beyond the file's own size.
inline constexpr std::uint64_t kNoSizeLimit = ~std::uint64_t(0);

/// An open regular file (read-only descriptor) and its size at opening. Move-only.
class RegularFile {
 public:
  /// Opens `path` for reading; InputError naming the file if it is missing, unreadable, not a
  /// regular file, or larger than `max_bytes` (`what` names the expected content in that
  /// message, e.g. "a JSON file").
  explicit RegularFile(const std::filesystem::path& path, std::uint64_t max_bytes = kNoSizeLimit,
                       std::string_view what = "");
  RegularFile(RegularFile&& o) noexcept
      : file_(std::move(o.file_)), fd_(std::exchange(o.fd_, -1)), size_(o.size_) {}
  RegularFile& operator=(RegularFile&&) = delete;
  RegularFile(const RegularFile&) = delete;
  RegularFile& operator=(const RegularFile&) = delete;
  ~RegularFile();

  int fd() const { return fd_; }
  std::uint64_t size() const { return size_; }
  const std::string& name() const { return file_; }
  /// Reads exactly n bytes at `offset` into `dst`; InputError (naming `where`) if the file
  /// ends first or a read fails.
  void read_at(std::uint64_t offset, void* dst, std::size_t n, const std::string& where) const;

 private:
  std::string file_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

/// The bytes of a whole regular file: a read-only memory mapping (populated in one go), or an
/// empty view for an empty file. Move-only.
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
  friend FileBytes read_file_bytes(const std::filesystem::path& path, std::uint64_t max_bytes);
  void swap(FileBytes& o) noexcept;
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  void* map_ = nullptr;  ///< mmap base, or null
  std::unique_ptr<char[]> buffer_;
};

/// Maps a whole regular file (see RegularFile for what is refused).
FileBytes read_file_bytes(const std::filesystem::path& path,
                          std::uint64_t max_bytes = kNoSizeLimit);
/// Reads a whole regular text file of at most `max_bytes` into a string (see RegularFile).
std::string read_text_file(const std::filesystem::path& path, std::uint64_t max_bytes,
                           std::string_view what = "");
/// Throws InputError naming the file if it does not exist or is not a regular file (after
/// resolving symlinks), without opening it.
void require_regular_file(const std::filesystem::path& path);

/// A description of a non-regular file type for messages ("a FIFO", "a directory", ...).
std::string file_type_name(unsigned mode);

}  // namespace mogras
