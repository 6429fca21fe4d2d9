// The configuration's defaults are the stages' defaults: a stage used on its own (tests,
// subcommands) and the pipeline behave alike unless the configuration says otherwise.
#include <gtest/gtest.h>

#include "mogras/config/load.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/object/procedural_objects.hpp"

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
  EXPECT_EQ(f.robust_loss, scene::RobustLoss::huber);
}

TEST(StageOptions, AlignmentConstraintDefaultsAgree) {
  // Constraints agree with the stage's defaults; the counts (max_alignments,
  // max_per_receptacle) are the pipeline's own choice (docs/configuration.md).
  const config::RunConfig cfg;
  const auto a = dataset::alignment_options(cfg);
  const motion::AlignmentOptions d;
  EXPECT_DOUBLE_EQ(a.min_reach, d.min_reach);
  EXPECT_DOUBLE_EQ(a.max_reach, d.max_reach);
  EXPECT_NEAR(a.max_facing_error, d.max_facing_error, 1e-15);
  EXPECT_DOUBLE_EQ(a.max_penetration, d.max_penetration);
  EXPECT_DOUBLE_EQ(a.max_inside_fraction, d.max_inside_fraction);
  EXPECT_DOUBLE_EQ(a.max_sole_deviation, d.max_sole_deviation);
  EXPECT_DOUBLE_EQ(a.path_clearance, d.path_clearance);
  EXPECT_DOUBLE_EQ(a.grid_spacing, d.grid_spacing);
  EXPECT_NEAR(a.heading_step, d.heading_step, 1e-15);
  EXPECT_DOUBLE_EQ(a.min_separation, d.min_separation);
  EXPECT_EQ(a.seed, static_cast<std::uint64_t>(cfg.run.seed));
}

TEST(StageOptions, ClipObjectPlacementDefaultsAgree) {
  const config::RunConfig cfg;
  const auto c = dataset::clip_library_options(cfg);
  const motion::ClipLibraryOptions cd;
  EXPECT_EQ(c.procedural_count, cd.procedural_count);
  EXPECT_DOUBLE_EQ(c.min_duration, cd.min_duration);
  EXPECT_DOUBLE_EQ(c.max_duration, cd.max_duration);
  EXPECT_EQ(c.bvh.preset, cd.bvh.preset);
  EXPECT_EQ(c.bvh.up_axis, cd.bvh.up_axis);
  EXPECT_DOUBLE_EQ(c.bvh.unit_scale, cd.bvh.unit_scale);
  const auto o = dataset::object_library_options(cfg);
  const object::LibraryOptions od;
  EXPECT_DOUBLE_EQ(o.max_size, od.max_size);
  EXPECT_EQ(o.size_policy, od.size_policy);
  EXPECT_DOUBLE_EQ(o.object.sdf_voxel_size, od.object.sdf_voxel_size);
  const auto p = dataset::placement_options(cfg);
  const object::PlacementOptions pd;
  EXPECT_DOUBLE_EQ(p.reach_radius, pd.reach_radius);
  EXPECT_DOUBLE_EQ(p.edge_margin, pd.edge_margin);
  EXPECT_EQ(p.max_candidates, pd.max_candidates);
}

TEST(StageOptions, ObjectEntriesExpandAll) {
  auto cfg = config::parse_config("[objects]\nbuiltin = [\"mug\"]\nfiles = [\"a.ply\"]\n", "t");
  EXPECT_EQ(dataset::object_entries(cfg), (std::vector<std::string>{"builtin:mug", "a.ply"}));
  cfg = config::parse_config("", "t");
  const auto all = dataset::object_entries(cfg);
  EXPECT_EQ(all.size(), object::builtin_object_names().size());
  EXPECT_EQ(all.front(), "builtin:" + object::builtin_object_names().front());
  cfg = config::parse_config("[objects]\noversize = \"rescale\"\n", "t");
  EXPECT_EQ(dataset::object_library_options(cfg).size_policy, object::SizePolicy::rescale);
}

TEST(StageOptions, GraspLimitsAndStarts) {
  const config::RunConfig cfg;
  const auto g = dataset::synthesis_options(cfg);
  const grasp::SynthesisOptions d;
  EXPECT_DOUBLE_EQ(g.limits.max_scene_penetration, d.limits.max_scene_penetration);
  EXPECT_DOUBLE_EQ(g.limits.max_floor_penetration, d.limits.max_floor_penetration);
  EXPECT_DOUBLE_EQ(g.limits.max_feet_height, d.limits.max_feet_height);
  EXPECT_EQ(g.limits.min_fingertips, d.limits.min_fingertips);
  EXPECT_DOUBLE_EQ(g.limits.max_hand_depth, d.limits.max_hand_depth);
  EXPECT_EQ(g.solve.lm.max_iterations, d.solve.lm.max_iterations);
  EXPECT_EQ(g.lean, d.lean);
  EXPECT_EQ(g.crouch, d.crouch);
  EXPECT_EQ(g.top_down, d.top_down);
  ASSERT_EQ(g.approach_offsets.size(), d.approach_offsets.size());
  for (std::size_t i = 0; i < g.approach_offsets.size(); ++i)
    EXPECT_NEAR(g.approach_offsets[i], d.approach_offsets[i], 1e-15);
  EXPECT_EQ(g.solver.backend, grasp::SolverBackend::lm);
  const auto c = config::parse_config("[grasp]\nsolver = \"tao\"\napproach_spread = 0.0\n", "t");
  const auto t = dataset::synthesis_options(c);
  EXPECT_EQ(t.solver.backend, grasp::SolverBackend::tao);
  EXPECT_EQ(t.approach_offsets, (std::vector<double>{0.0}));
}

TEST(StageOptions, ApproachOptionsCarryTheChainRules) {
  // Defaults agree with the struct's, and each run-level key reaches its field.
  const auto d = dataset::approach_options(config::RunConfig{});
  const dataset::ApproachOptions od;
  EXPECT_EQ(d.max_receptacles, od.max_receptacles);
  EXPECT_DOUBLE_EQ(d.max_receptacle_height, od.max_receptacle_height);
  EXPECT_EQ(d.clips_per_receptacle, od.clips_per_receptacle);
  EXPECT_EQ(d.max_per_receptacle, od.max_per_receptacle);
  EXPECT_EQ(d.grasp, od.grasp);
  const auto cfg = config::parse_config(
      "", "t",
      {"run.seed=77", "alignment.max_receptacles=9", "alignment.max_receptacle_height=1.1",
       "clips.per_receptacle=5", "alignment.max_per_receptacle=7", "grasp.enabled=false",
       "alignment.min_reach=0.45", "placement.reach_radius=0.66", "grasp.max_iterations=13"});
  const auto o = dataset::approach_options(cfg);
  EXPECT_EQ(o.seed, 77u);
  EXPECT_EQ(o.max_receptacles, 9);
  EXPECT_DOUBLE_EQ(o.max_receptacle_height, 1.1);
  EXPECT_EQ(o.clips_per_receptacle, 5);
  EXPECT_EQ(o.max_per_receptacle, 7);
  EXPECT_FALSE(o.grasp);
  EXPECT_DOUBLE_EQ(o.alignment.min_reach, 0.45);
  EXPECT_EQ(o.alignment.seed, 77u);
  EXPECT_DOUBLE_EQ(o.placement.reach_radius, 0.66);
  EXPECT_EQ(o.synthesis.solver.max_iterations, 13);
}
