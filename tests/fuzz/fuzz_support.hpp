#pragma once
// Shared by the libFuzzer targets of tests/fuzz/ (docs/robustness.md, "Fuzzing"): a scratch
// folder per process for the readers that take a path, the split of one input into parts,
// the line between an expected rejection (a mogras::Error) and a finding, and FUZZ_CHECK for
// invariants of accepted output.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "mogras/core/error.hpp"

/// An invariant of accepted output: a violation is a finding (message, then a trap).
#define FUZZ_CHECK(cond)                                                                  \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::fprintf(stderr, "FUZZ_CHECK failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      __builtin_trap();                                                                   \
    }                                                                                     \
  } while (0)

namespace mogras::fuzz {

/// A folder of this process (mkdtemp under $TMPDIR or /tmp), removed when the process ends
/// normally. Readers that only take a path read the input from a file in it.
class ScratchDir {
 public:
  ScratchDir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/mogras-fuzz-XXXXXX";
    if (!::mkdtemp(pattern.data())) {
      std::perror("mkdtemp");
      std::abort();
    }
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline const std::filesystem::path& scratch_dir() {
  static const ScratchDir dir;
  return dir.path();
}

/// Writes `bytes` to `path` (replacing it); a failure to write is the harness's, so it aborts.
inline void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz harness: cannot write %s\n", path.c_str());
    std::abort();
  }
}

/// Writes `bytes` to `name` in the scratch folder and returns its path.
inline std::filesystem::path scratch_file(const std::string& name, std::string_view bytes) {
  const std::filesystem::path p = scratch_dir() / name;
  write_file(p, bytes);
  return p;
}

/// The parts of an input separated by NUL bytes (formats whose text never holds one).
inline std::vector<std::string_view> split_nul(std::string_view s) {
  std::vector<std::string_view> parts;
  for (;;) {
    const auto z = s.find('\0');
    parts.push_back(s.substr(0, z));
    if (z == std::string_view::npos) return parts;
    s.remove_prefix(z + 1);
  }
}

/// Runs `f`. A mogras::Error is an expected rejection of bad input (false), except a failed
/// MOGRAS_ASSERT, a programming error, which aborts. Anything else (std::bad_alloc, a
/// std::length_error, a nlohmann or toml++ exception, ...) propagates out of
/// LLVMFuzzerTestOneInput, so libFuzzer reports it as a crash (uncaught exception).
template <class F>
bool accepts(F&& f) {
  try {
    f();
    return true;
  } catch (const Error& e) {
    // check_failed's message of a MOGRAS_ASSERT; other messages start with a file name or a
    // fixed text, never with input, so the input cannot forge this prefix.
    if (std::string_view(e.what()).starts_with("internal assertion (check '")) {
      std::fprintf(stderr, "failed MOGRAS_ASSERT: %s\n", e.what());
      std::abort();
    }
    return false;
  }
}

}  // namespace mogras::fuzz
