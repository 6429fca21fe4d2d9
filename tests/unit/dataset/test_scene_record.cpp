#include <gtest/gtest.h>

#include <cmath>

#include "mogras/core/error.hpp"
#include "mogras/dataset/scene_record.hpp"

using namespace mogras;

namespace {
scene::Scene tiny_scene() {
  scene::Scene s;
  s.id = "tiny";
  // Four floor vertices at z = -0.01, 0.01, 0.03, -0.03 and two table vertices.
  const float zs[4] = {-0.01f, 0.01f, 0.03f, -0.03f};
  for (int i = 0; i < 4; ++i) {
    s.mesh.vertices.emplace_back(static_cast<float>(i), 0.0f, zs[i]);
    s.labels.push_back(i == 3 ? scene::nyu40::floor_mat : scene::nyu40::floor);
  }
  s.mesh.vertices.emplace_back(0.0f, 1.0f, 0.75f);
  s.mesh.vertices.emplace_back(1.0f, 1.0f, 0.75f);
  s.labels.push_back(scene::nyu40::table);
  s.labels.push_back(scene::nyu40::table);
  s.mesh.faces = {{0, 1, 4}, {1, 5, 4}};
  return s;
}
}  // namespace

TEST(SceneSummary, FloorStatisticsAndHistogram) {
  const auto sum = dataset::summarize_scene(tiny_scene());
  EXPECT_EQ(sum.num_vertices, 6);
  EXPECT_EQ(sum.num_faces, 2);
  EXPECT_EQ(sum.label_histogram[2], 3);
  EXPECT_EQ(sum.label_histogram[20], 1);
  EXPECT_EQ(sum.label_histogram[7], 2);
  EXPECT_EQ(sum.floor_vertices, 4);
  EXPECT_NEAR(sum.floor_z_mean, 0.0, 1e-8);
  EXPECT_NEAR(sum.floor_z_std, std::sqrt((1e-4 + 1e-4 + 9e-4 + 9e-4) / 4), 1e-7);
  EXPECT_NEAR(sum.floor_abs_z_mean, 0.02, 1e-8);
  EXPECT_NEAR(sum.floor_z_min, -0.03, 1e-7);
  EXPECT_NEAR(sum.floor_z_max, 0.03, 1e-7);
  EXPECT_NEAR(sum.bbox_max[2], 0.75, 1e-7);
  EXPECT_NEAR(sum.bbox_min[2], -0.03, 1e-7);
}

TEST(SceneSummary, NoFloorGivesZeroCount) {
  auto s = tiny_scene();
  for (auto& l : s.labels) l = scene::nyu40::wall;
  const auto sum = dataset::summarize_scene(s);
  EXPECT_EQ(sum.floor_vertices, 0);
  EXPECT_EQ(sum.label_histogram[1], 6);
}

TEST(SceneResult, SerializationRoundTrip) {
  std::vector<std::uint8_t> bytes;
  dataset::SceneResult a;
  a.index = 3;
  a.id = "scene0003_00";
  a.source = "/data/scene0003_00";
  a.split = 2;
  a.summary = dataset::summarize_scene(tiny_scene());
  a.collision.dims = {4, 5, 6};
  a.receptacles.push_back({2, 7, 0.75, 1.2, {1, 2, 3}, {0, 0, 0}, {2, 2, 1}});
  a.alignment.candidates = 1234;
  a.alignment.rejected_full = 17;
  dataset::ApproachRow ap;
  ap.receptacle = 0;
  ap.clip = 5;
  ap.object = 2;
  ap.yaw = 1.25;
  ap.translation = {1, 2, 0.01};
  ap.first_frame = 0;
  ap.num_frames = 2;
  a.approaches.push_back(ap);
  a.approach_frames.resize(2);
  a.approach_frames[1].body_pose[62] = 0.5;
  a.approach_frames[1].transl = {3, 4, 5};
  dataset::AugmentationRow au;
  au.grasp = 4;
  au.in_band = 321;
  au.num_points = 1;
  a.augmentations.push_back(au);
  dataset::AugmentationPoint pt;
  pt.position = {1.5, -2, 0.9};
  pt.failed_limits = 8;
  a.augmentation_points.push_back(pt);
  a.times.augmentation = 0.25;
  dataset::SceneResult b;
  b.index = 9;
  b.id = "broken";
  b.skipped = true;
  b.skip_stage = "load";
  b.skip_reason = "x.ply: vertex 12: coordinate is not finite";
  dataset::serialize(a, bytes);
  dataset::serialize(b, bytes);
  const auto back = dataset::deserialize_results(bytes);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].id, a.id);
  EXPECT_EQ(back[0].source, a.source);
  EXPECT_EQ(back[0].summary.label_histogram, a.summary.label_histogram);
  EXPECT_EQ(back[0].collision.dims, a.collision.dims);
  ASSERT_EQ(back[0].receptacles.size(), 1u);
  EXPECT_DOUBLE_EQ(back[0].receptacles[0].area, 1.2);
  EXPECT_EQ(back[0].alignment.candidates, 1234);
  EXPECT_EQ(back[0].alignment.rejected_full, 17);
  ASSERT_EQ(back[0].approaches.size(), 1u);
  EXPECT_EQ(back[0].approaches[0].clip, 5);
  EXPECT_EQ(back[0].approaches[0].object, 2);
  EXPECT_DOUBLE_EQ(back[0].approaches[0].yaw, 1.25);
  EXPECT_EQ(back[0].approaches[0].translation, ap.translation);
  ASSERT_EQ(back[0].approach_frames.size(), 2u);
  EXPECT_DOUBLE_EQ(back[0].approach_frames[1].body_pose[62], 0.5);
  EXPECT_EQ(back[0].approach_frames[1].transl, a.approach_frames[1].transl);
  ASSERT_EQ(back[0].augmentations.size(), 1u);
  EXPECT_EQ(back[0].augmentations[0].grasp, 4);
  EXPECT_EQ(back[0].augmentations[0].in_band, 321);
  ASSERT_EQ(back[0].augmentation_points.size(), 1u);
  EXPECT_EQ(back[0].augmentation_points[0].position, pt.position);
  EXPECT_EQ(back[0].augmentation_points[0].failed_limits, 8);
  EXPECT_EQ(back[0].times.augmentation, 0.25);
  EXPECT_TRUE(back[1].augmentations.empty());
  EXPECT_TRUE(back[1].approaches.empty());
  EXPECT_TRUE(back[1].skipped);
  EXPECT_EQ(back[1].skip_reason, b.skip_reason);
  EXPECT_EQ(back[1].index, 9);
  EXPECT_EQ(back[0].split, 2);
  EXPECT_EQ(back[1].split, 0);
  // Truncated input is an error, not garbage.
  bytes.pop_back();
  EXPECT_THROW(dataset::deserialize_results(bytes), mogras::Error);
}
