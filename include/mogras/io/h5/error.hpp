#pragma once
// The one exception type of the HDF5 layer. Every negative HDF5 return becomes an h5::Error
// carrying what was being done, the object path and file name, and the HDF5 error stack
// text (HDF5's own automatic error printing is switched off).
// The HDF5 layer: docs/architecture.md (io/h5); the file mogras writes: docs/output-format.md.
#include <string>

#include "mogras/core/error.hpp"

namespace mogras::io::h5 {

class Error : public mogras::Error {
 public:
  /// `action`: what failed ("open dataset"); `object`: HDF5 path inside the file (may be
  /// empty); `file`: file name; `stack`: HDF5 error stack, one entry per line (may be empty).
  Error(std::string action, std::string object, std::string file, std::string stack);
  const std::string& action() const { return action_; }
  const std::string& object() const { return object_; }
  const std::string& file() const { return file_; }
  const std::string& stack() const { return stack_; }

 private:
  std::string action_, object_, file_, stack_;
};

}  // namespace mogras::io::h5
