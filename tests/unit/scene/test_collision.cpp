// Collision fields of a small hand-made scene: floor, a wall, a table top, a ceiling and a few
// mixed-label triangles.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/geometry/rasterize.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/procedural.hpp"

using namespace mogras;
using namespace mogras::scene;

namespace {

constexpr double kH = 0.05;

void add_tri(Scene& s, const Vec3d& a, const Vec3d& b, const Vec3d& c, Label la, Label lb,
             Label lc) {
  const auto n = static_cast<std::uint32_t>(s.mesh.vertices.size());
  for (const Vec3d* p : {&a, &b, &c}) s.mesh.vertices.push_back(p->cast<float>());
  s.labels.insert(s.labels.end(), {la, lb, lc});
  s.mesh.faces.push_back({n, n + 1, n + 2});
}

// Quad a, a + u, a + u + v, a + v with one label.
void add_quad(Scene& s, const Vec3d& a, const Vec3d& u, const Vec3d& v, Label l) {
  add_tri(s, a, a + u, a + u + v, l, l, l);
  add_tri(s, a, a + u + v, a + v, l, l, l);
}

// Room [0, 2] x [0, 2], floor at z = 0.013, ceiling at 2.5, a wall at x = 0.03, a table top at
// z = 0.71 over [0.52, 1.31] x [0.61, 1.19], and two mixed-label triangles at z = 1.6.
Scene room() {
  Scene s;
  s.id = "hand_made";
  add_quad(s, {0, 0, 0.013}, {2, 0, 0}, {0, 2, 0}, nyu40::floor);
  add_quad(s, {0, 0, 2.5}, {0, 2, 0}, {2, 0, 0}, nyu40::ceiling);
  add_quad(s, {0.03, 0, 0.013}, {0, 2, 0}, {0, 0, 2.4}, nyu40::wall);
  add_quad(s, {0.52, 0.61, 0.71}, {0.79, 0, 0}, {0, 0.58, 0}, nyu40::table);
  // Two of three vertices occupied-class: rasterised; one of three: not.
  add_tri(s, {1.5, 0.2, 1.6}, {1.8, 0.2, 1.6}, {1.5, 0.5, 1.6}, nyu40::lamp, nyu40::lamp,
          nyu40::unlabeled);
  add_tri(s, {1.5, 1.5, 1.6}, {1.8, 1.5, 1.6}, {1.5, 1.8, 1.6}, nyu40::lamp, nyu40::floor,
          nyu40::ceiling);
  return s;
}

CollisionOptions opts(bool fill = true, bool sdf = true) {
  CollisionOptions o;
  o.voxel_size = kH;
  o.column_fill = fill;
  o.signed_distance = sdf;
  return o;
}

bool occ_at(const geometry::VoxelGrid& g, double x, double y, double z) {
  return g.occupied(Vec3f(float(x), float(y), float(z)));
}

}  // namespace

TEST(CollisionFields, FaceRuleIsTwoOfThreeVertices) {
  const Scene s = room();
  const std::size_t nf = s.mesh.faces.size();
  EXPECT_FALSE(is_collision_face(s, 0));       // floor
  EXPECT_FALSE(is_collision_face(s, 2));       // ceiling
  EXPECT_TRUE(is_collision_face(s, 4));        // wall
  EXPECT_TRUE(is_collision_face(s, 6));        // table
  EXPECT_TRUE(is_collision_face(s, nf - 2));   // lamp, lamp, unlabeled
  EXPECT_FALSE(is_collision_face(s, nf - 1));  // lamp, floor, ceiling
}

