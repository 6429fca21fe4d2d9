#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/distance_transform.hpp"

using namespace mogras;
using namespace mogras::geometry;

TEST(DistanceTransform, OneDimensionalKnownValues) {
  const std::uint32_t X = kNoSite;
  std::vector<std::uint32_t> f{X, 0, X, X, 5, X, X, X, 1};
  const std::size_t n = f.size();
  // Brute force: min over finite q of (p - q)^2 + f[q].
  std::vector<std::uint32_t> expected(n);
  for (std::size_t p = 0; p < n; ++p) {
    std::int64_t best = -1;
    for (std::size_t q = 0; q < n; ++q)
      if (f[q] != X) {
        const std::int64_t d = std::int64_t(p) - std::int64_t(q), v = d * d + f[q];
        if (best < 0 || v < best) best = v;
      }
    expected[p] = std::uint32_t(best);
  }
  EXPECT_EQ(expected, (std::vector<std::uint32_t>{1, 0, 1, 4, 5, 6, 5, 2, 1}));
  std::vector<int> v(n);
  std::vector<std::int64_t> zn(n + 1), zd(n + 1);
  std::vector<std::uint32_t> out(n);
  distance_transform_1d(f.data(), int(n), v.data(), zn.data(), zd.data(), out.data());
  EXPECT_EQ(f, expected);
  std::vector<std::uint32_t> none(5, X);
  distance_transform_1d(none.data(), 5, v.data(), zn.data(), zd.data(), out.data());
  EXPECT_EQ(none, std::vector<std::uint32_t>(5, X));
}

TEST(DistanceTransform, MatchesBruteForceOnRandomSparseGrids) {
  Rng rng({21});
  const std::array<int, 3> shapes[] = {{17, 13, 11}, {33, 5, 9}, {1, 19, 7}, {6, 1, 25},
                                       {20, 20, 1},  {1, 1, 30}, {3, 4, 5}};
  for (const auto& dims : shapes)
    for (double fraction : {0.0, 0.003, 0.02, 0.2, 1.0}) {
      const std::size_t n = std::size_t(dims[0]) * dims[1] * dims[2];
      std::vector<std::uint8_t> mask(n);
      for (auto& m : mask) m = rng.bernoulli(fraction) ? 1 : 0;
      for (bool site : {true, false}) {
        const auto ref = squared_distance_transform_ref(mask, dims, site);
        for (int threads : {1, 2}) {
          omp_set_num_threads(threads);
          ASSERT_EQ(squared_distance_transform(mask, dims, site), ref)
              << dims[0] << "x" << dims[1] << "x" << dims[2] << " fraction " << fraction << " site "
              << site << " threads " << threads;
        }
      }
    }
  omp_set_num_threads(omp_get_num_procs());
}

TEST(DistanceTransform, SingleSiteGivesSquaredDistances) {
  const std::array<int, 3> dims{40, 30, 20};
  std::vector<std::uint8_t> mask(40 * 30 * 20, 0);
  mask[7 + 40 * (11 + 30 * 13)] = 1;
  const auto d = squared_distance_transform(mask, dims, true);
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 30; ++j)
      for (int i = 0; i < 40; ++i)
        ASSERT_EQ(d[i + 40 * (j + 30 * k)],
                  std::uint32_t((i - 7) * (i - 7) + (j - 11) * (j - 11) + (k - 13) * (k - 13)));
  EXPECT_THROW(squared_distance_transform(mask, {40, 30, 21}, true), Error);
}

namespace {

// Solid sphere: voxels whose centre is within r of c.
VoxelGrid sphere_grid(const Vec3d& c, double r, double h, int n) {
  VoxelGrid g(Vec3d(-1, -1, -1), h, {n, n, n});
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) g.set(i, j, k, (g.voxel_center(i, j, k) - c).norm() <= r);
  return g;
}

}  // namespace

