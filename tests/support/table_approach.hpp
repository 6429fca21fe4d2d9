#pragma once
// A constructed approach for the dataset stages' tests: a scene with one receptacle, the
// built-in body, a 2 s procedural walk aligned to the receptacle by the real alignment search
// (the first valid candidate), a can placed on it with its exact distances, and a grasp
// synthesised from the walk's end with the default options, chained as the approach stage
// chains them (alignment -> placement -> grasp).
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "builtin_body.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/dataset/alignment_stage.hpp"
#include "mogras/dataset/grasp_stage.hpp"
#include "mogras/dataset/placement_stage.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/gait.hpp"
#include "mogras/object/placement.hpp"
#include "mogras/object/procedural_objects.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/receptacles.hpp"

namespace mogras::test {

struct TableApproach {
  scene::Scene scene;  ///< set by the caller
  scene::CollisionFields fields;
  std::vector<scene::Receptacle> receptacles;
  dataset::RunResources res;
  motion::Alignment a;
  dataset::ApproachRow row;
  grasp::GraspResult g;  ///< as synthesised
};

/// Builds the rest of `x` for x.scene (collision fields at 3 cm); the scene must give one
/// receptacle, one alignment, a placed can and a successful grasp (gtest failures say which
/// did not). A few seconds, the body model most of it.
inline void build_table_approach(TableApproach& x) {
  const auto& bb = test_support::builtin_body();
  scene::CollisionOptions co;
  co.voxel_size = 0.03;
  x.fields = scene::build_collision_fields(x.scene, co);
  x.receptacles = scene::extract_receptacles(x.scene, {});
  ASSERT_EQ(x.receptacles.size(), 1u);
  dataset::RunResources& res = x.res;
  res.body = &bb.model;
  res.groups = bb.groups;
  motion::GaitOptions go;
  go.duration = 2.0;  // 2.4 m
  motion::AlignmentOptions ao;
  ao.pool_size = 1;
  ao.max_alignments = 1;
  ao.refine = false;
  res.prepared.push_back(
      motion::prepare_clip(bb.model, bb.groups, motion::make_walk(bb.model, go), 0, ao));
  const motion::AlignmentScene as = motion::prepare_scene(x.scene, x.fields, x.receptacles, ao);
  motion::PairAlignment pa = motion::align_clip(as, 0, res.prepared[0], ao);
  ASSERT_EQ(pa.alignments.size(), 1u);
  x.a = pa.alignments.at(0);
  res.objects.push_back(object::make_builtin_object("can"));
  res.exact.push_back(std::make_unique<const geometry::MeshPredicates>(res.objects[0].mesh, "can"));
  res.grasp_body = grasp::make_grasp_body(bb.model);
  const object::PlacementScene ps(x.scene, &x.fields);
  x.row = dataset::approach_row(x.a, 0);
  dataset::AlignmentCounts c;
  dataset::place_approach_object(ps, x.receptacles[0], 0, 0, x.a.end_pelvis.head<2>(), res.objects,
                                 {}, 7, hash_string(x.scene.id), x.row, c);
  ASSERT_EQ(x.row.object, 0);
  const grasp::SynthesisOptions so;  // the defaults: 6 starts (stand, lean; 3 approaches)
  x.g = dataset::synthesize_approach_grasp(x.a, x.row, x.fields, res, so);
  EXPECT_TRUE(x.g.success);
}

}  // namespace mogras::test