TEST(CollisionFields, UnlabelledPartsAboveTheFloorAreObstacles) {
  // Three faces, all vertices unlabelled: a table top at 0.7 m, a chair-leg side standing on
  // the floor, a floor patch at z = 0.01; one face with two unlabelled and one floor vertex at
  // 0.4 m (a mislabelled table edge), one with a single unlabelled vertex; and an unlabelled
  // ceiling patch at 2.5 m, above head height.
  Scene s;
  auto tri = [&](Vec3f a, Vec3f b, Vec3f c, Label la, Label lb, Label lc) {
    const auto k = std::uint32_t(s.mesh.vertices.size());
    s.mesh.vertices.insert(s.mesh.vertices.end(), {a, b, c});
    s.labels.insert(s.labels.end(), {la, lb, lc});
    s.instance.insert(s.instance.end(), {-1, -1, -1});
    s.mesh.faces.push_back({k, k + 1, k + 2});
  };
  const Label u = nyu40::unlabeled, fl = nyu40::floor;
  tri({0, 0, 0.7f}, {1, 0, 0.7f}, {0, 1, 0.7f}, u, u, u);     // table top
  tri({0, 0, 0}, {0.1f, 0, 0}, {0, 0, 0.04f}, u, u, u);       // side at floor level
  tri({0, 0, 0.01f}, {1, 0, 0.01f}, {0, 1, 0.01f}, u, u, u);  // floor patch
  tri({0, 0, 0.4f}, {1, 0, 0.4f}, {0, 1, 0.4f}, u, u, fl);    // table edge
  tri({0, 0, 0.4f}, {1, 0, 0.4f}, {0, 1, 0.4f}, u, fl, fl);   // mostly floor-labelled
  tri({0, 0, 2.5f}, {1, 0, 2.5f}, {0, 1, 2.5f}, u, u, u);     // ceiling patch
  ASSERT_EQ(s.mesh.faces.size(), 6u);
  CollisionOptions o;
  EXPECT_TRUE(is_collision_face(s, 0, o));
  EXPECT_TRUE(is_collision_face(s, 1, o));
  EXPECT_FALSE(is_collision_face(s, 2, o));
  EXPECT_TRUE(is_collision_face(s, 3, o));
  EXPECT_FALSE(is_collision_face(s, 4, o));
  EXPECT_FALSE(is_collision_face(s, 5, o));  // above unlabelled_max_height
  o.unlabelled_max_height = 3.0;
  EXPECT_TRUE(is_collision_face(s, 5, o));
  o.unlabelled_floor_band = 0.005;  // the patch is now above the band
  EXPECT_TRUE(is_collision_face(s, 2, o));
  o.unlabelled_obstacles = false;  // labels only, as before
  for (std::size_t f = 0; f < 6; ++f) EXPECT_FALSE(is_collision_face(s, f, o)) << f;
  // In the grid: the table top is occupied (and the column below it), the floor patch is
  // not, and no column under the ceiling patch is filled beside the table.
  const CollisionFields cf = build_collision_fields(s, CollisionOptions{});
  EXPECT_TRUE(occ_at(cf.occupancy, 0.2, 0.2, 0.7));
  EXPECT_FALSE(occ_at(cf.occupancy, 0.8, 0.1, 0.01));
  EXPECT_FALSE(occ_at(cf.occupancy, 0.8, 0.1, 1.5));
}

TEST(CollisionFields, GridCoversSceneWithPadding) {
  const Scene s = room();
  const CollisionFields f = build_collision_fields(s, opts());
  const Box3d b = f.occupancy.bounds();
  EXPECT_DOUBLE_EQ(f.floor_z, double(0.013f));
  EXPECT_NEAR(b.lo.z(), double(0.013f) - 0.1, 1e-12);
  EXPECT_NEAR(b.lo.x(), -0.1, 1e-7);
  EXPECT_NEAR(b.lo.y(), -0.1, 1e-7);
  EXPECT_GE(b.hi.x(), 2.1 - 1e-7);
  EXPECT_GE(b.hi.z(), 2.6 - 1e-7);
  EXPECT_LT(b.hi.z(), 2.6 + kH);
  EXPECT_DOUBLE_EQ(f.occupancy.voxel_size(), kH);
  EXPECT_EQ(f.occupied_faces, 2u + 2u + 1u);  // wall, table, one mixed triangle
  EXPECT_EQ(f.occupied_voxels, f.occupancy.count_occupied_voxels());
  EXPECT_DOUBLE_EQ(f.occupied_fraction,
                   double(f.occupied_voxels) / double(f.occupancy.num_voxels()));
  EXPECT_GE(f.build_seconds, f.rasterize_seconds);
}

