// Placement on flat, tilted and cluttered tables: support, clutter, reach, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "expect_error.hpp"
#include "mogras/core/error.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/geometry/ray_caster.hpp"
#include "mogras/object/placement.hpp"
#include "mogras/object/procedural_objects.hpp"
#include "mogras/scene/procedural.hpp"

namespace mogras::object {
namespace {

using scene::Label;

/// Appends an axis-aligned box (outward faces, one label), optionally rotated about x by
/// `tilt` around its centre.
void add_box(scene::Scene& s, const Vec3d& lo, const Vec3d& hi, Label label, double tilt = 0) {
  const auto base = static_cast<std::uint32_t>(s.mesh.vertices.size());
  const Vec3d c = 0.5 * (lo + hi);
  const Mat3d R = Eigen::AngleAxisd(tilt, Vec3d::UnitX()).toRotationMatrix();
  for (int k = 0; k < 8; ++k) {
    const Vec3d p(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    s.mesh.vertices.push_back((c + R * (p - c)).cast<float>());
    s.labels.push_back(label);
  }
  const std::array<std::array<std::uint32_t, 4>, 6> quads = {
      {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
  for (const auto& q : quads) {
    s.mesh.faces.push_back({base + q[0], base + q[1], base + q[2]});
    s.mesh.faces.push_back({base + q[0], base + q[2], base + q[3]});
  }
}

void add_floor(scene::Scene& s) {
  const auto base = static_cast<std::uint32_t>(s.mesh.vertices.size());
  const int n = 8;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      s.mesh.vertices.push_back(Vec3f(-2.0f + 0.5f * i, -2.0f + 0.5f * j, 0.0f));
      s.labels.push_back(scene::nyu40::floor);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = base + i + (n + 1) * j, b = a + 1, c = a + n + 1, d = c + 1;
      s.mesh.faces.push_back({a, b, d});
      s.mesh.faces.push_back({a, d, c});
    }
}

const Vec3d kTableLo(-0.6, -0.4, 0.72), kTableHi(0.6, 0.4, 0.75);
const std::vector<std::pair<Vec3d, Vec3d>> kClutter = {{{0.1, -0.1, 0.75}, {0.3, 0.1, 0.85}},
                                                       {{-0.4, 0.1, 0.75}, {-0.25, 0.3, 0.9}},
                                                       {{-0.2, -0.35, 0.75}, {0.0, -0.2, 0.8}},
                                                       {{0.35, 0.2, 0.75}, {0.5, 0.35, 0.82}}};

scene::Scene table_scene(bool clutter, double tilt = 0) {
  scene::Scene s;
  s.id = clutter ? "cluttered" : "flat";
  s.source = "test";
  add_floor(s);
  add_box(s, kTableLo, kTableHi, scene::nyu40::table, tilt);
  if (clutter)
    for (const auto& [lo, hi] : kClutter) add_box(s, lo, hi, scene::nyu40::otherprop);
  return s;
}

const Object& mug() {
  static const Object o = make_builtin_object("mug");
  return o;
}
const Object& can() {
  static const Object o = make_builtin_object("can");
  return o;
}

struct TableSetup {
  scene::Scene scene;
  scene::CollisionFields fields;
  scene::Receptacle rec;
  std::unique_ptr<PlacementScene> ps;
  explicit TableSetup(scene::Scene s) : scene(std::move(s)) {
    fields = scene::build_collision_fields(scene);
    const auto recs = scene::extract_receptacles(scene, {});
    EXPECT_EQ(recs.size(), 1u);
    rec = recs.at(0);
    ps = std::make_unique<PlacementScene>(scene, &fields);
  }
};

/// Independent checks of a placement (exact distances to the scene mesh, analytic boxes).
void check_placement(const TableSetup& st, const Object& o, const PlacementResult& r,
                     const Vec2d& centre, double reach, bool clutter) {
  ASSERT_TRUE(r.placed);
  const auto pm = placed_mesh(o, r.pose);
  geometry::MeshPredicates scene_pred(st.scene.mesh);
  double zmin = 1e9;
  for (const auto& v : pm.vertices) zmin = std::min(zmin, double(v.z()));
  int lowest = 0;
  for (const auto& v : pm.vertices) {
    if (v.z() > zmin + 1e-3) continue;
    ++lowest;
    // The base touches the scene: exact distance < 1 mm.
    EXPECT_LT(std::sqrt(scene_pred.squared_distance(v.cast<double>())), 1e-3);
  }
  EXPECT_GT(lowest, 0);
  EXPECT_LT(r.gap, 1e-3);
  EXPECT_LT(r.penetration, 1e-3);
  EXPECT_LE(r.reach_distance, reach + 1e-9);
  EXPECT_NEAR((r.translation.head<2>() - centre).norm(), r.reach_distance, 1e-9);
  // Never inside clutter: no object vertex inside a clutter box, no clutter-box surface point
  // inside the object.
  for (const auto& [lo, hi] : kClutter) {
    if (!clutter) break;
    for (const auto& v : pm.vertices) {
      const Vec3d p = v.cast<double>();
      const bool inside =
          (p.array() > lo.array() + 1e-3).all() && (p.array() < hi.array() - 1e-3).all();
      EXPECT_FALSE(inside) << p.transpose();
    }
    const Mat3d R = r.pose.topLeftCorner<3, 3>();
    for (double x = lo.x(); x <= hi.x() + 1e-9; x += 0.005)
      for (double y = lo.y(); y <= hi.y() + 1e-9; y += 0.005) {
        const Vec3d top(x, y, hi.z());
        const Vec3d q = R.transpose() * (top - r.translation);
        EXPECT_GT(o.sdf.value(q), -1e-3);
      }
  }
}

TEST(Placement, FlatTableRestsOnTheSurfaceWithinReach) {
  TableSetup st(table_scene(false));
  const Vec2d centre(0.0, -0.9);  // pelvis in front of the table
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    Rng rng({seed, 1});
    const auto r = place_object(*st.ps, st.rec, mug(), centre, rng);
    check_placement(st, mug(), r, centre, 0.8, false);
    EXPECT_NEAR(r.support_height, 0.75, 1e-4);
    EXPECT_LT(r.penetration, 1e-5);
    EXPECT_LT(r.gap, 1e-4);
    // Footprint inside the table minus the edge margin.
    const auto pm = placed_mesh(mug(), r.pose);
    for (const auto& v : pm.vertices)
      if (v.z() < 0.75 + 0.005) {
        EXPECT_GT(v.x(), kTableLo.x() + 0.01 - 1e-3);
        EXPECT_LT(v.x(), kTableHi.x() - 0.01 + 1e-3);
        EXPECT_GT(v.y(), kTableLo.y() + 0.01 - 1e-3);
        EXPECT_LT(v.y(), kTableHi.y() - 0.01 + 1e-3);
      }
    EXPECT_GT(r.in_reach, 0u);
    EXPECT_LT(r.in_reach, r.samples);  // the far side of the table is out of reach
  }
}

TEST(Placement, ClutteredTableAvoidsClutter) {
  TableSetup st(table_scene(true));
  const Vec2d centre(0.1, -0.7);
  PlacementRejections total;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    Rng rng({seed, 2});
    const Object& o = seed % 2 ? can() : mug();
    const auto r = place_object(*st.ps, st.rec, o, centre, rng);
    check_placement(st, o, r, centre, 0.8, true);
    EXPECT_NEAR(r.support_height, 0.75, 1e-4);  // on the table, never on a box top
    total.on_clutter += r.rejected.on_clutter;
    total.collision += r.rejected.collision;
    EXPECT_EQ(r.rejected.occupancy, 0);  // off by default
    total.off_surface += r.rejected.off_surface;
  }
  EXPECT_GT(total.on_clutter, 0);  // the boxes cover ~12 % of the table
}

TEST(Placement, OverhangOutsideTheFootprintIsCaughtBySurfaceSamples) {
  // A wall of clutter across the table at x in [0.05, 0.3]; the mug's handle points to +x
  // (yaw 0) and sticks out 4 cm beyond its base, beyond the footprint's support rays.
  scene::Scene s = table_scene(false);
  const Vec3d wlo(0.05, -0.4, 0.75), whi(0.3, 0.4, 0.9);
  add_box(s, wlo, whi, scene::nyu40::otherprop);
  TableSetup st(std::move(s));
  PlacementOptions po;
  po.random_yaw = false;
  po.reach_radius = 0.15;
  int collisions = 0;
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    Rng rng({seed, 5});
    const auto r = place_object(*st.ps, st.rec, mug(), Vec2d(0.0, 0.0), rng, po);
    ASSERT_TRUE(r.placed);
    collisions += r.rejected.collision;
    for (const auto& v : placed_mesh(mug(), r.pose).vertices)
      EXPECT_LT(v.x(), wlo.x() + 1e-3);  // nothing inside the wall
  }
  EXPECT_GT(collisions, 0);
}

TEST(Placement, WithoutClutterAvoidanceObjectsOverlapClutter) {
  // The same draws with avoid_clutter off: some placements overlap a box (so the check above
  // is what keeps them apart; the footprint rule alone only keeps the base off box tops).
  TableSetup st(table_scene(true));
  const Vec2d centre(0.1, -0.7);
  PlacementOptions po;
  po.avoid_clutter = false;
  int overlapping = 0;
  for (std::uint64_t seed = 0; seed < 16; ++seed) {
    Rng rng({seed, 4});
    const auto r = place_object(*st.ps, st.rec, mug(), centre, rng, po);
    ASSERT_TRUE(r.placed);
    const auto pm = placed_mesh(mug(), r.pose);
    bool hit = false;
    for (const auto& [lo, hi] : kClutter)
      for (const auto& v : pm.vertices) {
        const Vec3d p = v.cast<double>();
        hit |= (p.array() > lo.array() + 1e-3).all() && (p.array() < hi.array() - 1e-3).all();
      }
    overlapping += hit;
  }
  EXPECT_GT(overlapping, 0);
}

TEST(Placement, TiltedTableNeitherFloatsNorSinks) {
  const double tilt = 0.03;  // rad
  TableSetup st(table_scene(false, tilt));
  const Vec2d centre(0.0, -0.9);
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    Rng rng({seed, 3});
    const auto r = place_object(*st.ps, st.rec, can(), centre, rng);
    ASSERT_TRUE(r.placed);
    EXPECT_LT(r.penetration, 1e-5);
    EXPECT_LT(r.gap, 1e-4);  // the uphill edge touches
    // Independently: no base vertex below the tilted plane, the lowest within 1 mm of it.
    const auto pm = placed_mesh(can(), r.pose);
    const Vec3d n = Eigen::AngleAxisd(tilt, Vec3d::UnitX()) * Vec3d::UnitZ();
    const Vec3d c = 0.5 * (kTableLo + kTableHi);
    const double top = n.dot(c + Vec3d(0, 0, 0.015));
    double dmin = 1e9;
    for (const auto& v : pm.vertices) dmin = std::min(dmin, n.dot(v.cast<double>()) - top);
    EXPECT_GT(dmin, -1e-4);
    EXPECT_LT(dmin, 1e-3);
  }
}

