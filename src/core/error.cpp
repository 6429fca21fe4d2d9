#include "mogras/core/error.hpp"

#include <new>

namespace mogras {

namespace {
std::string compose(const std::string& file, const std::string& where, const std::string& what) {
  std::string s;
  s.append(file);
  if (!where.empty()) {
    if (!s.empty()) s.append(": ");
    s.append(where);
  }
  if (!s.empty()) s.append(": ");
  s.append(what);
  return s;
}
}  // namespace

InputError::InputError(std::string file, std::string where, const std::string& what)
    : Error(compose(file, where, what)),
      file_(std::move(file)),
      where_(std::move(where)),
      reason_(what) {}

std::string describe_exception(const std::exception& e) {
  if (dynamic_cast<const Error*>(&e) != nullptr) return e.what();
  if (dynamic_cast<const std::bad_array_new_length*>(&e) != nullptr)
    return std::string("an allocation of an impossible size (") + e.what() + ")";
  if (dynamic_cast<const std::bad_alloc*>(&e) != nullptr)
    return std::string("out of memory (") + e.what() + ")";
  if (dynamic_cast<const std::length_error*>(&e) != nullptr)
    return std::string("a size beyond what can be allocated (") + e.what() + ")";
  return std::string("unexpected error: ") + e.what();
}

namespace detail {
void check_failed(const char* expr, const char* file, int line, const std::string& msg) {
  std::ostringstream os;
  os << msg << " (check '" << expr << "' failed at " << file << ":" << line << ")";
  throw Error(os.str());
}
}  // namespace detail

}  // namespace mogras
