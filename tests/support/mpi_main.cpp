// GoogleTest main for MPI tests: initialises MPI, runs every test on every rank, and makes the
// exit code non-zero if any rank failed. Rank 0 prints gtest's usual listing; every other rank
// prints only its failures (each failed assertion and each failed test), every line prefixed
// with "[rank r]", so a failure on any rank is shown. At the end rank 0 names the ranks that
// failed. (tests/mpi/check_failure_report.cmake checks this output.)
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>

#include "mogras/core/log.hpp"
#include "mogras/parallel/comm.hpp"

namespace {

class RankFailurePrinter : public ::testing::EmptyTestEventListener {
 public:
  explicit RankFailurePrinter(int rank) : prefix_("[rank " + std::to_string(rank) + "] ") {}

  void OnTestPartResult(const ::testing::TestPartResult& part) override {
    if (!part.failed()) return;
    std::ostringstream s;
    s << (part.file_name() ? part.file_name() : "unknown file");
    if (part.line_number() >= 0) s << ":" << part.line_number();
    s << ": Failure\n" << part.message();
    print(s.str());
  }

  void OnTestEnd(const ::testing::TestInfo& test) override {
    if (test.result()->Failed())
      print(std::string("[  FAILED  ] ") + test.test_suite_name() + "." + test.name());
  }

  void OnTestProgramEnd(const ::testing::UnitTest& unit) override {
    if (unit.failed_test_count() > 0)
      print(std::to_string(unit.failed_test_count()) + " FAILED TEST" +
            (unit.failed_test_count() == 1 ? "" : "S") + " on this rank");
  }

 private:
  /// Every line prefixed, written in one call so lines of different ranks do not mix.
  void print(const std::string& text) const {
    std::string out;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) out += prefix_ + line + "\n";
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::fflush(stdout);
  }
  std::string prefix_;
};

}  // namespace

int main(int argc, char** argv) {
  mogras::parallel::Environment env(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  auto comm = mogras::parallel::Comm::world();
  mogras::log::init(comm.rank(), comm.size(), mogras::log::Level::quiet);
  if (comm.rank() != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
    listeners.Append(new RankFailurePrinter(comm.rank()));
  }
  const int rc = RUN_ALL_TESTS();
  const auto codes = comm.allgather(static_cast<std::int64_t>(rc));
  std::string failed;
  for (std::size_t r = 0; r < codes.size(); ++r)
    if (codes[r] != 0) {
      if (!failed.empty()) failed += ' ';
      failed += std::to_string(r);
    }
  if (comm.is_root() && !failed.empty()) {
    std::printf("[  FAILED  ] on rank(s) %s of %d (the listing above is rank 0's)\n",
                failed.c_str(), comm.size());
    std::fflush(stdout);
  }
  return failed.empty() ? 0 : 1;
}
