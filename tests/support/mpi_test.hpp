#pragma once
// Checks for MPI tests that all ranks take together.
//
// A fatal assertion (ASSERT_*) returns from the current function on the rank where it fails
// only: when a collective call follows, the other ranks wait in it until the test times out,
// and the failure is never reported. Before a collective, check with ASSERT_ALL_RANKS: every
// rank evaluates the condition, the ranks agree (logical AND over the communicator), and when
// it is false on any rank, every rank records a fatal failure naming the ranks where it was
// false and returns. ASSERT_* stays right where no collective follows in the same function
// (e.g. inside a helper called on rank 0 only).
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/parallel/comm.hpp"

namespace mogras::test {

/// Collective: the ranks where `ok` is false, in rank order (the same list on every rank).
inline std::vector<int> failing_ranks(const parallel::Comm& comm, bool ok) {
  const auto flags = comm.allgather(std::int64_t{ok ? 1 : 0});
  std::vector<int> failed;
  for (std::size_t r = 0; r < flags.size(); ++r)
    if (flags[r] == 0) failed.push_back(static_cast<int>(r));
  return failed;
}

/// Collective: true on every rank when `ok` is true on every rank, else false on every rank.
inline bool all_ranks(const parallel::Comm& comm, bool ok) {
  return failing_ranks(comm, ok).empty();
}

/// The outcome of ASSERT_ALL_RANKS: true when the condition held on every rank.
struct RankAgreement {
  std::vector<int> failed;  ///< ranks where the condition was false
  int rank = 0;             ///< this rank
  explicit operator bool() const { return failed.empty(); }
  std::string message(const char* condition) const {
    std::string ranks;
    bool here = false;
    for (int r : failed) {
      if (!ranks.empty()) ranks += ", ";
      ranks += std::to_string(r);
      here = here || r == rank;
    }
    return std::string("Agreement of all ranks failed: ") + condition + " is false on rank" +
           (failed.size() > 1 ? "s " : " ") + ranks +
           (here ? "" : " (true here); every rank stops this test");
  }
};

inline RankAgreement agree(const parallel::Comm& comm, bool ok) {
  return {failing_ranks(comm, ok), comm.rank()};
}

/// Collective: a fresh scratch folder for the running test at this rank count (rank 0 makes it;
/// every rank gets the same path), so the 1-, 2- and 3-rank runs of a test never share files.
inline std::filesystem::path mpi_scratch_dir(const parallel::Comm& comm) {
  std::string dir;
  if (comm.is_root()) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const auto p = std::filesystem::path(MOGRAS_BINARY_DIR) / "test-scratch" /
                   (std::string(info->test_suite_name()) + "." + info->name() + ".np" +
                    std::to_string(comm.size()));
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    dir = p.string();
  }
  comm.broadcast(dir);
  comm.barrier();
  return dir;
}

}  // namespace mogras::test

/// Collective ASSERT_TRUE(condition) (see the top of this file): must be reached by every rank.
/// Text streamed into it (`ASSERT_ALL_RANKS(comm, ok) << detail;`) is this rank's.
#define ASSERT_ALL_RANKS(comm, condition)                              \
  GTEST_AMBIGUOUS_ELSE_BLOCKER_                                        \
  if (const ::mogras::test::RankAgreement mogras_agreement_ =          \
          ::mogras::test::agree((comm), static_cast<bool>(condition))) \
    ;                                                                  \
  else                                                                 \
    GTEST_FATAL_FAILURE_(mogras_agreement_.message(#condition).c_str())
