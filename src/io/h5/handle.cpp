#include "mogras/io/h5/handle.hpp"

#include "h5_detail.hpp"

namespace mogras::io::h5 {

namespace {
herr_t close_id(Kind kind, hid_t id) {
  switch (kind) {
    case Kind::file:
      return H5Fclose(id);
    case Kind::group:
      return H5Gclose(id);
    case Kind::dataset:
      return H5Dclose(id);
    case Kind::dataspace:
      return H5Sclose(id);
    case Kind::datatype:
      return H5Tclose(id);
    case Kind::plist:
      return H5Pclose(id);
    case Kind::attribute:
      return H5Aclose(id);
  }
  return -1;
}
const char* kind_name(Kind kind) {
  switch (kind) {
    case Kind::file:
      return "file";
    case Kind::group:
      return "group";
    case Kind::dataset:
      return "dataset";
    case Kind::dataspace:
      return "dataspace";
    case Kind::datatype:
      return "datatype";
    case Kind::plist:
      return "property list";
    case Kind::attribute:
      return "attribute";
  }
  return "object";
}
}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    kind_ = o.kind_;
    id_ = o.id_;
    o.id_ = -1;
  }
  return *this;
}

void Handle::close() {
  if (id_ < 0) return;
  const hid_t id = id_;
  id_ = -1;
  if (close_id(kind_, id) < 0) detail::fail(std::string("close ") + kind_name(kind_), "", "");
}

void Handle::reset() noexcept {
  if (id_ < 0) return;
  if (close_id(kind_, id_) < 0) H5Eclear2(H5E_DEFAULT);
  id_ = -1;
}

}  // namespace mogras::io::h5
