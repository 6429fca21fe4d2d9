#pragma once
// Locations of test data and scratch space.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace mogras::test {

inline std::filesystem::path source_dir() {
  return MOGRAS_SOURCE_DIR;
}
inline std::filesystem::path shared_dir() {
  return MOGRAS_SHARED_DIR;
}
/// A real file under ../shared/data/real; empty path if ../shared is absent.
inline std::filesystem::path real_file(const std::string& rel) {
  auto p = shared_dir() / "data" / "real" / rel;
  return std::filesystem::exists(p) ? p : std::filesystem::path();
}
/// A fresh scratch folder unique to the running test.
inline std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto p = std::filesystem::path(MOGRAS_BINARY_DIR) / "test-scratch" /
           (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace mogras::test

/// Skips the test with a clear message when a real file from ../shared is absent.
#define MOGRAS_REQUIRE_REAL_FILE(var, rel)         \
  const auto var = ::mogras::test::real_file(rel); \
  if (var.empty()) GTEST_SKIP() << "../shared/data/real/" << rel << " not present"
