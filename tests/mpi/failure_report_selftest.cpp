// Deliberately failing tests of the MPI test machinery itself (tests/support/mpi_main.cpp and
// ASSERT_ALL_RANKS in tests/support/mpi_test.hpp). Not a test on its own: the ctest test
// mpi_failure_report runs it under mpirun -n 2 through check_failure_report.cmake, which
// requires a non-zero exit, rank 1's failures printed with its rank, every rank stopped by a
// failed agreement, and the ranks still in step afterwards.
#include <gtest/gtest.h>

#include "mogras/parallel/comm.hpp"
#include "mpi_test.hpp"

using mogras::parallel::Comm;

TEST(FailureReport, FailsOnRankOneOnly) {
  const auto comm = Comm::world();
  EXPECT_NE(comm.rank(), 1) << "deliberate failure on rank one";
}

TEST(FailureReport, AgreementStopsEveryRank) {
  const auto comm = Comm::world();
  ASSERT_ALL_RANKS(comm, comm.rank() != 1);
  ADD_FAILURE() << "continued past a failed agreement";
  comm.barrier();
}

TEST(FailureReport, RanksStillInStep) {
  // Every rank reaches this collective from the same test, whatever failed before it.
  const auto comm = Comm::world();
  const auto tests =
      comm.allgather(::testing::UnitTest::GetInstance()->current_test_info()->line());
  for (const auto t : tests) EXPECT_EQ(t, tests.front());
}
