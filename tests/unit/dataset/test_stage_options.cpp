// The configuration's defaults are the stages' defaults: a stage used on its own (tests,
// subcommands) and the pipeline behave alike unless the configuration says otherwise.
#include <gtest/gtest.h>

#include "mogras/config/load.hpp"
#include "mogras/dataset/stage_options.hpp"

using namespace mogras;

TEST(StageOptions, FloorDefaultsAgree) {
  const auto a = dataset::floor_options(config::RunConfig{});
  const scene::FloorRefineOptions b;
  EXPECT_DOUBLE_EQ(a.window_size, b.window_size);
  EXPECT_DOUBLE_EQ(a.window_stride, b.window_stride);
  EXPECT_EQ(a.min_floor_vertices, b.min_floor_vertices);
  EXPECT_EQ(a.max_iterations, b.max_iterations);
  EXPECT_DOUBLE_EQ(a.tolerance, b.tolerance);
  EXPECT_EQ(a.robust_loss, b.robust_loss);
  EXPECT_DOUBLE_EQ(a.robust_scale, b.robust_scale);
  EXPECT_DOUBLE_EQ(a.max_tilt, b.max_tilt);
  EXPECT_EQ(a.coarse_alignment, b.coarse_alignment);
  EXPECT_EQ(a.blend, b.blend);
}

TEST(StageOptions, CollisionAndReceptacleDefaultsAgree) {
  const config::RunConfig cfg;
  const auto c = dataset::collision_options(cfg);
  const scene::CollisionOptions cd;
  EXPECT_DOUBLE_EQ(c.voxel_size, cd.voxel_size);
  EXPECT_DOUBLE_EQ(c.padding, cd.padding);
  EXPECT_EQ(c.column_fill, cd.column_fill);
  EXPECT_EQ(c.signed_distance, cd.signed_distance);
  const auto r = dataset::receptacle_options(cfg);
  const scene::ReceptacleOptions rd;
  EXPECT_EQ(r.labels, rd.labels);
  EXPECT_DOUBLE_EQ(r.max_tilt, rd.max_tilt);
  EXPECT_DOUBLE_EQ(r.min_area, rd.min_area);
  EXPECT_DOUBLE_EQ(r.min_height, rd.min_height);
  EXPECT_DOUBLE_EQ(r.max_height, rd.max_height);
}

TEST(StageOptions, ProceduralMapping) {
  const auto c =
      config::parse_config("[procedural]\nfloor_resolution = 0.1\nnoise_sigma = 0.002\n", "t");
  const auto p = dataset::procedural_options(c);
  EXPECT_DOUBLE_EQ(p.floor_spacing, 0.1);
  EXPECT_NEAR(p.noise_sigma.lo, 0.0015, 1e-12);
  EXPECT_NEAR(p.noise_sigma.hi, 0.0025, 1e-12);
  EXPECT_DOUBLE_EQ(dataset::procedural_options(config::RunConfig{}).floor_spacing,
                   scene::ProceduralOptions{}.floor_spacing);
}

TEST(StageOptions, OverridesReachTheStage) {
  const auto c = config::parse_config("", "t", {"floor.window_size=3", "floor.robust_loss=huber"});
  const auto f = dataset::floor_options(c);
  EXPECT_DOUBLE_EQ(f.window_size, 3.0);
  EXPECT_EQ(f.robust_loss, "huber");
}
