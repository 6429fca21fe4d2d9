#include "mogras/io/h5/object.hpp"

#include "h5_detail.hpp"

namespace mogras::io::h5 {

std::string Object::child_path(const std::string& rel) const {
  if (!rel.empty() && rel.front() == '/') return rel;
  if (path_.empty() || path_ == "/") return "/" + rel;
  return path_ + "/" + rel;
}

void Object::close() {
  try {
    handle_.close();
  } catch (const Error& e) {
    throw Error(e.action(), path_, file_.name, e.stack());
  }
}

}  // namespace mogras::io::h5