TEST(CollisionFields, TableTopShadowsFloorAfterColumnFill) {
  const Scene s = room();
  const CollisionFields filled = build_collision_fields(s, opts(true, false));
  const CollisionFields surface = build_collision_fields(s, opts(false, false));
  const auto& g = filled.occupancy;
  const auto& g0 = surface.occupancy;
  EXPECT_TRUE(filled.sdf.empty());
  // The table top itself in both.
  EXPECT_TRUE(occ_at(g0, 0.9, 0.9, 0.71));
  EXPECT_TRUE(occ_at(g, 0.9, 0.9, 0.71));
  // Under it: free without column fill, occupied with it, down to the bottom of the grid.
  for (double z : {0.6, 0.3, 0.05, 0.0}) {
    EXPECT_FALSE(occ_at(g0, 0.9, 0.9, z)) << z;
    EXPECT_TRUE(occ_at(g, 0.9, 0.9, z)) << z;
  }
  // Open floor next to the table, and the space above it: free in both (floor and ceiling
  // faces are not obstacles).
  for (double z : {-0.05, 0.0, 0.013, 0.03, 1.0, 2.5}) {
    EXPECT_FALSE(occ_at(g, 1.6, 1.0, z)) << z;
    EXPECT_FALSE(occ_at(g0, 1.6, 1.0, z)) << z;
  }
  // Above the table top: free.
  EXPECT_FALSE(occ_at(g, 0.9, 0.9, 0.8));
  // Wall: occupied; the majority-lamp triangle too, with its column below it.
  EXPECT_TRUE(occ_at(g0, 0.03, 1.0, 1.2));
  EXPECT_TRUE(occ_at(g0, 1.6, 0.3, 1.6));
  EXPECT_TRUE(occ_at(g, 1.6, 0.3, 0.5));
  EXPECT_FALSE(occ_at(g, 1.6, 1.6, 1.6));  // the minority-lamp triangle is not rasterised
  EXPECT_GT(filled.occupied_voxels, surface.occupied_voxels);
  EXPECT_EQ(filled.surface_voxels, surface.occupied_voxels);
}

TEST(CollisionFields, OccupancyEqualsReferenceRasterisation) {
  const Scene s = room();
  const CollisionFields f = build_collision_fields(s, opts(true, false));
  geometry::VoxelGrid ref(f.occupancy.origin(), kH, f.occupancy.dims());
  std::vector<Face> faces;
  for (std::size_t q = 0; q < s.mesh.faces.size(); ++q)
    if (is_collision_face(s, q)) faces.push_back(s.mesh.faces[q]);
  geometry::rasterize_triangles_ref(s.mesh.vertices, faces, ref);
  geometry::fill_columns_below(ref);
  EXPECT_TRUE(std::equal(ref.data().begin(), ref.data().end(), f.occupancy.data().begin()));
}

TEST(CollisionFields, SignedDistanceAroundTheTable) {
  const Scene s = room();
  const CollisionFields f = build_collision_fields(s, opts());
  ASSERT_FALSE(f.sdf.empty());
  EXPECT_EQ(f.sdf.dims(), f.occupancy.dims());
  // 0.3 m above the middle of the table top (well inside the table's footprint).
  EXPECT_NEAR(f.sdf.value(Vec3d(0.9, 0.9, 1.01)), 0.3, kH);
  // Under the table top the body is inside the filled column: negative.
  EXPECT_LT(f.sdf.value(Vec3d(0.9, 0.9, 0.4)), -0.1);
  // Over open floor, 0.4 m from the wall plane and 0.5 m from the table's edge.
  EXPECT_NEAR(f.sdf.value(Vec3d(0.43, 1.8, 0.3)), 0.4, kH);
}

