#include <gtest/gtest.h>

#include <numeric>

#include "mogras/parallel/partition.hpp"

using mogras::parallel::owned_items;
using mogras::parallel::partition_longest_first;

TEST(Partition, LongestFirstBalances) {
  // Classic LPT example: costs 7 6 5 4 3 2 on 2 ranks -> loads 14 and 13.
  std::vector<double> c{2, 7, 4, 6, 3, 5};
  auto owner = partition_longest_first(c, 2);
  double load[2] = {0, 0};
  for (std::size_t i = 0; i < c.size(); ++i) load[owner[i]] += c[i];
  EXPECT_EQ(owner[1], 0);  // largest first to rank 0
  EXPECT_EQ(owner[3], 1);
  EXPECT_LE(std::abs(load[0] - load[1]), 1.0);
}

TEST(Partition, EveryItemOwnedOnce) {
  std::vector<double> c(37);
  std::iota(c.begin(), c.end(), 1.0);
  for (int n : {1, 2, 3, 5, 64}) {
    auto owner = partition_longest_first(c, n);
    std::size_t total = 0;
    for (int r = 0; r < n; ++r) total += owned_items(owner, r).size();
    EXPECT_EQ(total, c.size());
  }
}

TEST(Partition, TiesAreDeterministic) {
  std::vector<double> c(10, 1.0);
  auto a = partition_longest_first(c, 3);
  auto b = partition_longest_first(c, 3);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a[0], 0);
  EXPECT_EQ(a[1], 1);
  EXPECT_EQ(a[2], 2);
}
