// parallel_for / parallel_for_with: every item once, per-thread state, errors in item order.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "mogras/core/parallel_for.hpp"

namespace mogras {
namespace {

TEST(ParallelFor, EveryItemRunsOnceForAnyThreadCount) {
  for (int threads : {1, 2, 3, 0}) {
    std::vector<int> hits(101, 0);
    parallel_for(101, threads, [&](int i) { ++hits[i]; });
    for (int i = 0; i < 101; ++i) EXPECT_EQ(hits[i], 1) << "item " << i << ", threads " << threads;
  }
  parallel_for(0, 2, [](int) { FAIL() << "no items: never called"; });
}

TEST(ParallelFor, StateIsPerThreadAndReusedAcrossItems) {
  struct Workspace {
    int items = 0;  // items this thread's workspace served
  };
  std::atomic<int> total{0}, reused{0};
  parallel_for_with<Workspace>(40, 2, [&](int, Workspace& ws) {
    if (ws.items++ > 0) ++reused;
    ++total;
  });
  EXPECT_EQ(total.load(), 40);
  EXPECT_GE(reused.load(), 40 - 2);  // at most one fresh workspace per thread
}

TEST(ParallelFor, FirstErrorInItemOrderIsRethrownAfterAllItemsRan) {
  for (int threads : {1, 2, 3}) {
    std::atomic<int> ran{0};
    try {
      parallel_for(30, threads, [&](int i) {
        ++ran;
        if (i == 7 || i == 21 || i == 3) throw std::runtime_error("item " + std::to_string(i));
      });
      FAIL() << "expected an exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "item 3") << "threads " << threads;
    }
    EXPECT_EQ(ran.load(), 30);  // the others still ran: no half-finished batch
  }
}

}  // namespace
}  // namespace mogras
