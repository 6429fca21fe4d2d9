#pragma once
// The mogras version and build information. See docs/development.md, "Build".
#include <string>

namespace mogras {
/// Semantic version of mogras, e.g. "0.1.0".
std::string version();
/// Git commit the binary was built from (`git describe --always --dirty`), or "unknown".
std::string git_commit();
}  // namespace mogras
