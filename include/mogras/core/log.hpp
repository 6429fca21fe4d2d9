#pragma once
// Rank-aware logging. Info and debug messages are printed by rank 0 only (progress, summaries);
// warnings and errors are printed by whichever rank raises them, tagged with the rank and the
// scene being processed (set per thread with log::SceneScope). Thread-safe.
// See docs/architecture.md, "Modules".
#include <sstream>
#include <string>
#include <string_view>

namespace mogras::log {

enum class Level { quiet = 0, normal = 1, verbose = 2 };

/// Called once after MPI is initialised.
void init(int rank, int size, Level level);
Level level();
int rank();

/// Scene (or other work unit) id attached to messages from this thread while alive.
class SceneScope {
 public:
  explicit SceneScope(std::string id);
  ~SceneScope();
  SceneScope(const SceneScope&) = delete;
  SceneScope& operator=(const SceneScope&) = delete;

 private:
  std::string previous_;
};

void write_info(std::string_view msg);     // rank 0, unless quiet
void write_debug(std::string_view msg);    // rank 0, verbose only
void write_warning(std::string_view msg);  // any rank, always
void write_error(std::string_view msg);    // any rank, always
/// Number of warnings written by this process (for the run summary).
long warning_count();

namespace detail {
template <class... Args>
std::string join(const Args&... args) {
  std::ostringstream os;
  (os << ... << args);
  return os.str();
}
}  // namespace detail

template <class... Args>
void info(const Args&... args) {
  if (rank() == 0 && level() >= Level::normal) write_info(detail::join(args...));
}
template <class... Args>
void debug(const Args&... args) {
  if (rank() == 0 && level() >= Level::verbose) write_debug(detail::join(args...));
}
template <class... Args>
void warn(const Args&... args) {
  write_warning(detail::join(args...));
}
template <class... Args>
void error(const Args&... args) {
  write_error(detail::join(args...));
}

}  // namespace mogras::log
