#pragma once
// Exception types and checks. MOGRAS_CHECK is always on (input validation, invariants whose
// failure depends on data); MOGRAS_ASSERT is for programming errors and compiled out in
// release builds (NDEBUG).
// See docs/architecture.md, "Errors".
#include <sstream>
#include <stdexcept>
#include <string>

namespace mogras {

/// Base of every mogras exception.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input data: names the file, the place in it and what was expected.
class InputError : public Error {
 public:
  InputError(std::string file, std::string where, const std::string& what);
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }
  /// The message without the file/place prefix.
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, where_, reason_;
};

/// Bad configuration: names the key, the value and what is allowed.
class ConfigError : public Error {
 public:
  using Error::Error;
};

/// The message of any exception for a report: e.what() of a mogras Error; for the standard
/// ones that say little (std::bad_alloc: "std::bad_alloc") what happened, e.g. "out of memory
/// (std::bad_alloc)". Callers prefix the file or item that failed.
std::string describe_exception(const std::exception& e);

/// A run that would produce nothing: every scene skipped (and run.allow_empty = false).
/// Raised identically on every rank before the output is written, so an existing output is
/// never replaced by an empty one; `mogras run` exits with status 3 (docs/robustness.md).
class EmptyRunError : public Error {
 public:
  using Error::Error;
};

/// A run stopped by a signal (core/interrupt.hpp) after committing its finished scenes to the
/// checkpoint. Raised identically on every rank; `mogras run` exits with status 4
/// (docs/checkpoint.md).
class InterruptedError : public Error {
 public:
  using Error::Error;
};

namespace detail {
[[noreturn]] void check_failed(const char* expr, const char* file, int line,
                               const std::string& msg);
}  // namespace detail

}  // namespace mogras

#define MOGRAS_CHECK(cond, msg)                                                          \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::ostringstream mogras_check_os_;                                               \
      mogras_check_os_ << msg;                                                           \
      ::mogras::detail::check_failed(#cond, __FILE__, __LINE__, mogras_check_os_.str()); \
    }                                                                                    \
  } while (0)

#ifdef NDEBUG
#define MOGRAS_ASSERT(cond) ((void)0)
#else
#define MOGRAS_ASSERT(cond) MOGRAS_CHECK(cond, "internal assertion")
#endif
