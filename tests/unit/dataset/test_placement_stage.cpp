// The placement stage of an approach: which objects are tried in which order, the first that
// fits is kept, and an approach without a fitting object is kept with object = -1.
#include <gtest/gtest.h>

#include <memory>

#include "box_scene.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/dataset/placement_stage.hpp"
#include "mogras/object/procedural_objects.hpp"
#include "mogras/scene/collision.hpp"

namespace mogras::dataset {
namespace {

const std::uint64_t kScene = hash_string("table");

TEST(PlacementStage, ObjectsTriedFromTheDrawnOneInLibraryOrder) {
  for (int n : {1, 2, 3, 4, 5, 9}) {
    for (std::uint64_t k : {0u, 1u, 2u}) {
      Rng choose({11, kScene, hash_string("object"), 3, k});
      const int first = static_cast<int>(choose.uniform_int(0, n - 1));
      std::vector<int> expect;
      for (int a = 0; a < std::min(n, kObjectsTried); ++a) expect.push_back((first + a) % n);
      EXPECT_EQ(objects_to_try(11, kScene, 3, k, n), expect) << n << " objects, k " << k;
    }
  }
  EXPECT_EQ(objects_to_try(11, kScene, 3, 0, 1), (std::vector<int>{0}));
  EXPECT_EQ(objects_to_try(11, kScene, 3, 0, 9).size(), 4u);
  EXPECT_TRUE(objects_to_try(11, kScene, 3, 0, 0).empty());
}

TEST(PlacementStage, LaterObjectSlotsDrawTheirOwnOrderWithoutTheEarlierObjects) {
  // Slot s > 0 of the same alignment: its own stream (keyed by the slot), the objects already
  // placed at the alignment left out, still at most kObjectsTried, deterministic.
  for (int n : {2, 5, 9}) {
    for (std::uint64_t k : {0u, 2u}) {
      const auto slot0 = objects_to_try(11, kScene, 3, k, n);
      const std::vector<int> placed{slot0.front()};
      const auto slot1 = objects_to_try(11, kScene, 3, k, n, 1, placed);
      EXPECT_EQ(slot1, objects_to_try(11, kScene, 3, k, n, 1, placed));
      EXPECT_EQ(slot1.size(), static_cast<std::size_t>(std::min(n - 1, kObjectsTried)));
      for (int oi : slot1) {
        EXPECT_NE(oi, placed.front());
        EXPECT_GE(oi, 0);
        EXPECT_LT(oi, n);
      }
      Rng choose({11, kScene, hash_string("object"), 3, k, 1});
      const int first = static_cast<int>(choose.uniform_int(0, n - 1));
      EXPECT_EQ(slot1.front(), first == placed.front() ? (first + 1) % n : first);
    }
  }
  // Every object placed already: nothing left to try.
  EXPECT_TRUE(objects_to_try(11, kScene, 3, 0, 2, 2, std::vector<int>{0, 1}).empty());
}

using test::add_box;

/// A floor slab and a table 1.2 m x 0.3 m, too narrow for a 40 cm box but not for a can or a
/// sphere.
struct NarrowTable {
  scene::Scene scene;
  scene::CollisionFields fields;
  scene::Receptacle table;
  std::unique_ptr<object::PlacementScene> ps;
  NarrowTable() {
    scene.id = "table";
    add_box(scene, Vec3d(-1, -1, -0.05), Vec3d(1, 1, 0), scene::nyu40::floor);
    add_box(scene, Vec3d(-0.6, -0.15, 0.72), Vec3d(0.6, 0.15, 0.75), scene::nyu40::table);
    scene::CollisionOptions co;
    co.voxel_size = 0.04;
    fields = scene::build_collision_fields(scene, co);
    const auto recs = scene::extract_receptacles(scene, {});
    EXPECT_EQ(recs.size(), 1u);
    table = recs.at(0);
    ps = std::make_unique<object::PlacementScene>(scene, &fields);
  }
};

/// Built once: the scene's fields and the objects' SDFs take most of the time.
const NarrowTable& narrow_table() {
  static const NarrowTable t;
  return t;
}

std::vector<object::Object> make_library() {
  object::ShapeParams big;
  big.width = 0.4;
  big.depth = 0.4;
  big.height = 0.05;
  big.resolution = 0.02;  // coarse: built in the test's time
  object::ObjectOptions oo;
  oo.sdf_voxel_size = 0.01;
  oo.exact_band = 0.02;
  std::vector<object::Object> objects;
  objects.push_back(object::make_builtin_object("box", big, oo));  // never fits
  oo.sdf_voxel_size = 0.006;
  oo.exact_band = 0.012;
  object::ShapeParams small;
  small.resolution = 0.005;
  objects.push_back(object::make_builtin_object("can", small, oo));
  objects.push_back(object::make_builtin_object("sphere", small, oo));
  return objects;
}

const std::vector<object::Object>& library() {
  static const std::vector<object::Object> objects = make_library();
  return objects;
}

TEST(PlacementStage, FirstObjectThatFitsIsKept) {
  const NarrowTable& t = narrow_table();
  const auto& objects = library();
  object::PlacementOptions po;
  po.max_candidates = 30;
  // The box (0) never fits, the can (1) and the sphere (2) do: the kept object is the first of
  // the tried ones that is not the box, placed from its attempt's own stream.
  for (std::uint64_t k = 0; k < 6; ++k) {
    SCOPED_TRACE(k);
    const auto order = objects_to_try(5, kScene, 0, k, 3);
    ASSERT_EQ(order.size(), 3u);
    const std::size_t attempt = order[0] == 0 ? 1 : 0;
    ApproachRow row;
    AlignmentCounts c;
    place_approach_object(*t.ps, t.table, 0, k, Vec2d(0, -0.5), objects, po, 5, kScene, row, c);
    EXPECT_EQ(row.object, order[attempt]);
    EXPECT_EQ(c.objects_placed, 1);
    EXPECT_EQ(c.placement_failures, 0);
    EXPECT_NEAR(row.object_position[2], 0.75, 2e-3);  // on the table top
    EXPECT_LT(row.object_gap, 1e-3);
    EXPECT_LT(row.object_penetration, 1e-3);
    Rng place({5, kScene, hash_string("place"), 0, k, attempt});
    const auto p =
        object::place_object(*t.ps, t.table, objects[static_cast<std::size_t>(order[attempt])],
                             Vec2d(0, -0.5), place, po);
    ASSERT_TRUE(p.placed);
    EXPECT_EQ(row.object_position[0], p.translation.x());
    EXPECT_EQ(row.object_position[1], p.translation.y());
    EXPECT_EQ(row.object_yaw, p.yaw);
  }
}

TEST(PlacementStage, ApproachKeptWithoutAnObjectWhenNoneFits) {
  const NarrowTable& t = narrow_table();
  const auto& objects = library();
  ApproachRow row;
  row.object_yaw = 0.5;
  AlignmentCounts c;
  c.placement_failures = 2;
  // The walk ends 5 m away: out of reach for every object.
  place_approach_object(*t.ps, t.table, 0, 0, Vec2d(5, 5), objects, {}, 5, kScene, row, c);
  EXPECT_EQ(row.object, -1);
  EXPECT_EQ(row.object_yaw, 0.5);  // untouched
  EXPECT_EQ(c.objects_placed, 0);
  EXPECT_EQ(c.placement_failures, 3);
  // Only the box: it never fits on the narrow table.
  ApproachRow alone;
  AlignmentCounts c2;
  object::PlacementOptions po;
  po.max_candidates = 30;
  place_approach_object(*t.ps, t.table, 0, 0, Vec2d(0, -0.5), {objects[0]}, po, 5, kScene, alone,
                        c2);
  EXPECT_EQ(alone.object, -1);
  EXPECT_EQ(c2.placement_failures, 1);
}

}  // namespace
}  // namespace mogras::dataset
