#pragma once
// Common part of files' groups and datasets: the open handle, the object's path inside the
// file and the facts about the file that error messages and parallel writes need.
// The HDF5 layer: docs/architecture.md (io/h5); the file mogras writes: docs/output-format.md.
#include <string>

#include "mogras/io/h5/handle.hpp"

namespace mogras::io::h5 {

/// What every object remembers about the file it lives in.
struct FileInfo {
  std::string name;       ///< the file name as given when opening
  bool parallel = false;  ///< opened with the MPI-IO driver
  int comm_size = 1;      ///< ranks of the communicator the file was opened on
  bool writable = false;
};

class Object {
 public:
  Object(Handle handle, FileInfo file, std::string path)
      : handle_(std::move(handle)), file_(std::move(file)), path_(std::move(path)) {}

  /// Absolute path inside the file ("/scenes/stats").
  const std::string& path() const { return path_; }
  const FileInfo& file() const { return file_; }
  /// The raw hid_t, for calls this layer does not wrap.
  Id id() const { return handle_.id(); }
  /// Closes the object now (throws h5::Error on failure); later use is an error.
  void close();

  /// Path of a child named `rel` (absolute `rel` is returned unchanged).
  std::string child_path(const std::string& rel) const;

 private:
  Handle handle_;
  FileInfo file_;
  std::string path_;
};

}  // namespace mogras::io::h5