TEST(DistanceField, SphereSignAndMagnitude) {
  const Vec3d c(0.013, -0.021, 0.034);
  const double r = 0.55, h = 0.05;
  const VoxelGrid g = sphere_grid(c, r, h, 40);
  const DistanceField sdf = signed_distance_field(g);
  ASSERT_EQ(sdf.dims(), g.dims());
  double max_err = 0;
  for (int k = 0; k < 40; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) {
        const double s = sdf.at(i, j, k);
        const double truth = (g.voxel_center(i, j, k) - c).norm() - r;
        if (g.occupied(i, j, k))
          ASSERT_LT(s, 0);
        else
          ASSERT_GT(s, 0);
        max_err = std::max(max_err, std::abs(s - truth));
      }
  EXPECT_LT(max_err, h);
  // Interpolated between centres, too.
  Rng rng({22});
  for (int n = 0; n < 2000; ++n) {
    const Vec3d p(rng.uniform(-0.9, 0.9), rng.uniform(-0.9, 0.9), rng.uniform(-0.9, 0.9));
    ASSERT_NEAR(sdf.value(p), (p - c).norm() - r, 1.5 * h) << p.transpose();
  }
  // A free and an occupied neighbour: +h/2 and -h/2 (the half-voxel convention).
  bool found = false;
  for (int i = 0; i + 1 < 40 && !found; ++i)
    if (g.occupied(i + 1, 20, 20) && !g.occupied(i, 20, 20)) {
      EXPECT_FLOAT_EQ(sdf.at(i, 20, 20), float(0.5 * h));
      EXPECT_FLOAT_EQ(sdf.at(i + 1, 20, 20), float(-0.5 * h));
      found = true;
    }
  EXPECT_TRUE(found);
}

TEST(DistanceField, MatchesReferenceAndHandlesEmptyAndFull) {
  Rng rng({23});
  VoxelGrid g(Vec3d(0.1, 0.2, 0.3), 0.04, {14, 9, 11});
  for (std::size_t n = 0; n < g.num_voxels(); ++n) g.data()[n] = rng.bernoulli(0.05);
  const DistanceField a = signed_distance_field(g), b = signed_distance_field_ref(g);
  ASSERT_EQ(a.values().size(), b.values().size());
  for (std::size_t n = 0; n < a.values().size(); ++n) ASSERT_EQ(a.values()[n], b.values()[n]);
  const float far = float(0.04 * std::sqrt(14.0 * 14 + 9 * 9 + 11 * 11));
  g.clear();
  const DistanceField empty = signed_distance_field(g);
  for (float v : empty.values()) ASSERT_FLOAT_EQ(v, far);
  for (auto& v : g.data()) v = 1;
  const DistanceField full = signed_distance_field(g);
  for (float v : full.values()) ASSERT_FLOAT_EQ(v, -far);
}

namespace {

DistanceField random_field(std::uint64_t seed) {
  Rng rng({seed});
  const std::array<int, 3> dims{9, 7, 6};
  std::vector<float> v(9 * 7 * 6);
  for (auto& x : v) x = float(rng.uniform(-0.3, 0.3));
  return DistanceField(Vec3d(-0.2, 0.1, 0.05), 0.1, dims, v);
}

// u-coordinate distance from p to the nearest cell boundary (gradient kinks).
double kink_distance(const DistanceField& f, const Vec3d& p) {
  double m = 1e9;
  for (int a = 0; a < 3; ++a) {
    const double u = (p[a] - f.origin()[a]) / f.voxel_size() - 0.5;
    m = std::min(m, std::abs(u - std::round(u)));
  }
  return m;
}

}  // namespace

TEST(DistanceField, TrilinearInterpolatesCentresExactly) {
  const DistanceField f = random_field(24);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 9; ++i) {
        const Vec3d c = f.origin() + 0.1 * Vec3d(i + 0.5, j + 0.5, k + 0.5);
        ASSERT_NEAR(f.value(c), f.at(i, j, k), 1e-6);
      }
  // Midpoint of two centres along x is their average (linear along the edge).
  const Vec3d m = f.origin() + 0.1 * Vec3d(3.0, 2.5, 1.5);
  EXPECT_NEAR(f.value(m), 0.5 * (f.at(2, 2, 1) + f.at(3, 2, 1)), 1e-6);
}

