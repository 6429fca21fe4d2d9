// GoogleTest main for MPI tests: initialises MPI, runs every test on every rank, and makes the
// exit code non-zero if any rank failed. Only rank 0 prints the result listing.
#include <gtest/gtest.h>

#include "mogras/core/log.hpp"
#include "mogras/parallel/comm.hpp"

int main(int argc, char** argv) {
  mogras::parallel::Environment env(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  auto comm = mogras::parallel::Comm::world();
  mogras::log::init(comm.rank(), comm.size(), mogras::log::Level::quiet);
  if (comm.rank() != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  const int rc = RUN_ALL_TESTS();
  const auto worst = comm.allreduce(static_cast<std::int64_t>(rc), mogras::parallel::Op::max);
  return worst == 0 ? 0 : 1;
}
