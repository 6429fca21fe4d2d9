#pragma once
// Attributes on files (their root group), groups and datasets: fixed-length UTF-8 strings
// (shown plainly by h5dump), numeric scalars and 1-D numeric arrays. Writing an existing
// attribute replaces it. In a parallel file every rank writes the same value.
// The HDF5 layer: docs/architecture.md (io/h5); the file mogras writes: docs/output-format.md.
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mogras/io/h5/object.hpp"
#include "mogras/io/h5/types.hpp"

namespace mogras::io::h5 {

namespace detail {
void write_attribute_raw(const Object& obj, const std::string& name, DType type, const void* data,
                         std::size_t n, bool scalar);
void read_attribute_raw(const Object& obj, const std::string& name, DType type, void* data,
                        std::size_t n);
std::size_t attribute_size(const Object& obj, const std::string& name);
}  // namespace detail

void write_attribute(const Object& obj, const std::string& name, std::string_view value);
inline void write_attribute(const Object& obj, const std::string& name, const char* value) {
  write_attribute(obj, name, std::string_view(value));
}
template <Numeric T>
void write_attribute(const Object& obj, const std::string& name, T value) {
  detail::write_attribute_raw(obj, name, dtype_of<T>(), &value, 1, true);
}
/// A 1-D array attribute (an empty array is stored with zero elements).
template <Numeric T>
void write_attribute(const Object& obj, const std::string& name, std::span<const T> values) {
  detail::write_attribute_raw(obj, name, dtype_of<T>(), values.data(), values.size(), false);
}
template <Numeric T>
void write_attribute(const Object& obj, const std::string& name, const std::vector<T>& values) {
  write_attribute(obj, name, std::span<const T>(values));
}
/// The `units` and `description` attributes every dataset carries (empty ones are skipped).
void describe(const Object& obj, std::string_view units, std::string_view description);

bool has_attribute(const Object& obj, const std::string& name);
/// Names of all attributes, in name order.
std::vector<std::string> attribute_names(const Object& obj);

/// Reads a string attribute (fixed- or variable-length); padding is stripped.
std::string read_string_attribute(const Object& obj, const std::string& name);
/// Reads a one-element numeric attribute; the stored type must convert losslessly to T.
template <Numeric T>
T read_attribute(const Object& obj, const std::string& name) {
  T v{};
  detail::read_attribute_raw(obj, name, dtype_of<T>(), &v, 1);
  return v;
}
/// Reads a numeric attribute of any number of elements.
template <Numeric T>
std::vector<T> read_array_attribute(const Object& obj, const std::string& name) {
  std::vector<T> v(detail::attribute_size(obj, name));
  detail::read_attribute_raw(obj, name, dtype_of<T>(), v.data(), v.size());
  return v;
}

}  // namespace mogras::io::h5
