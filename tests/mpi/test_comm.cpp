#include <gtest/gtest.h>

#include <numeric>
#include <string>

#include "mogras/core/bytes.hpp"
#include "mogras/core/log.hpp"
#include "mogras/parallel/comm.hpp"
#include "mogras/parallel/progress.hpp"

using mogras::parallel::Comm;
using mogras::parallel::Op;

TEST(Comm, Reductions) {
  auto c = Comm::world();
  const int p = c.size(), r = c.rank();
  EXPECT_DOUBLE_EQ(c.allreduce(static_cast<double>(r + 1), Op::sum), p * (p + 1) / 2.0);
  EXPECT_EQ(c.allreduce(std::int64_t{r}, Op::max), p - 1);
  EXPECT_EQ(c.allreduce(std::int64_t{r}, Op::min), 0);
  std::vector<double> v{1.0, static_cast<double>(r)};
  c.allreduce_inplace(v, Op::sum);
  EXPECT_DOUBLE_EQ(v[0], p);
  EXPECT_DOUBLE_EQ(v[1], p * (p - 1) / 2.0);
}

TEST(Comm, ExscanGivesOffsets) {
  auto c = Comm::world();
  // rank r contributes r+1 rows: offset = sum_{q<r} (q+1)
  const std::int64_t off = c.exscan(c.rank() + 1);
  EXPECT_EQ(off, static_cast<std::int64_t>(c.rank()) * (c.rank() + 1) / 2);
}

TEST(Comm, BroadcastStringAndPod) {
  auto c = Comm::world();
  std::string s = c.is_root() ? std::string("effective config\nwith lines") : std::string();
  c.broadcast(s);
  EXPECT_EQ(s, "effective config\nwith lines");
  struct Pod {
    int a;
    double b;
  } pod{0, 0};
  if (c.is_root()) pod = {7, 2.5};
  c.broadcast(pod);
  EXPECT_EQ(pod.a, 7);
  EXPECT_DOUBLE_EQ(pod.b, 2.5);
}

TEST(Comm, GathervAndAllgather) {
  auto c = Comm::world();
  std::vector<std::uint8_t> mine(static_cast<std::size_t>(c.rank()),
                                 static_cast<std::uint8_t>(c.rank()));
  auto all = c.gatherv_bytes(mine);
  if (c.is_root()) {
    ASSERT_EQ(static_cast<int>(all.size()), c.size());
    for (int r = 0; r < c.size(); ++r) {
      EXPECT_EQ(static_cast<int>(all[r].size()), r);
      for (auto b : all[r]) EXPECT_EQ(b, r);
    }
  } else {
    EXPECT_TRUE(all.empty());
  }
  auto g = c.allgather(10 * c.rank());
  for (int r = 0; r < c.size(); ++r) EXPECT_EQ(g[r], 10 * r);
}

TEST(Comm, AlltoallvDeliversPersonalisedBlocks) {
  auto c = Comm::world();
  std::vector<std::vector<std::uint8_t>> send(static_cast<std::size_t>(c.size()));
  for (int r = 0; r < c.size(); ++r) {
    mogras::ByteWriter w;
    w.put<int>(c.rank());
    w.put<int>(r);
    for (int k = 0; k < c.rank() + r; ++k) w.put<double>(k);
    send[r] = w.bytes();
  }
  auto got = c.alltoallv_bytes(send);
  for (int r = 0; r < c.size(); ++r) {
    mogras::ByteReader rd(got[r]);
    EXPECT_EQ(rd.get<int>(), r);
    EXPECT_EQ(rd.get<int>(), c.rank());
    for (int k = 0; k < c.rank() + r; ++k) EXPECT_DOUBLE_EQ(rd.get<double>(), k);
    EXPECT_TRUE(rd.done());
  }
}

TEST(Progress, CountsEveryUnitOnce) {
  auto c = Comm::world();
  // Uneven work: rank r owns r+2 units.
  const std::int64_t total = c.allreduce(std::int64_t{c.rank() + 2}, Op::sum);
  mogras::parallel::ProgressReporter rep(c, total, "units", 0.0);
  for (int i = 0; i < c.rank() + 2; ++i) {
    rep.completed();
    rep.poll();
  }
  EXPECT_EQ(rep.finish(), total);
}

TEST(Progress, FinalCountPrintedOnceWithAZeroInterval) {
  auto c = Comm::world();
  const std::int64_t total = c.allreduce(std::int64_t{2}, Op::sum);
  mogras::log::init(c.rank(), c.size(), mogras::log::Level::normal);
  ::testing::internal::CaptureStdout();
  {
    mogras::parallel::ProgressReporter rep(c, total, "units", 0.0);
    for (int i = 0; i < 2; ++i) {
      rep.completed();
      rep.poll();
    }
    EXPECT_EQ(rep.finish(), total);
  }
  const std::string out = ::testing::internal::GetCapturedStdout();
  mogras::log::init(c.rank(), c.size(), mogras::log::Level::quiet);
  const std::string last = "progress: " + std::to_string(total) + " / " + std::to_string(total);
  std::size_t count = 0;
  for (std::size_t p = out.find(last); p != std::string::npos; p = out.find(last, p + 1)) ++count;
  EXPECT_EQ(count, c.is_root() ? 1u : 0u) << out;
}
