#include "mogras/core/error.hpp"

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

namespace detail {
void check_failed(const char* expr, const char* file, int line, const std::string& msg) {
  std::ostringstream os;
  os << msg << " (check '" << expr << "' failed at " << file << ":" << line << ")";
  throw Error(os.str());
}
}  // namespace detail

}  // namespace mogras
