#include "mogras/io/h5/attribute.hpp"

#include <algorithm>

#include "h5_detail.hpp"

namespace mogras::io::h5 {

using detail::check;
using detail::check_id;

namespace {

std::string on(const std::string& verb, const std::string& name) {
  return verb + " attribute '" + name + "' of";
}

Handle open_attribute(const Object& obj, const std::string& name) {
  if (!has_attribute(obj, name)) detail::fail_plain(on("find", name), obj.path(), obj.file().name);
  return detail::owned(Kind::attribute, H5Aopen(obj.id(), name.c_str(), H5P_DEFAULT),
                       on("open", name), obj);
}

/// Creates (replacing any existing) attribute `name` of file type `type` over `space`.
Handle create_attribute(const Object& obj, const std::string& name, hid_t type, hid_t space) {
  if (has_attribute(obj, name)) check(H5Adelete(obj.id(), name.c_str()), on("replace", name), obj);
  return detail::owned(Kind::attribute,
                       H5Acreate2(obj.id(), name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                       on("create", name), obj);
}

herr_t collect_name(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->emplace_back(name);
  return 0;
}

}  // namespace

bool has_attribute(const Object& obj, const std::string& name) {
  const htri_t e = H5Aexists(obj.id(), name.c_str());
  check(e, on("test", name), obj);
  return e > 0;
}

std::vector<std::string> attribute_names(const Object& obj) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  check(H5Aiterate2(obj.id(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_name, &names),
        "list attributes of", obj);
  std::sort(names.begin(), names.end());
  return names;
}

void write_attribute(const Object& obj, const std::string& name, std::string_view value) {
  if (value.find('\0') != std::string_view::npos)
    detail::fail_plain(on("write", name) + " (string contains a NUL byte)", obj.path(),
                       obj.file().name);
  std::string buf(value);
  if (buf.empty()) buf.push_back('\0');  // HDF5 strings are at least one byte
  Handle type = detail::string_type(buf.size());
  Handle space = detail::owned(Kind::dataspace, H5Screate(H5S_SCALAR), "create dataspace", obj);
  Handle attr = create_attribute(obj, name, type.id(), space.id());
  check(H5Awrite(attr.id(), type.id(), buf.data()), on("write", name), obj);
}

void describe(const Object& obj, std::string_view units, std::string_view description) {
  if (!units.empty()) write_attribute(obj, "units", units);
  if (!description.empty()) write_attribute(obj, "description", description);
}

std::string read_string_attribute(const Object& obj, const std::string& name) {
  Handle attr = open_attribute(obj, name);
  Handle type = detail::owned(Kind::datatype, H5Aget_type(attr.id()), on("inspect", name), obj);
  Handle space = detail::owned(Kind::dataspace, H5Aget_space(attr.id()), on("inspect", name), obj);
  std::size_t size = 0;
  if (detail::classify(type.id(), &size, obj) != DType::string ||
      H5Sget_simple_extent_npoints(space.id()) != 1)
    detail::fail_plain(on("read", name) + " as one string", obj.path(), obj.file().name);
  if (size == 0) {  // variable-length
    Handle mem(Kind::datatype, check_id(H5Tcopy(H5T_C_S1), "copy string type", obj));
    check(H5Tset_size(mem.id(), H5T_VARIABLE), "set string size", obj);
    check(H5Tset_cset(mem.id(), H5Tget_cset(type.id())), "set string character set", obj);
    char* p = nullptr;
    check(H5Aread(attr.id(), mem.id(), &p), on("read", name), obj);
    std::string s = p ? std::string(p) : std::string();
    H5free_memory(p);
    return s;
  }
  std::string buf(size, '\0');
  check(H5Aread(attr.id(), type.id(), buf.data()), on("read", name), obj);
  return detail::unpad(buf.data(), size, type.id());
}

namespace detail {

void write_attribute_raw(const Object& obj, const std::string& name, DType type, const void* data,
                         std::size_t n, bool scalar) {
  Handle space;
  if (scalar) {
    space = owned(Kind::dataspace, H5Screate(H5S_SCALAR), "create dataspace", obj);
  } else {
    const hsize_t dim = n;
    space = owned(Kind::dataspace, H5Screate_simple(1, &dim, nullptr), "create dataspace", obj);
  }
  Handle attr = create_attribute(obj, name, file_type(type), space.id());
  if (n > 0) check(H5Awrite(attr.id(), memory_type(type), data), on("write", name), obj);
}

std::size_t attribute_size(const Object& obj, const std::string& name) {
  Handle attr = open_attribute(obj, name);
  Handle space = owned(Kind::dataspace, H5Aget_space(attr.id()), on("inspect", name), obj);
  const hssize_t n = H5Sget_simple_extent_npoints(space.id());
  check(n < 0 ? -1 : 0, on("inspect", name), obj);
  return static_cast<std::size_t>(n);
}

void read_attribute_raw(const Object& obj, const std::string& name, DType type, void* data,
                        std::size_t n) {
  Handle attr = open_attribute(obj, name);
  Handle ftype = owned(Kind::datatype, H5Aget_type(attr.id()), on("inspect", name), obj);
  Handle space = owned(Kind::dataspace, H5Aget_space(attr.id()), on("inspect", name), obj);
  const DType stored = classify(ftype.id(), nullptr, obj);
  if (!converts_losslessly(stored, type))
    fail_plain(on("read", name) + " as " + std::string(dtype_name(type)) + " (it holds " +
                   std::string(dtype_name(stored)) + ")",
               obj.path(), obj.file().name);
  const hssize_t have = H5Sget_simple_extent_npoints(space.id());
  if (have != static_cast<hssize_t>(n))
    fail_plain(on("read", name) + " (expected " + std::to_string(n) + " element(s), it has " +
                   std::to_string(have) + ")",
               obj.path(), obj.file().name);
  if (n > 0) check(H5Aread(attr.id(), memory_type(type), data), on("read", name), obj);
}

}  // namespace detail
}  // namespace mogras::io::h5