TEST(Placement, DeterministicForASeed) {
  TableSetup st(table_scene(true));
  const Vec2d centre(0.1, -0.7);
  Rng a({42}), b({42}), c({43});
  const auto ra = place_object(*st.ps, st.rec, mug(), centre, a);
  const auto rb = place_object(*st.ps, st.rec, mug(), centre, b);
  const auto rc = place_object(*st.ps, st.rec, mug(), centre, c);
  ASSERT_TRUE(ra.placed && rb.placed && rc.placed);
  EXPECT_EQ(ra.pose, rb.pose);
  EXPECT_EQ(ra.tried, rb.tried);
  EXPECT_NE(ra.pose, rc.pose);
}

TEST(Placement, OutOfReachOrTooSmallFails) {
  TableSetup st(table_scene(false));
  Rng rng({1});
  const auto r = place_object(*st.ps, st.rec, mug(), Vec2d(5, 5), rng);
  EXPECT_FALSE(r.placed);
  EXPECT_EQ(r.in_reach, 0u);
  EXPECT_EQ(r.tried, 0);
  // A receptacle narrower than the footprint: every candidate is off the surface.
  ShapeParams big;
  big.width = 0.2;
  big.depth = 0.2;
  big.height = 0.05;
  ObjectOptions oo;
  oo.sdf_voxel_size = 0.005;
  const Object box = make_builtin_object("box", big, oo);
  scene::Scene s;
  s.id = "narrow";
  add_floor(s);
  add_box(s, Vec3d(-0.6, -0.08, 0.72), Vec3d(0.6, 0.08, 0.75), scene::nyu40::table);
  TableSetup narrow(std::move(s));
  PlacementOptions po;
  po.max_candidates = 30;
  Rng rng2({2});
  const auto r2 = place_object(*narrow.ps, narrow.rec, box, Vec2d(0, -0.5), rng2, po);
  EXPECT_FALSE(r2.placed);
  EXPECT_EQ(r2.tried, 30);
  EXPECT_EQ(r2.rejected.off_surface, 30);
  po.reach_radius = -1;
  EXPECT_THROW(place_object(*narrow.ps, narrow.rec, box, Vec2d(0, 0), rng2, po), ConfigError);
}

