// The export for learned grasp models (dataset/gnet_export.hpp): the BEV height image and the
// column-filled voxel crop on a constructed scene with boxes at known positions (the pixel over
// a box has its top height, the floor 0, a ceiling is ignored; a voxel under an occupied one is
// occupied; the crop equals a brute-force column fill of the scene grid), the right-hand contact
// counts on the built-in body's vertex groups, and the option checks. The frame selection on a
// real run is checked end to end by tests/regression/run_export.sh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "box_scene.hpp"
#include "builtin_body.hpp"
#include "mogras/core/error.hpp"
#include "mogras/dataset/gnet_export.hpp"

namespace mogras::dataset {
namespace {

namespace nyu = scene::nyu40;

// Floor slab (not an obstacle), a floating table top, a cabinet standing on the floor and a
// ceiling board (not an obstacle).
constexpr double kTopLo = 0.70, kTopHi = 0.74, kCabinetHi = 0.5;
scene::Scene make_scene() {
  scene::Scene s;
  s.id = "box_room";
  test::add_box(s, Vec3d(-2, -2, -0.02), Vec3d(2, 2, 0), nyu::floor);
  test::add_box(s, Vec3d(0.2, -0.3, kTopLo), Vec3d(0.6, 0.1, kTopHi), nyu::table);
  test::add_box(s, Vec3d(-0.8, 0.3, 0), Vec3d(-0.4, 0.7, kCabinetHi), nyu::cabinet);
  test::add_box(s, Vec3d(-2, -2, 2.4), Vec3d(2, 2, 2.42), nyu::ceiling);
  return s;
}

TEST(GnetExport, BevHeightsAtKnownPoints) {
  const auto s = make_scene();
  const scene::CollisionOptions copt;
  const geometry::RayCaster obstacles(obstacle_mesh(s, copt), "box room");
  EXPECT_EQ(obstacles.num_faces(), 24u);  // the table top and the cabinet, not floor / ceiling
  CropOptions o;
  o.bev_size = 2.0;
  o.bev_pixels = 40;  // 5 cm pixels
  const double cx = 0.05, cy = -0.1;
  const auto img = bev_height_image(obstacles, cx, cy, o);
  ASSERT_EQ(img.size(), 1600u);
  const auto origin = bev_origin(cx, cy, o);
  EXPECT_DOUBLE_EQ(origin[0], -0.95);
  EXPECT_DOUBLE_EQ(origin[1], -1.1);
  const double px = 0.05;
  auto at = [&](double x, double y) {
    const int j = static_cast<int>(std::floor((x - origin[0]) / px));
    const int i = static_cast<int>(std::floor((y - origin[1]) / px));
    return img[static_cast<std::size_t>(i * 40 + j)];
  };
  EXPECT_NEAR(at(0.41, -0.11), kTopHi, 1e-5);      // over the table top
  EXPECT_NEAR(at(-0.61, 0.51), kCabinetHi, 1e-5);  // over the cabinet
  EXPECT_EQ(at(-0.11, -0.61), 0.0f);               // the floor
  // Every pixel: its centre's column decides (row i along +y, column j along +x).
  int top = 0, cabinet = 0;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const double x = origin[0] + (j + 0.5) * px, y = origin[1] + (i + 0.5) * px;
      const bool over_top = x > 0.2 && x < 0.6 && y > -0.3 && y < 0.1;
      const bool over_cab = x > -0.8 && x < -0.4 && y > 0.3 && y < 0.7;
      const double want = over_top ? kTopHi : over_cab ? kCabinetHi : 0.0;
      EXPECT_NEAR(img[static_cast<std::size_t>(i * 40 + j)], want, 1e-5) << i << " " << j;
      top += over_top;
      cabinet += over_cab;
    }
  EXPECT_EQ(top, 64);  // 8 x 8 pixels of 5 cm over the 40 cm top
  EXPECT_EQ(cabinet, 64);
  // Rays start at bev_top: a lower start misses the table top, whose value then is 0.
  o.bev_top = 0.6;
  const auto low = bev_height_image(obstacles, cx, cy, o);
  EXPECT_EQ(low[static_cast<std::size_t>(17 * 40 + 27)], 0.0f);
}

/// Crop voxel (i, j, k) from a brute-force column fill of `grid`.
bool column_filled(const geometry::VoxelGrid& grid, int gi, int gj, int gk) {
  if (gi < 0 || gj < 0 || gi >= grid.nx() || gj >= grid.ny()) return false;
  for (int k = std::max(gk, 0); k < grid.nz(); ++k)
    if (grid.occupied(gi, gj, k)) return true;
  return false;
}

TEST(GnetExport, VoxelCropIsTheColumnFilledSceneGrid) {
  const auto s = make_scene();
  scene::CollisionOptions copt;
  copt.signed_distance = false;
  copt.column_fill = false;  // the crop fills the columns itself
  const auto fields = scene::build_collision_fields(s, copt);
  const auto& g = fields.occupancy;
  const double h = g.voxel_size();
  CropOptions o;
  o.voxel_extent = {1.0, 0.8, 1.2};
  o.voxel_z_min = -0.05;
  const Vec3d p(0.41, -0.11, kTopHi);
  const auto c = voxel_crop(g, p, o);
  ASSERT_EQ(c.dims, (std::array<int, 3>{50, 40, 60}));
  ASSERT_EQ(c.data.size(), 50u * 40u * 60u);
  EXPECT_EQ(c.voxel_size, h);
  // The origin is a node of the scene grid, centred on the object within half a voxel in x, y,
  // and at or below voxel_z_min by less than a voxel.
  for (int k = 0; k < 3; ++k) {
    const double n = (c.origin[k] - g.origin()[k]) / h;
    EXPECT_NEAR(n, std::round(n), 1e-9);
    EXPECT_EQ(static_cast<int>(std::lround(n)), c.first[static_cast<std::size_t>(k)]);
  }
  EXPECT_LE(std::abs(c.origin.x() + 0.5 - p.x()), 0.5 * h + 1e-12);
  EXPECT_LE(std::abs(c.origin.y() + 0.4 - p.y()), 0.5 * h + 1e-12);
  EXPECT_LE(c.origin.z(), -0.05 + 1e-12);
  EXPECT_GT(c.origin.z(), -0.05 - h);
  auto at = [&](const Vec3d& q) {
    const int i = static_cast<int>(std::floor((q.x() - c.origin.x()) / h));
    const int j = static_cast<int>(std::floor((q.y() - c.origin.y()) / h));
    const int k = static_cast<int>(std::floor((q.z() - c.origin.z()) / h));
    return c.data[static_cast<std::size_t>(i + 50 * (j + 40 * k))];
  };
  EXPECT_EQ(at(Vec3d(0.41, -0.11, 0.72)), 1);  // the table top
  EXPECT_EQ(at(Vec3d(0.41, -0.11, 0.31)), 1);  // under it: column fill
  EXPECT_EQ(at(Vec3d(0.41, -0.11, 0.01)), 1);
  EXPECT_EQ(at(Vec3d(0.41, -0.11, 0.91)), 0);  // above it
  EXPECT_EQ(at(Vec3d(0.01, -0.11, 0.31)), 0);  // beside it
  // Brute force over the whole crop; and every voxel under an occupied one is occupied.
  std::size_t ones = 0;
  for (int k = 0; k < 60; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 50; ++i) {
        const auto v = c.data[static_cast<std::size_t>(i + 50 * (j + 40 * k))];
        ASSERT_EQ(v != 0, column_filled(g, c.first[0] + i, c.first[1] + j, c.first[2] + k))
            << i << " " << j << " " << k;
        if (k > 0 && v) {
          ASSERT_EQ(c.data[static_cast<std::size_t>(i + 50 * (j + 40 * (k - 1)))], 1);
        }
        ones += v;
      }
  EXPECT_GT(ones, 0u);
  // On a column-filled grid the crop is the grid's own voxels.
  copt.column_fill = true;
  const auto filled = scene::build_collision_fields(s, copt);
  const auto c2 = voxel_crop(filled.occupancy, p, o);
  for (int k = 0; k < 60; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 50; ++i) {
        const int gk = c2.first[2] + k;
        const bool grid = gk >= 0 && gk < filled.occupancy.nz() &&
                          filled.occupancy.occupied(c2.first[0] + i, c2.first[1] + j, gk);
        if (gk >= 0) {
          ASSERT_EQ(c2.data[static_cast<std::size_t>(i + 50 * (j + 40 * k))] != 0, grid);
        }
      }
  // A crop reaching past the grid reads free there.
  const auto edge = voxel_crop(g, Vec3d(2.5, 0, 0), o);
  EXPECT_EQ(edge.data[static_cast<std::size_t>(49 + 50 * (20 + 40 * 10))], 0);
}

TEST(GnetExport, RightHandContactCounts) {
  const auto& groups = test_support::builtin_body().groups;
  const auto& tips = groups.fingertips[1];
  std::vector<std::uint32_t> contacts;
  // Two vertices of the index and of the thumb tip, and 3 more right-hand vertices.
  for (int f : {0, 4})
    for (int k = 0; k < 2; ++k)
      contacts.push_back(tips[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)]);
  int added = 0;
  for (std::uint32_t v : groups.hand[1]) {
    bool tip = false, palm = std::binary_search(groups.palm[1].begin(), groups.palm[1].end(), v);
    for (const auto& t : tips) tip = tip || std::binary_search(t.begin(), t.end(), v);
    if (tip || palm) continue;
    contacts.push_back(v);
    if (++added == 3) break;
  }
  // A left-hand vertex does not count.
  contacts.push_back(groups.hand[0].front());
  std::sort(contacts.begin(), contacts.end());
  HandContact c = right_hand_contact(contacts, groups);
  EXPECT_EQ(c.hand_contacts, 7);
  EXPECT_EQ(c.fingertips, 2);
  EXPECT_FALSE(c.palm);
  GraspFrameRule rule;
  rule.min_hand_contacts = 7;
  rule.min_fingertips = 2;
  EXPECT_TRUE(stable_contact(c, rule));
  rule.min_hand_contacts = 8;
  EXPECT_FALSE(stable_contact(c, rule));
  rule.min_hand_contacts = 7;
  rule.min_fingertips = 3;
  EXPECT_FALSE(stable_contact(c, rule));
  // The palm replaces the fingertips (unless palm_counts is off).
  contacts.push_back(groups.palm[1].front());
  std::sort(contacts.begin(), contacts.end());
  c = right_hand_contact(contacts, groups);
  EXPECT_TRUE(c.palm);
  EXPECT_EQ(c.hand_contacts, 8);
  EXPECT_TRUE(stable_contact(c, rule));
  rule.palm_counts = false;
  EXPECT_FALSE(stable_contact(c, rule));
  EXPECT_EQ(right_hand_contact({}, groups).hand_contacts, 0);
}

TEST(GnetExport, OptionsAreChecked) {
  ExportOptions ok;
  EXPECT_NO_THROW(validate(ok));
  auto bad = [](auto change) {
    ExportOptions o;
    change(o);
    EXPECT_THROW(validate(o), ConfigError);
  };
  bad([](ExportOptions& o) { o.split = "dev"; });
  bad([](ExportOptions& o) { o.rule.min_fingertips = 6; });
  bad([](ExportOptions& o) { o.rule.min_hand_contacts = -1; });
  bad([](ExportOptions& o) { o.rule.max_inside_fraction = 1.5; });
  bad([](ExportOptions& o) { o.rule.max_hand_speed = -0.1; });
  bad([](ExportOptions& o) { o.crop.bev_pixels = 0; });
  bad([](ExportOptions& o) { o.crop.bev_size = 0; });
  bad([](ExportOptions& o) { o.crop.voxel_extent[2] = -1; });
  bad([](ExportOptions& o) { o.deflate = 10; });
}

}  // namespace
}  // namespace mogras::dataset
