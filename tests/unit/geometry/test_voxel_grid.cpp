#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/geometry/voxel_grid.hpp"

using namespace mogras;
using namespace mogras::geometry;

namespace {

VoxelGrid random_grid(std::uint64_t seed, double fraction) {
  VoxelGrid g(Vec3d(-0.3, 0.2, -0.05), 0.02, {37, 29, 23});
  Rng r({seed});
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) g.set(i, j, k, r.bernoulli(fraction));
  return g;
}

}  // namespace

TEST(VoxelGrid, GeometryAndIndexing) {
  VoxelGrid g(Vec3d(1, 2, 3), 0.5, {4, 3, 2});
  EXPECT_EQ(g.num_voxels(), 24u);
  EXPECT_EQ(g.index(1, 0, 0), 1u);
  EXPECT_EQ(g.index(0, 1, 0), 4u);
  EXPECT_EQ(g.index(0, 0, 1), 12u);
  EXPECT_EQ(g.index(3, 2, 1), 23u);
  EXPECT_EQ(g.bounds().lo, Vec3d(1, 2, 3));
  EXPECT_EQ(g.bounds().hi, Vec3d(3, 3.5, 4));
  EXPECT_EQ(g.voxel_center(1, 2, 0), Vec3d(1.75, 3.25, 3.25));
  EXPECT_EQ(g.voxel_of(Vec3f(1.75f, 3.25f, 3.25f)), Vec3i(1, 2, 0));
  EXPECT_EQ(g.voxel_of(Vec3f(0.9f, 2.1f, 5.f)), Vec3i(-1, 0, 4));
  g.set(3, 2, 1, true);
  EXPECT_EQ(g.data()[23], 1);
  EXPECT_TRUE(g.occupied(Vec3f(2.9f, 3.4f, 3.9f)));
  EXPECT_FALSE(g.occupied(Vec3f(2.9f, 3.4f, 4.1f)));  // outside: free by default
  g.set_outside_occupied(true);
  EXPECT_TRUE(g.occupied(Vec3f(2.9f, 3.4f, 4.1f)));
  EXPECT_EQ(g.count_occupied_voxels(), 1u);
}

TEST(VoxelGrid, CoveringAndValidation) {
  Box3d b;
  b.extend(Vec3d(0, 0, 0));
  b.extend(Vec3d(1.0, 0.41, 0.0));
  const VoxelGrid g = VoxelGrid::covering(b, 0.1);
  EXPECT_EQ(g.dims(), (std::array<int, 3>{10, 5, 1}));
  EXPECT_GE(g.bounds().hi.y(), 0.41);
  EXPECT_THROW(VoxelGrid(Vec3d::Zero(), 0.0, {1, 1, 1}), Error);
  EXPECT_THROW(VoxelGrid(Vec3d::Zero(), 0.1, {1, 0, 1}), Error);
  EXPECT_THROW(VoxelGrid::covering(Box3d{}, 0.1), Error);
}

TEST(VoxelGrid, BatchLookupEqualsScalarLookup) {
  const VoxelGrid base = random_grid(5, 0.3);
  Rng r({6});
  std::vector<Vec3f> pts;
  const Box3d b = base.bounds();
  for (int n = 0; n < 20000; ++n) {
    // Inside and around the grid, plus exact voxel corners, far points and non-finite ones.
    Vec3d p = b.lo + (b.hi - b.lo)
                         .cwiseProduct(Vec3d(r.uniform(-0.2, 1.2), r.uniform(-0.2, 1.2),
                                             r.uniform(-0.2, 1.2)));
    if (n % 50 == 0)
      p = base.origin() + base.voxel_size() * Vec3d(double(r.uniform_int(-1, 38)),
                                                    double(r.uniform_int(-1, 30)),
                                                    double(r.uniform_int(-1, 24)));
    pts.push_back(p.cast<float>());
  }
  pts.push_back(Vec3f(1e30f, 0, 0));
  pts.push_back(Vec3f(-1e30f, 0.3f, 0));
  pts.push_back(Vec3f(std::numeric_limits<float>::quiet_NaN(), 0.3f, 0.1f));
  pts.push_back(Vec3f(0, std::numeric_limits<float>::infinity(), 0.1f));
  for (bool outside : {false, true}) {
    VoxelGrid g = base;
    g.set_outside_occupied(outside);
    std::vector<std::uint8_t> mark(pts.size(), 7);
    const std::size_t n_mark = g.mark_occupied(pts, mark);
    std::size_t expected = 0, inside = 0;
    for (std::size_t n = 0; n < pts.size(); ++n) {
      const bool occ = g.occupied(pts[n]);
      expected += occ;
      ASSERT_EQ(mark[n], occ ? 1 : 0) << n;
      // The scalar lookup itself: voxel_of + in-grid test.
      const Vec3i v = g.voxel_of(pts[n]);
      if (pts[n].allFinite() && g.in_grid(v.x(), v.y(), v.z())) {
        ++inside;
        ASSERT_EQ(occ, g.occupied(v.x(), v.y(), v.z()));
      } else {
        ASSERT_EQ(occ, outside);
      }
    }
    EXPECT_EQ(g.count_occupied(pts), expected);
    EXPECT_EQ(count_occupied_ref(g, pts), expected);
    EXPECT_EQ(n_mark, expected);
    EXPECT_GT(inside, 6000u);  // (1 / 1.4)^3 of the points fall inside
    EXPECT_GT(expected, 2000u);
  }
}

TEST(VoxelGrid, ColumnFillInvariant) {
  VoxelGrid before = random_grid(9, 0.01);
  std::vector<std::vector<std::uint8_t>> results;
  for (int threads : {1, 2, 3}) {
    VoxelGrid g = before;
    omp_set_num_threads(threads);
    fill_columns_below(g);
    results.emplace_back(g.data().begin(), g.data().end());
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        int top = -1;
        for (int k = 0; k < g.nz(); ++k)
          if (before.occupied(i, j, k)) top = k;
        // Occupied exactly up to the highest originally occupied voxel of the column.
        for (int k = 0; k < g.nz(); ++k) ASSERT_EQ(g.occupied(i, j, k), k <= top);
      }
  }
  omp_set_num_threads(omp_get_num_procs());
  EXPECT_EQ(results[0], results[1]);
  EXPECT_EQ(results[0], results[2]);
}