TEST(Placement, ProceduralRoomsEveryPlacementRestsOnItsReceptacle) {
  // Furnished procedural rooms (warped floors, shelves, clutter): reach centre 0.5 m in front
  // of each receptacle's centroid. Checked independently of the placement's own rays (exact
  // closest points on the scene mesh, scene vertices in the object SDF), see below.
  scene::ProceduralOptions popt;
  int placed = 0, receptacles = 0;
  for (int index = 0; index < 2; ++index) {
    const scene::Scene s = scene::build_scene(scene::make_room_spec(popt, 17, index));
    const auto fields = scene::build_collision_fields(s);
    const auto recs = scene::extract_receptacles(s, {});
    const PlacementScene ps(s, &fields);
    geometry::MeshPredicates pred(s.mesh);
    geometry::RayCaster rays(s.mesh);
    for (std::size_t k = 0; k < recs.size(); ++k) {
      ++receptacles;
      Rng rng({17, std::uint64_t(index), k});
      const Vec2d centre = recs[k].centroid.head<2>() + Vec2d(0.5, 0);
      const auto r = place_object(ps, recs[k], can(), centre, rng);
      std::printf(
          "%s label %d area %.2f height %.2f: placed %d, in reach %zu, tried %d, off %d, "
          "on clutter %d, collision %d, occupancy %d\n",
          s.id.c_str(), int(recs[k].label), recs[k].area, recs[k].height, int(r.placed), r.in_reach,
          r.tried, r.rejected.off_surface, r.rejected.on_clutter, r.rejected.collision,
          r.rejected.occupancy);
      if (!r.placed) continue;
      ++placed;
      EXPECT_LT(r.gap, 1e-3);
      EXPECT_LT(r.penetration, 1e-3);
      const auto pm = placed_mesh(can(), r.pose);
      // Scanned-like surfaces carry 3-5 mm of noise: the base touches at the highest point
      // under it and floats over the dips. So: some base vertex touches (exact distance
      // < 1 mm) and none is more than 1 mm below the surface (side of the closest face).
      double zmin = 1e9;
      for (const auto& v : pm.vertices) zmin = std::min(zmin, double(v.z()));
      double touch = 1e9;
      for (const auto& v : pm.vertices) {
        if (v.z() > zmin + 0.01) continue;
        const Vec3d p = v.cast<double>();
        const auto c = pred.closest_point(p);
        touch = std::min(touch, c.distance);
        const Vec3d n = geometry::face_normal_scaled(s.mesh, c.face).normalized();
        if ((p - c.point).dot(n) < 0) {
          EXPECT_LT(c.distance, 1e-3) << "base vertex below the surface";
        }
      }
      EXPECT_LT(touch, 1e-3);
      const Mat3d R = r.pose.topLeftCorner<3, 3>();
      for (const auto& v : s.mesh.vertices) {
        const Vec3d q = R.transpose() * (v.cast<double>() - r.translation);
        if ((q.array() < can().bounds.lo.array()).any() ||
            (q.array() > can().bounds.hi.array()).any())
          continue;
        EXPECT_GT(can().sdf.value(q), -1e-3) << "scene vertex inside the object";
      }
      geometry::Ray down;
      down.origin = r.translation + Vec3d(0, 0, 0.01);
      down.direction = -Vec3d::UnitZ();
      const auto h = rays.intersect(down);
      ASSERT_TRUE(h.hit);
      EXPECT_TRUE(std::binary_search(recs[k].faces.begin(), recs[k].faces.end(), h.face));
      EXPECT_GT(h.t, 0.01 - 1e-3);  // not below the surface
      EXPECT_LT(h.t, 0.02);         // over it by at most the roughness
    }
  }
  EXPECT_GT(receptacles, 2);
  EXPECT_GT(placed, receptacles / 2);
  std::printf("placed on %d of %d receptacles\n", placed, receptacles);
}

// The options validator: defaults pass; a bad or NaN value is a ConfigError naming the option.
TEST(Placement, OptionsAreValidated) {
  const PlacementOptions defaults;
  EXPECT_NO_THROW(validate(defaults));
  auto refused = [](const char* key, auto&& edit) {
    mogras::test::expect_option_refused<PlacementOptions>(edit, key);
  };
  refused("reach_radius", [](auto& o) { o.reach_radius = 0.0; });
  refused("edge_margin", [](auto& o) { o.edge_margin = std::nan(""); });
  refused("max_candidates", [](auto& o) { o.max_candidates = 0; });
  refused("sample_spacing", [](auto& o) { o.sample_spacing = -0.01; });
  refused("clutter_clearance", [](auto& o) { o.clutter_clearance = std::nan(""); });
  PlacementOptions edge;
  edge.edge_margin = 0.0;
  edge.max_candidates = 1;
  EXPECT_NO_THROW(validate(edge));
}

}  // namespace
}  // namespace mogras::object
