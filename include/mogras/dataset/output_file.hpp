#pragma once
// Opening a mogras output file (docs/output-format.md) for reading: one way for every command
// that reads one (info, export, evaluate, render, report), so each refuses what is not an
// output with the same messages, naming the file, before HDF5 touches it.
#include <filesystem>
#include <initializer_list>

#include "mogras/core/error.hpp"
#include "mogras/io/h5/file.hpp"

namespace mogras::dataset {

/// The file is missing, a directory, not HDF5, or an HDF5 file that is not a mogras output.
class NotOutputError : public mogras::Error {
 public:
  using mogras::Error::Error;
};

/// Opens `path` read-only, serially. Throws NotOutputError naming the file when there is no
/// such file, it is a directory or not a regular file (HDF5 would block on a FIFO; a device is
/// no output), HDF5 cannot open it, or its root lacks one of `attributes` (every mogras output
/// has schema_version, mogras_version and config).
io::h5::File open_output_file(const std::filesystem::path& path,
                              std::initializer_list<const char*> attributes = {
                                  "schema_version", "mogras_version", "config"});

}  // namespace mogras::dataset