TEST(CollisionFields, RejectsBadInput) {
  Scene s = room();
  s.labels.pop_back();
  EXPECT_THROW(build_collision_fields(s, opts()), InputError);
  s = room();
  s.mesh.faces.push_back({0, 1, 999});
  EXPECT_THROW(build_collision_fields(s, opts()), InputError);
  s = room();
  CollisionOptions o = opts();
  o.voxel_size = 0;
  EXPECT_THROW(build_collision_fields(s, o), ConfigError);
  o = opts();
  o.padding = -1;
  EXPECT_THROW(build_collision_fields(s, o), ConfigError);
  o = opts();
  o.max_voxels = 1000;
  EXPECT_THROW(build_collision_fields(s, o), ConfigError);
  Scene empty;
  EXPECT_THROW(build_collision_fields(empty, opts()), InputError);
}

TEST(CollisionFields, ProceduralRoomInvariantsAndThreadIndependence) {
  const Scene s = build_scene(make_room_spec(ProceduralOptions{}, 7, 0));
  CollisionOptions o;
  o.voxel_size = 0.05;
  omp_set_num_threads(1);
  const CollisionFields one = build_collision_fields(s, o);
  omp_set_num_threads(2);
  const CollisionFields two = build_collision_fields(s, o);
  omp_set_num_threads(omp_get_num_procs());
  ASSERT_TRUE(std::equal(one.occupancy.data().begin(), one.occupancy.data().end(),
                         two.occupancy.data().begin()));
  ASSERT_TRUE(
      std::equal(one.sdf.values().begin(), one.sdf.values().end(), two.sdf.values().begin()));
  const auto& g = one.occupancy;
  EXPECT_GT(one.occupied_faces, 1000u);
  EXPECT_GT(one.occupied_fraction, 0.005);
  EXPECT_LT(one.occupied_fraction, 0.6);
  // Every vertex of a rasterised face is in an occupied voxel (same double-precision mapping
  // as the rasteriser: the vertex lies in the closed voxel floor(u)).
  std::size_t checked = 0;
  for (std::size_t f = 0; f < s.mesh.faces.size(); ++f) {
    if (!is_collision_face(s, f)) continue;
    for (auto v : s.mesh.faces[f]) {
      const Vec3d u = g.to_voxel_coords(s.mesh.vertices[v].cast<double>());
      const int i = int(std::floor(u.x())), j = int(std::floor(u.y())), k = int(std::floor(u.z()));
      if (!g.in_grid(i, j, k)) continue;  // below the grid bottom (clipped)
      ASSERT_TRUE(g.occupied(i, j, k)) << "face " << f << " vertex " << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 3000u);
  // Column fill and SDF sign at every voxel.
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        if (k > 0 && g.occupied(i, j, k)) {
          ASSERT_TRUE(g.occupied(i, j, k - 1));
        }
        ASSERT_EQ(one.sdf.at(i, j, k) < 0, g.occupied(i, j, k));
      }
}

TEST(CollisionFields, ValidatorChecksTheOptionsOnly) {
  CollisionOptions o;
  EXPECT_NO_THROW(validate(o));
  o.padding = 0;
  EXPECT_NO_THROW(validate(o));
  o.max_voxels = 1;  // depends on the scene: checked by build_collision_fields, not here
  EXPECT_NO_THROW(validate(o));
  o = {};
  o.voxel_size = 0;
  EXPECT_THROW(validate(o), ConfigError);
  o = {};
  o.voxel_size = std::numeric_limits<double>::infinity();
  EXPECT_THROW(validate(o), ConfigError);
  o = {};
  o.padding = -1e-9;
  try {
    validate(o);
    ADD_FAILURE() << "negative padding accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("collision fields option padding = "), std::string::npos)
        << e.what();
  }
}
