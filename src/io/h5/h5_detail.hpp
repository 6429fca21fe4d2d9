#pragma once
// Private helpers of the HDF5 layer: error checking, type mapping. Includes hdf5.h.
#include <hdf5.h>

#include <string>
#include <type_traits>

#include "mogras/io/h5/error.hpp"
#include "mogras/io/h5/handle.hpp"
#include "mogras/io/h5/object.hpp"
#include "mogras/io/h5/types.hpp"

namespace mogras::io::h5::detail {

static_assert(std::is_same_v<hid_t, Id>, "mogras::io::h5::Id must be hid_t");

/// Switches off HDF5's automatic error printing (once per process).
void init_library();
/// The current HDF5 error stack as text (one entry per line), then clears it.
std::string take_error_stack();

[[noreturn]] void fail(const std::string& action, const std::string& object,
                       const std::string& file);
/// A failure of our own checks (no HDF5 stack).
[[noreturn]] void fail_plain(const std::string& action, const std::string& object,
                             const std::string& file);

inline hid_t check_id(hid_t id, const std::string& action, const std::string& object,
                      const std::string& file) {
  if (id < 0) fail(action, object, file);
  return id;
}
inline herr_t check(herr_t rc, const std::string& action, const std::string& object,
                    const std::string& file) {
  if (rc < 0) fail(action, object, file);
  return rc;
}
inline hid_t check_id(hid_t id, const std::string& action, const Object& obj) {
  return check_id(id, action, obj.path(), obj.file().name);
}
inline herr_t check(herr_t rc, const std::string& action, const Object& obj) {
  return check(rc, action, obj.path(), obj.file().name);
}
inline Handle owned(Kind kind, hid_t id, const std::string& action, const Object& obj) {
  return Handle(kind, check_id(id, action, obj));
}

/// Native in-memory type of a numeric DType (a predefined id, never closed).
hid_t memory_type(DType t);
/// Little-endian standard file type of a numeric DType (predefined, never closed).
hid_t file_type(DType t);
/// A fixed-length null-padded UTF-8 string type of `size` bytes (size >= 1).
Handle string_type(std::size_t size);
/// The DType of an HDF5 datatype; strings also give their size (0 if variable-length).
/// Throws for types this layer does not handle.
DType classify(hid_t type, std::size_t* string_size, const Object& obj);
/// Removes trailing padding of a fixed-length string read from `type`.
std::string unpad(const char* p, std::size_t n, hid_t type);

}  // namespace mogras::io::h5::detail
