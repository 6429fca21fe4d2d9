// The clips drawn for a receptacle: distinct, in range, a prefix of one shuffle keyed by
// (seed, scene, "clips", receptacle), and fixed for a given key.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <set>

#include "mogras/core/rng.hpp"
#include "mogras/dataset/clip_draw.hpp"

namespace mogras::dataset {
namespace {

const std::uint64_t kScene = hash_string("proc0003_00");

TEST(ClipDraw, DistinctClipsInRange) {
  for (int nclips : {1, 2, 5, 17})
    for (std::int64_t count : {1, 3, 17, 40}) {
      const auto d = draw_clips(7, kScene, 2, nclips, count);
      ASSERT_EQ(d.size(), static_cast<std::size_t>(std::min<std::int64_t>(nclips, count)));
      EXPECT_EQ(std::set<int>(d.begin(), d.end()).size(), d.size()) << "repeated clip";
      for (int c : d) {
        EXPECT_GE(c, 0);
        EXPECT_LT(c, nclips);
      }
    }
  EXPECT_TRUE(draw_clips(7, kScene, 2, 5, 0).empty());
  EXPECT_TRUE(draw_clips(7, kScene, 2, 5, -1).empty());
  EXPECT_TRUE(draw_clips(7, kScene, 2, 0, 3).empty());
}

TEST(ClipDraw, AllClipsWhenTheLibraryIsSmaller) {
  auto d = draw_clips(7, kScene, 0, 6, 10);
  std::sort(d.begin(), d.end());
  EXPECT_EQ(d, (std::vector<int>{0, 1, 2, 3, 4, 5}));
}

TEST(ClipDraw, PrefixOfAFisherYatesShuffleOfTheDocumentedStream) {
  const int n = 12;
  std::vector<int> full(n);
  std::iota(full.begin(), full.end(), 0);
  Rng rng({3, kScene, hash_string("clips"), 4});
  for (int i = 0; i < n; ++i)
    std::swap(full[static_cast<std::size_t>(i)],
              full[static_cast<std::size_t>(rng.uniform_int(i, n - 1))]);
  for (int count = 0; count <= n; ++count) {
    const auto d = draw_clips(3, kScene, 4, n, count);
    EXPECT_EQ(d, std::vector<int>(full.begin(), full.begin() + count)) << count;
  }
}

TEST(ClipDraw, KeyedBySeedSceneAndReceptacle) {
  const auto d = draw_clips(1, kScene, 0, 20, 20);
  EXPECT_EQ(draw_clips(1, kScene, 0, 20, 20), d);
  EXPECT_NE(draw_clips(2, kScene, 0, 20, 20), d);
  EXPECT_NE(draw_clips(1, hash_string("proc0004_00"), 0, 20, 20), d);
  EXPECT_NE(draw_clips(1, kScene, 1, 20, 20), d);
  // Known answer: the draw is part of the output's reproducibility (a change here changes
  // which clips every dataset uses).
  EXPECT_EQ(draw_clips(1, kScene, 0, 10, 4), (std::vector<int>{8, 4, 2, 7}));
}

}  // namespace
}  // namespace mogras::dataset
