// gather_statistics: from scene results, equal to compute_statistics of the same rows; and at
// any rank count, each rank holding its output block, the same bytes on every rank as one
// process computing from all results (the sums run in file row order).
#include <gtest/gtest.h>

#include "mogras/dataset/redistribute.hpp"
#include "mogras/dataset/statistics.hpp"
#include "mpi_test.hpp"

namespace mogras::dataset {
namespace {

TEST(GatherStatistics, GatherFromSceneResultsMatchesTheRows) {
  // Two processed scenes and a skipped one, as an output block holds them.
  std::vector<SceneResult> block(3);
  block[0].split = 1;
  block[0].approaches.resize(2);
  block[0].approaches[0].object = 4;
  block[0].approaches[1].object = -1;
  block[0].grasps.resize(2);
  block[0].grasps[0].success = 1;
  SequenceRow q;
  q.approach = 0;
  q.num_frames = 50;
  q.fps = 25;
  q.scene_depth = 0.004;
  q.ik_error = 0.001;
  block[0].sequences.push_back(q);
  q.approach = 1;
  q.drop = static_cast<std::int8_t>(SequenceDrop::velocity_jump);
  q.num_frames = 0;
  block[0].sequences.push_back(q);
  block[1].skipped = true;
  block[2].split = 0;
  block[2].approaches.resize(1);
  block[2].approaches[0].object = 2;
  q = SequenceRow{};
  q.num_frames = 40;
  q.scene_depth = 0.002;
  block[2].sequences.push_back(q);
  block[2].grasps.resize(1);

  const std::vector<std::uint8_t> objects{0, 0, 0, 1, 1};
  const DatasetStatistics got = gather_statistics(parallel::Comm::self(), block, objects);

  StatisticsInput in;
  in.scene_split = {1, 0};  // the skipped scene has no /scenes row
  in.object_split = objects;
  in.grasps = {{1, 1}, {1, 0}, {0, 0}};
  SampleRecord a;
  a.split = 1;
  a.scene_row = 0;
  a.object = 4;
  a.frames = 50;
  a.fps = 25;
  a.quality = quality_values(block[0].sequences[0]);
  SampleRecord b = a;
  b.object = -1;
  b.frames = 0;
  b.drop = static_cast<std::int8_t>(SequenceDrop::velocity_jump);
  SampleRecord c;
  c.split = 0;
  c.scene_row = 1;
  c.object = 2;
  c.frames = 40;
  c.fps = 30;
  c.quality = quality_values(block[2].sequences[0]);
  in.samples = {a, b, c};
  EXPECT_EQ(serialize(got), serialize(compute_statistics(in)));
  EXPECT_EQ(got.rows[1].samples, 1);
  EXPECT_EQ(got.rows[1].drops[static_cast<int>(SequenceDrop::velocity_jump)], 1);
  EXPECT_DOUBLE_EQ(got.rows[1].mean_seconds, 2.0);
  EXPECT_DOUBLE_EQ(got.rows[3].quality_mean[0], 0.003);  // scene_depth over both kept samples
  EXPECT_EQ(got.rows[3].scenes_with_samples, 2);
}

TEST(GatherStatistics, SameForAnyRankCount) {
  const auto comm = parallel::Comm::world();
  // 11 scenes, scene 4 skipped, with sums whose value depends on their order.
  std::vector<SceneResult> all(11);
  const double values[] = {1e16, 1.0, -1e16, 0.1, 3.0, 1e-3, 7.5};
  for (std::size_t i = 0; i < all.size(); ++i) {
    SceneResult& r = all[i];
    r.index = static_cast<std::int64_t>(i);
    r.split = static_cast<std::uint8_t>((i * 5) % 3);
    r.skipped = i == 4;
    if (r.skipped) continue;
    const std::size_t n = i % 4;
    r.approaches.resize(n);
    r.grasps.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      r.approaches[k].object = static_cast<std::int32_t>((i + k) % 6) - 1;
      r.grasps[k].success = static_cast<std::int8_t>((i + k) % 2);
      SequenceRow q;
      q.approach = static_cast<std::int32_t>(k);
      q.drop = static_cast<std::int8_t>((i + k) % 3);
      q.num_frames = q.drop == 0 ? static_cast<std::int32_t>(20 + i + k) : 0;
      q.fps = 30.0 / static_cast<double>(1 + k);
      q.scene_depth = values[(i + k) % 7];
      q.ik_error = values[(2 * i + k) % 7];
      r.sequences.push_back(q);
    }
  }
  const std::vector<std::uint8_t> objects{0, 1, 2, 0, kNoSplit};
  const auto want = serialize(gather_statistics(parallel::Comm::self(), all, objects));
  const std::size_t lo = block_begin(all.size(), comm.size(), comm.rank());
  const std::size_t hi = block_begin(all.size(), comm.size(), comm.rank() + 1);
  const std::vector<SceneResult> block(all.begin() + static_cast<std::ptrdiff_t>(lo),
                                       all.begin() + static_cast<std::ptrdiff_t>(hi));
  const auto got = serialize(gather_statistics(comm, block, objects));
  ASSERT_ALL_RANKS(comm, got == want) << "statistics differ from the single-process ones";
  EXPECT_GT(deserialize_statistics(got).rows[3].samples, 0);
}

}  // namespace
}  // namespace mogras::dataset
