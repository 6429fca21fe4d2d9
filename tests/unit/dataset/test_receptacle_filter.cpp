// Which receptacles the approach stage uses: height limit, covered receptacles (the probe 10 cm
// above the centroid), the cap on their number and the counts of those left out.
#include <gtest/gtest.h>

#include "mogras/dataset/receptacle_filter.hpp"

namespace mogras::dataset {
namespace {

scene::Receptacle receptacle(double x, double y, double height) {
  scene::Receptacle r;
  r.centroid = Vec3d(x, y, height);
  r.height = height;
  r.area = x + 10 * y + 100 * height;  // identifies the receptacle
  return r;
}

/// 1 m x 1 m x 2 m of 10 cm voxels; occupied: a board at (0.25, 0.25) 0.7-0.8 m high and the
/// voxel 0.8-0.9 m high above (0.55, 0.55).
geometry::VoxelGrid occupancy() {
  geometry::VoxelGrid g(Vec3d::Zero(), 0.1, {10, 10, 20});
  g.set(2, 2, 7, true);
  g.set(5, 5, 8, true);
  return g;
}

const std::vector<scene::Receptacle> kReceptacles = {
    receptacle(0.25, 0.25, 0.72),  // 0: its own board is occupied, 10 cm above is free: used
    receptacle(0.25, 0.25, 0.62),  // 1: under that board: covered
    receptacle(0.75, 0.75, 1.6),   // 2: too high
    receptacle(0.75, 0.25, 1.5),   // 3: exactly the height limit: used
    receptacle(0.55, 0.55, 0.72),  // 4: covered
    receptacle(0.85, 0.85, 0.3),   // 5: used
    receptacle(5.0, 5.0, 0.72),    // 6: probe outside the grid reads free: used
    receptacle(0.15, 0.85, 2.0),   // 7: too high
};

TEST(ReceptacleFilter, HeightAndCoverWithoutACap) {
  AlignmentCounts c;
  const auto u = usable_receptacles(kReceptacles, nullptr, occupancy(), 0, 1.5, c);
  EXPECT_EQ(u.index, (std::vector<std::uint64_t>{0, 3, 5, 6}));
  ASSERT_EQ(u.receptacles.size(), u.index.size());
  for (std::size_t k = 0; k < u.index.size(); ++k)
    EXPECT_EQ(u.receptacles[k].area, kReceptacles[u.index[k]].area) << k;
  EXPECT_EQ(c.high_receptacles, 2);
  EXPECT_EQ(c.covered_receptacles, 2);
}

TEST(ReceptacleFilter, CapStopsLookingAtTheRest) {
  // With at most 2 used, receptacles after the second usable one are neither used nor counted.
  AlignmentCounts c;
  const auto two = usable_receptacles(kReceptacles, nullptr, occupancy(), 2, 1.5, c);
  EXPECT_EQ(two.index, (std::vector<std::uint64_t>{0, 3}));
  EXPECT_EQ(c.high_receptacles, 1);
  EXPECT_EQ(c.covered_receptacles, 1);
  AlignmentCounts c1;
  const auto one = usable_receptacles(kReceptacles, nullptr, occupancy(), 1, 1.5, c1);
  EXPECT_EQ(one.index, (std::vector<std::uint64_t>{0}));
  EXPECT_EQ(c1.high_receptacles, 0);
  EXPECT_EQ(c1.covered_receptacles, 0);
  // A cap above the number of usable receptacles is no cap.
  AlignmentCounts c9;
  EXPECT_EQ(usable_receptacles(kReceptacles, nullptr, occupancy(), 9, 1.5, c9).index.size(), 4u);
}

TEST(ReceptacleFilter, CountsAddToTheScenesCounts) {
  AlignmentCounts c;
  c.high_receptacles = 5;
  c.covered_receptacles = 7;
  c.pairs = 3;
  (void)usable_receptacles(kReceptacles, nullptr, occupancy(), 0, 1.0, c);  // 3 high now
  EXPECT_EQ(c.high_receptacles, 5 + 3);
  EXPECT_EQ(c.covered_receptacles, 7 + 2);
  EXPECT_EQ(c.pairs, 3);
}

TEST(ReceptacleFilter, OutsideOccupiedCoversReceptaclesOutsideTheGrid) {
  auto g = occupancy();
  g.set_outside_occupied(true);
  AlignmentCounts c;
  const auto u = usable_receptacles(kReceptacles, nullptr, g, 0, 1.5, c);
  EXPECT_EQ(u.index, (std::vector<std::uint64_t>{0, 3, 5}));
  EXPECT_EQ(c.covered_receptacles, 3);
  AlignmentCounts none;
  EXPECT_TRUE(usable_receptacles({}, nullptr, g, 0, 1.5, none).index.empty());
}

TEST(ReceptacleFilter, TheCoveredShareOfTheAreaDecidesWithTheMesh) {
  // A 0.8 x 0.4 m table top at 0.72 m (two faces of 0.16 m^2 each, cell-aligned), and an L
  // of three faces; the occupancy of occupancy(): voxel (5, 5, 8) and the board (2, 2, 7).
  geometry::TriMesh mesh;
  mesh.vertices = {{0.0f, 0.0f, 0.72f}, {0.8f, 0.0f, 0.72f}, {0.8f, 0.4f, 0.72f},
                   {0.0f, 0.4f, 0.72f}, {0.5f, 0.5f, 0.72f}, {0.6f, 0.5f, 0.72f},
                   {0.6f, 0.6f, 0.72f}, {0.5f, 0.6f, 0.72f}};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  scene::Receptacle table = receptacle(0.4, 0.2, 0.72);
  table.faces = {0, 1};
  // The centroid probe (0.4, 0.2, 0.82) is free, and so are the face centroids.
  EXPECT_EQ(covered_fraction(table, &mesh, occupancy()), 0.0);
  // A small top right under the occupied voxel (5, 5, 8): all of it covered.
  scene::Receptacle small = receptacle(0.55, 0.55, 0.72);
  small.faces = {2, 3};
  EXPECT_EQ(covered_fraction(small, &mesh, occupancy()), 1.0);
  // Table and small top as one receptacle whose centroid probe is occupied: by area mostly
  // free, so it is used (the single probe would have dropped it).
  scene::Receptacle both = receptacle(0.55, 0.55, 0.72);
  both.faces = {0, 1, 2, 3};
  const double f = covered_fraction(both, &mesh, occupancy());
  EXPECT_NEAR(f, 0.01 / 0.33, 1e-6);
  EXPECT_EQ(covered_fraction(both, nullptr, occupancy()), 1.0);
  AlignmentCounts c;
  const auto u = usable_receptacles({both, small}, &mesh, occupancy(), 0, 1.5, c);
  EXPECT_EQ(u.index, (std::vector<std::uint64_t>{0}));
  EXPECT_EQ(c.covered_receptacles, 1);
}

}  // namespace
}  // namespace mogras::dataset
