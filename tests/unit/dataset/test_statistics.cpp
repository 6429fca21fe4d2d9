// Dataset statistics per split: known answers on constructed rows (counts, drops, distinct
// objects and scenes, means and maxima with non-finite values skipped, out-of-range splits in
// "all" only) and the serialisation round trip. gather_statistics: tests/mpi/test_statistics.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mogras/core/error.hpp"
#include "mogras/dataset/statistics.hpp"

namespace mogras::dataset {
namespace {

SampleRecord sample(std::uint8_t split, std::int64_t scene, std::int64_t object, SequenceDrop drop,
                    std::int64_t frames, double fps, double value) {
  SampleRecord s;
  s.split = split;
  s.scene_row = scene;
  s.object = object;
  s.drop = static_cast<std::int8_t>(drop);
  s.frames = frames;
  s.fps = fps;
  s.quality.fill(value);
  return s;
}

StatisticsInput example() {
  StatisticsInput in;
  in.scene_split = {0, 0, 2, 1};
  in.object_split = {0, 0, 1, 2, kNoSplit};
  in.grasps = {{0, 1}, {0, 0}, {0, 1}, {2, 1}, {1, 0}};
  in.samples = {
      sample(0, 0, 0, SequenceDrop::kept, 60, 30, 1.0),
      sample(0, 0, 1, SequenceDrop::kept, 90, 30, 3.0),
      sample(0, 1, 0, SequenceDrop::kept, 30, 15, 2.0),
      sample(0, 1, 1, SequenceDrop::scene_penetration, 0, 30, 100.0),  // dropped: not in quality
      sample(2, 2, 3, SequenceDrop::grasp_limits, 0, 30, 5.0),
      sample(2, 2, 3, SequenceDrop::kept, 45, 30, 4.0),
  };
  return in;
}

TEST(Statistics, KnownCountsPerSplit) {
  const DatasetStatistics s = compute_statistics(example());
  const SplitStatistics &train = s.rows[0], &val = s.rows[1], &test = s.rows[2], &all = s.rows[3];
  EXPECT_EQ(train.name, "train");
  EXPECT_EQ(all.name, "all");
  EXPECT_EQ(train.scenes, 2);
  EXPECT_EQ(val.scenes, 1);
  EXPECT_EQ(test.scenes, 1);
  EXPECT_EQ(all.scenes, 4);
  EXPECT_EQ(train.objects, 2);
  EXPECT_EQ(val.objects, 1);
  EXPECT_EQ(all.objects, 5);  // the object of no split counts in "all" only
  EXPECT_EQ(train.attempted, 4);
  EXPECT_EQ(train.samples, 3);
  EXPECT_EQ(train.frames, 180);
  EXPECT_EQ(train.objects_used, 2);
  EXPECT_EQ(train.scenes_with_samples, 2);
  EXPECT_EQ(val.samples, 0);
  EXPECT_EQ(val.scenes_with_samples, 0);
  EXPECT_EQ(test.attempted, 2);
  EXPECT_EQ(test.samples, 1);
  EXPECT_EQ(all.samples, 4);
  EXPECT_EQ(all.frames, 225);
  EXPECT_EQ(all.objects_used, 3);
  EXPECT_EQ(all.scenes_with_samples, 3);
  EXPECT_EQ(train.drops[static_cast<int>(SequenceDrop::kept)], 3);
  EXPECT_EQ(train.drops[static_cast<int>(SequenceDrop::scene_penetration)], 1);
  EXPECT_EQ(test.drops[static_cast<int>(SequenceDrop::grasp_limits)], 1);
  EXPECT_EQ(all.drops[static_cast<int>(SequenceDrop::grasp_limits)], 1);
  EXPECT_EQ(train.grasps, 3);
  EXPECT_EQ(train.grasp_successes, 2);
  EXPECT_EQ(val.grasps, 1);
  EXPECT_EQ(val.grasp_successes, 0);
  EXPECT_EQ(all.grasp_successes, 3);
  EXPECT_DOUBLE_EQ(train.mean_frames, 60.0);
  EXPECT_DOUBLE_EQ(train.mean_seconds, (2.0 + 3.0 + 2.0) / 3.0);
  EXPECT_DOUBLE_EQ(all.mean_seconds, (2.0 + 3.0 + 2.0 + 1.5) / 4.0);
  EXPECT_EQ(val.mean_frames, 0.0);
  for (int f = 0; f < kNumQualityFigures; ++f) {
    EXPECT_DOUBLE_EQ(train.quality_mean[f], 2.0);  // 1, 3, 2; the dropped 100 is not counted
    EXPECT_DOUBLE_EQ(train.quality_max[f], 3.0);
    EXPECT_EQ(train.quality_count[f], 3);
    EXPECT_DOUBLE_EQ(all.quality_max[f], 4.0);
    EXPECT_DOUBLE_EQ(all.quality_mean[f], 2.5);
    EXPECT_EQ(val.quality_count[f], 0);
  }
}

TEST(Statistics, NonFiniteValuesAndOutOfRangeSplits) {
  StatisticsInput in;
  in.scene_split = {0, 7};
  SampleRecord a = sample(0, 0, 0, SequenceDrop::kept, 10, 30, -2.0);
  SampleRecord b = sample(0, 0, 0, SequenceDrop::kept, 10, 30, 0.0);
  b.quality[0] = std::numeric_limits<double>::quiet_NaN();
  b.quality[1] = std::numeric_limits<double>::infinity();
  SampleRecord c = sample(7, 1, 0, SequenceDrop::kept, 20, 0, 9.0);  // fps 0: no seconds
  in.samples = {a, b, c};
  const DatasetStatistics s = compute_statistics(in);
  EXPECT_EQ(s.rows[0].quality_count[0], 1);
  EXPECT_DOUBLE_EQ(s.rows[0].quality_mean[0], -2.0);
  EXPECT_DOUBLE_EQ(s.rows[0].quality_max[0], -2.0);  // a negative maximum is kept, not 0
  EXPECT_EQ(s.rows[0].quality_count[2], 2);
  EXPECT_DOUBLE_EQ(s.rows[0].quality_mean[2], -1.0);
  EXPECT_EQ(s.rows[0].scenes + s.rows[1].scenes + s.rows[2].scenes, 1);
  EXPECT_EQ(s.rows[3].scenes, 2);
  EXPECT_EQ(s.rows[3].samples, 3);
  EXPECT_EQ(s.rows[3].frames, 40);
  EXPECT_DOUBLE_EQ(s.rows[3].mean_seconds, (1.0 / 3 + 1.0 / 3) / 3);
  EXPECT_DOUBLE_EQ(s.rows[3].quality_max[3], 9.0);
}

TEST(Statistics, SerialisationRoundTrip) {
  const DatasetStatistics s = compute_statistics(example());
  const DatasetStatistics t = deserialize_statistics(serialize(s));
  EXPECT_EQ(serialize(t), serialize(s));
  EXPECT_EQ(t.rows[0].name, "train");
  EXPECT_EQ(t.rows[2].frames, s.rows[2].frames);
  EXPECT_EQ(t.rows[3].quality_mean, s.rows[3].quality_mean);
  auto bytes = serialize(s);
  bytes.pop_back();
  EXPECT_THROW(deserialize_statistics(bytes), Error);
}

TEST(Statistics, FiguresAreSequenceColumnsInOrder) {
  SequenceRow q;
  q.scene_depth = 1;
  q.ik_error = 11;
  q.walk_skating = 7;
  const auto v = quality_values(q);
  EXPECT_EQ(std::string(quality_figures()[0].column), "scene_depth");
  EXPECT_EQ(v[0], 1.0);
  EXPECT_EQ(std::string(quality_figures()[6].column), "walk_skating");
  EXPECT_EQ(v[6], 7.0);
  EXPECT_EQ(std::string(quality_figures()[10].column), "ik_error");
  EXPECT_EQ(v[10], 11.0);
}

TEST(Statistics, TableNamesEveryRowAndOnlyOccurringReasons) {
  const std::string t = format_statistics(compute_statistics(example()));
  for (const char* w : {"train", "val", "test", "all", "scene_penetration", "grasp_limits",
                        "ik_error", "mean frames"})
    EXPECT_NE(t.find(w), std::string::npos) << w;
  EXPECT_EQ(t.find("foot_skating"), std::string::npos);
}

}  // namespace
}  // namespace mogras::dataset
