#pragma once
// An HDF5 file, opened serially (sec2 driver) or in parallel (MPI-IO driver, collective
// metadata reads and writes). Writing under a temporary name and renaming on success is the
// caller's job; close() flushes and reports errors, the destructor closes silently.
//
// Parallel files: every rank of the communicator must make every call (open, create group or
// dataset, write attribute, write, close) in the same order with the same arguments, and all
// datasets/groups opened from the file must be closed (destroyed) before close().
// The HDF5 layer: docs/architecture.md (io/h5); the file mogras writes: docs/output-format.md.
#include <filesystem>
#include <string>

#include "mogras/io/h5/group.hpp"
#include "mogras/io/h5/handle.hpp"

namespace mogras::parallel {
class Comm;
}

namespace mogras::io::h5 {

class File {
 public:
  /// Creates (truncating) a file for this process alone.
  static File create_serial(const std::filesystem::path& path);
  /// Creates (truncating) a file shared by all ranks of `comm` (collective).
  static File create_parallel(const std::filesystem::path& path, const parallel::Comm& comm);
  /// Opens an existing file read-only for this process alone.
  static File open_read(const std::filesystem::path& path);
  /// Opens an existing file read-only on all ranks of `comm` (collective).
  static File open_read_parallel(const std::filesystem::path& path, const parallel::Comm& comm);

  File(File&&) noexcept = default;
  File& operator=(File&&) noexcept;
  ~File();

  /// The root group "/"; attributes of the file are the root group's attributes.
  const Group& root() const;
  const FileInfo& info() const { return info_; }
  const std::string& name() const { return info_.name; }
  bool parallel() const { return info_.parallel; }
  bool is_open() const { return file_.valid(); }

  /// Flushes buffers to storage (collective in parallel).
  void flush() const;
  /// Flushes and closes (collective in parallel); throws h5::Error if objects of the file are
  /// still open (naming them) or HDF5 reports a failure. Closing twice is a no-op.
  void close();

 private:
  File(Handle file, FileInfo info);
  static File open_impl(const std::filesystem::path& path, const parallel::Comm* comm, bool create);
  Handle file_;
  FileInfo info_;
  Group root_;
};

}  // namespace mogras::io::h5