TEST(DistanceField, GradientMatchesFiniteDifferences) {
  const DistanceField f = random_field(25);
  Rng rng({26});
  int checked = 0, outside = 0;
  for (int n = 0; n < 3000; ++n) {
    // Inside the grid and up to 0.3 m outside it (the clamped extension).
    const Vec3d p(rng.uniform(-0.5, 1.0), rng.uniform(-0.2, 1.1), rng.uniform(-0.25, 0.9));
    if (kink_distance(f, p) < 1e-3) continue;
    Vec3d g;
    const double v = f.value_and_gradient(p, g);
    EXPECT_DOUBLE_EQ(v, f.value(p));
    const double step = 1e-6;
    for (int a = 0; a < 3; ++a) {
      Vec3d dp = Vec3d::Zero();
      dp[a] = step;
      const double fd = (f.value(p + dp) - f.value(p - dp)) / (2 * step);
      ASSERT_NEAR(g[a], fd, 1e-5) << "point " << p.transpose() << " axis " << a;
    }
    ++checked;
    const Vec3d u = (p - f.origin()) / 0.1 - Vec3d::Constant(0.5);
    outside += (u.x() < 0 || u.x() > 8 || u.y() < 0 || u.y() > 6 || u.z() < 0 || u.z() > 5);
  }
  EXPECT_GT(checked, 2500);
  EXPECT_GT(outside, 500);
}

TEST(DistanceField, OutsideGridGrowsLikeADistance) {
  const DistanceField f = random_field(27);
  // Clamp point: centre of voxel (8, 3, 2) is on the +x face of the centre box.
  const Vec3d c = f.origin() + 0.1 * Vec3d(8.5, 3.5, 2.5);
  const Vec3d p = c + Vec3d(0.3, 0, 0);
  EXPECT_NEAR(f.value(p), f.at(8, 3, 2) + 0.3, 1e-6);
  Vec3d g;
  f.value_and_gradient(p, g);
  EXPECT_NEAR(g.x(), 1.0, 1e-12);
  // Corner: distance to the nearest centre-box corner.
  const Vec3d corner = f.origin() + 0.1 * Vec3d(0.5, 0.5, 0.5);
  const Vec3d q = corner - Vec3d(0.1, 0.2, 0.2);
  EXPECT_NEAR(f.value(q), f.at(0, 0, 0) + 0.3, 1e-6);
  EXPECT_THROW(f.value(Vec3d(std::nan(""), 0, 0)), Error);
}

TEST(DistanceField, BatchSamplingMatchesScalar) {
  const DistanceField f = random_field(28);
  Rng rng({29});
  std::vector<Vec3f> pts(1000);
  for (auto& p : pts)
    p = Vec3f(float(rng.uniform(-0.5, 1.0)), float(rng.uniform(-0.2, 1.1)),
              float(rng.uniform(-0.25, 0.9)));
  std::vector<float> values(pts.size()), values2(pts.size());
  std::vector<Vec3f> grads(pts.size());
  f.sample(pts, values, grads);
  f.sample(pts, values2);
  for (std::size_t n = 0; n < pts.size(); ++n) {
    Vec3d g;
    const double v = f.value_and_gradient(pts[n].cast<double>(), g);
    ASSERT_NEAR(values[n], v, 1e-5);
    ASSERT_EQ(values[n], values2[n]);
    if (kink_distance(f, pts[n].cast<double>()) > 1e-3) {
      ASSERT_LT((grads[n].cast<double>() - g).norm(), 1e-3);
    }
  }
  std::vector<float> wrong(3);
  EXPECT_THROW(f.sample(pts, wrong), Error);
}
