#include <gtest/gtest.h>

#include "mogras/core/error.hpp"
#include "mogras/dataset/redistribute.hpp"
#include "mogras/parallel/partition.hpp"
#include "mpi_test.hpp"

using namespace mogras;

namespace {
std::string name_of(std::size_t i) {
  std::string s = "s";
  s += std::to_string(i);
  return s;
}
}  // namespace

TEST(Redistribute, BlocksInCatalogueOrderWhateverComputedThem) {
  auto comm = parallel::Comm::world();
  for (std::size_t n : {0u, 1u, 2u, 7u, 20u}) {
    // Compute with the longest-first partition of uneven costs (not contiguous per rank).
    std::vector<double> costs(n);
    for (std::size_t i = 0; i < n; ++i) costs[i] = static_cast<double>((i * 7) % 5 + 1);
    const auto owner = parallel::partition_longest_first(costs, comm.size());
    std::vector<dataset::SceneResult> computed;
    for (std::size_t i : parallel::owned_items(owner, comm.rank())) {
      dataset::SceneResult r;
      r.index = static_cast<std::int64_t>(i);
      r.id = name_of(i);
      r.receptacles.resize(i % 3);
      r.times.rank = comm.rank();
      computed.push_back(r);
    }
    const auto block = dataset::redistribute_to_blocks(comm, computed, n);
    const std::size_t lo = dataset::block_begin(n, comm.size(), comm.rank());
    const std::size_t hi = dataset::block_begin(n, comm.size(), comm.rank() + 1);
    // The next iteration redistributes again (a collective): every rank stops together.
    ASSERT_ALL_RANKS(comm, block.size() == hi - lo)
        << "n = " << n << ": block of " << block.size() << " results, expected " << hi - lo;
    for (std::size_t k = 0; k < block.size(); ++k) {
      EXPECT_EQ(block[k].index, static_cast<std::int64_t>(lo + k));
      EXPECT_EQ(block[k].id, name_of(lo + k));
      EXPECT_EQ(block[k].receptacles.size(), (lo + k) % 3);
      EXPECT_EQ(block[k].times.rank, owner[lo + k]);
    }
  }
}

TEST(Redistribute, MissingResultIsDetected) {
  auto comm = parallel::Comm::world();
  // Nobody computes index 0 of a 1-scene catalogue: the owner of block 0 must notice.
  std::vector<dataset::SceneResult> none;
  if (dataset::block_begin(1, comm.size(), comm.rank() + 1) > 0 &&
      dataset::block_begin(1, comm.size(), comm.rank()) == 0) {
    EXPECT_THROW(dataset::redistribute_to_blocks(comm, none, 1), mogras::Error);
  } else {
    EXPECT_NO_THROW(dataset::redistribute_to_blocks(comm, none, 1));
  }
}
