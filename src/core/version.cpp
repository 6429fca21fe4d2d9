#include "mogras/core/version.hpp"

#include "mogras/core/version_info.hpp"

namespace mogras {
std::string version() {
  return MOGRAS_VERSION_STRING;
}
std::string git_commit() {
  return MOGRAS_GIT_COMMIT;
}
}  // namespace mogras
