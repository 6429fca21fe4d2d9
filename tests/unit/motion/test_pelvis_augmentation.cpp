// Augmented grasp pelvis positions (motion/pelvis_augmentation.hpp) on a constructed room: a
// table (the receptacle, solid down to the floor as the column fill makes it) and a wall, a
// floor surface with an unmeasured strip. Invariants of every kept point against independent
// brute force (cuboid free over every occupied voxel, in the band, facing the object, not over
// the table, floor height), the counts recomputed from the same stream, the exact voxel range
// of box_occupied, a known answer for the band fraction, the spread of the farthest-point
// choice against the best subset and random subsets, determinism, and bad options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/motion/pelvis_augmentation.hpp"

using namespace mogras;
using namespace mogras::motion;

namespace {

constexpr double kH = 0.05;  // voxel size

// Table top [-0.4, 0.4] x [-0.3, 0.3] at 0.75 m, wall at x in [1.0, 1.1], both to the floor.
struct Room {
  geometry::VoxelGrid grid{Vec3d(-3.0, -3.0, -0.1), kH, {120, 120, 62}};
  ReceptacleFootprint footprint;
  geometry::HeightMap floor;
  Room() {
    for (int k = 0; k < grid.nz(); ++k)
      for (int j = 0; j < grid.ny(); ++j)
        for (int i = 0; i < grid.nx(); ++i) {
          const Vec3d c = grid.voxel_center(i, j, k);
          const bool table = std::abs(c.x()) < 0.4 && std::abs(c.y()) < 0.3 && c.z() < 0.75;
          const bool wall = c.x() > 1.0 && c.x() < 1.1;
          if (table || wall) grid.set(i, j, k, true);
        }
    const Vec3d a(-0.4, -0.3, 0.75), b(0.4, -0.3, 0.75), c(0.4, 0.3, 0.75), d(-0.4, 0.3, 0.75);
    footprint.triangles = {{a, b, c}, {a, c, d}};
    for (const auto& t : footprint.triangles)
      for (const auto& v : t) footprint.bounds.extend(v);
    // Floor: 0 everywhere measured, 2 cm higher for y > 0.5, unmeasured for x < -0.9.
    const int n = 60;
    std::vector<float> s(static_cast<std::size_t>(n * n));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = -3.0 + 0.1 * (i + 0.5), y = -3.0 + 0.1 * (j + 0.5);
        s[static_cast<std::size_t>(i + n * j)] =
            x < -0.9 ? std::numeric_limits<float>::quiet_NaN() : (y > 0.5 ? 0.02f : 0.0f);
      }
    floor = geometry::HeightMap(Vec2d(-3.0, -3.0), 0.1, n, n, std::move(s));
  }
  AugmentationInput input() const {
    AugmentationInput in;
    in.object_centre = Vec3d(0.2, 0.0, 0.8);
    in.pelvis = Vec3d(-0.7, 0.1, 0.9);
    in.footprint = &footprint;
    in.occupancy = &grid;
    in.floor = &floor;
    in.floor_coverage = &floor;
    return in;
  }
};

const Room& room() {
  static const Room r;
  return r;
}

// Brute force: does any occupied voxel's open box meet the open box b?
bool brute_occupied(const geometry::VoxelGrid& g, const Box3d& b) {
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        if (!g.occupied(i, j, k)) continue;
        const Vec3d lo = g.origin() + g.voxel_size() * Vec3d(i, j, k);
        const Vec3d hi = g.origin() + g.voxel_size() * Vec3d(i + 1, j + 1, k + 1);
        if ((lo.array() < b.hi.array()).all() && (hi.array() > b.lo.array()).all()) return true;
      }
  return false;
}

bool over_table(const Vec3d& p) {
  return std::abs(p.x()) <= 0.4 && std::abs(p.y()) <= 0.3;
}

double min_pairwise(const std::vector<Vec3d>& p, const std::vector<int>& idx) {
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < idx.size(); ++a)
    for (std::size_t b = a + 1; b < idx.size(); ++b)
      m = std::min(
          m, (p[static_cast<std::size_t>(idx[a])] - p[static_cast<std::size_t>(idx[b])]).norm());
  return m;
}

}  // namespace

TEST(PelvisAugmentation, KeptPointsSatisfyEveryFilter) {
  const Room& r = room();
  const AugmentationInput in = r.input();
  AugmentationOptions o;
  Rng rng({7, 11, 3});
  const AugmentationResult res = augment_pelvis_positions(in, o, rng);
  ASSERT_EQ(res.counts.kept, 10);
  ASSERT_EQ(res.positions.size(), 10u);
  for (const auto& a : res.positions) {
    const Vec3d& p = a.position;
    EXPECT_LE((p - in.object_centre).norm(), o.radius);
    EXPECT_FALSE(over_table(p));
    EXPECT_LE(std::abs(p.z() - in.pelvis.z()), o.height_band);
    const double h = p.y() > 0.55 ? 0.02 : (p.y() < 0.45 ? 0.0 : -1);
    if (h >= 0) {
      EXPECT_NEAR(r.floor.height(p.x(), p.y()), h, 1e-7);
    }
    EXPECT_GE(p.x(), -0.9 + 0.05);  // the unmeasured strip (and its bilinear fringe) is dropped
    EXPECT_FALSE(brute_occupied(r.grid, standing_cuboid(p, r.floor.height(p.x(), p.y()), o)));
    // Facing the object's centre.
    const Vec2d d = (in.object_centre - p).head<2>();
    EXPECT_NEAR(std::cos(a.yaw) * d.y() - std::sin(a.yaw) * d.x(), 0.0, 1e-9);
    EXPECT_GT(std::cos(a.yaw) * d.x() + std::sin(a.yaw) * d.y(), 0.0);
    // The cuboid's footprint avoids the wall and the table in the plane (0.2 m half-size).
    EXPECT_TRUE(p.x() < 1.0 - 0.2 + 1e-12 || p.x() > 1.1 + 0.2 - 1e-12);
  }
  // The first is the survivor nearest to the grasp pelvis.
  EXPECT_LT((res.positions[0].position - in.pelvis).norm(), 0.3);
}

TEST(PelvisAugmentation, CountsEqualARecomputationFromTheSameStream) {
  const Room& r = room();
  const AugmentationInput in = r.input();
  AugmentationOptions o;
  o.samples = 3000;
  Rng rng({1, 2, 3}), mirror({1, 2, 3});
  const AugmentationResult res = augment_pelvis_positions(in, o, rng);
  AugmentationCounts want;
  std::vector<Vec3d> survivors;
  for (int s = 0; s < o.samples; ++s) {
    Vec3d d;
    do {
      // One draw per statement: the order of constructor arguments is unspecified.
      d.x() = mirror.uniform(-1, 1);
      d.y() = mirror.uniform(-1, 1);
      d.z() = mirror.uniform(-1, 1);
    } while (d.squaredNorm() > 1.0);
    const Vec3d p = in.object_centre + d;
    ++want.sampled;
    if (over_table(p)) continue;
    ++want.not_above_receptacle;
    const double h = r.floor.height(p.x(), p.y());
    if (p.z() - h < o.min_floor_height || p.z() - h > o.max_floor_height) continue;
    if (!r.floor.known(p.x(), p.y())) continue;
    ++want.near_floor;
    if (std::abs(p.z() - in.pelvis.z()) > o.height_band) continue;
    ++want.in_band;
    if (brute_occupied(r.grid, standing_cuboid(p, h, o))) continue;
    ++want.collision_free;
    survivors.push_back(p);
  }
  EXPECT_EQ(res.counts.sampled, want.sampled);
  EXPECT_EQ(res.counts.not_above_receptacle, want.not_above_receptacle);
  EXPECT_EQ(res.counts.near_floor, want.near_floor);
  EXPECT_EQ(res.counts.in_band, want.in_band);
  EXPECT_EQ(res.counts.collision_free, want.collision_free);
  EXPECT_EQ(res.counts.kept, std::min<std::int64_t>(o.keep, want.collision_free));
  // Monotone, and every filter removes something in this room.
  EXPECT_GT(res.counts.sampled, res.counts.not_above_receptacle);
  EXPECT_GT(res.counts.not_above_receptacle, res.counts.near_floor);
  EXPECT_GT(res.counts.near_floor, res.counts.in_band);
  EXPECT_GT(res.counts.in_band, res.counts.collision_free);
  EXPECT_GT(res.counts.collision_free, res.counts.kept);
  // The kept points are survivors, with their sample index.
  for (const auto& a : res.positions)
    EXPECT_NE(std::find(survivors.begin(), survivors.end(), a.position), survivors.end());
}

TEST(PelvisAugmentation, DeterministicPerStreamAndDifferentAcrossStreams) {
  const Room& r = room();
  AugmentationOptions o;
  Rng a({5, 6, 7}), b({5, 6, 7}), c({5, 6, 8});
  const auto ra = augment_pelvis_positions(r.input(), o, a);
  const auto rb = augment_pelvis_positions(r.input(), o, b);
  const auto rc = augment_pelvis_positions(r.input(), o, c);
  ASSERT_EQ(ra.positions.size(), rb.positions.size());
  for (std::size_t i = 0; i < ra.positions.size(); ++i) {
    EXPECT_EQ(ra.positions[i].position, rb.positions[i].position);
    EXPECT_EQ(ra.positions[i].yaw, rb.positions[i].yaw);
    EXPECT_EQ(ra.positions[i].sample, rb.positions[i].sample);
  }
  EXPECT_NE(ra.positions[1].position, rc.positions[1].position);
}

TEST(PelvisAugmentation, BandFractionMatchesTheBallVolume) {
  // No scene: only the band filters. The fraction of a unit ball within |z - z0| <= b of its
  // centre plane shifted by s is the slab volume pi * [t - t^3 / 3] over the ball's 4 pi / 3.
  AugmentationInput in;
  in.object_centre = Vec3d(0, 0, 1.0);
  in.pelvis = Vec3d(0.5, 0, 0.9);
  AugmentationOptions o;
  o.samples = 40000;
  o.min_floor_height = 0;
  o.max_floor_height = 5;
  Rng rng({42});
  const auto res = augment_pelvis_positions(in, o, rng);
  EXPECT_EQ(res.counts.near_floor, o.samples);
  const auto F = [](double t) { return t - t * t * t / 3.0; };
  const double lo = -0.2, hi = 0.0;  // band [0.8, 1.0] relative to the centre 1.0
  const double p = (F(hi) - F(lo)) / (4.0 / 3.0);
  const double n = static_cast<double>(o.samples);
  EXPECT_NEAR(static_cast<double>(res.counts.in_band) / n, p, 5.0 * std::sqrt(p * (1 - p) / n));
  EXPECT_EQ(res.counts.collision_free, res.counts.in_band);
}

TEST(PelvisAugmentation, BoxOccupiedReadsExactlyTheOverlappedVoxels) {
  geometry::VoxelGrid g(Vec3d(0, 0, 0), 0.25, {8, 8, 8});
  g.set(3, 4, 2, true);  // the voxel [0.75, 1] x [1, 1.25] x [0.5, 0.75]
  const auto box = [](Vec3d lo, Vec3d hi) {
    Box3d b;
    b.lo = lo;
    b.hi = hi;
    return b;
  };
  // Touching a face only: not an overlap.
  EXPECT_FALSE(box_occupied(g, box(Vec3d(0, 0, 0), Vec3d(0.75, 2, 2))));
  EXPECT_FALSE(box_occupied(g, box(Vec3d(1.0, 0, 0), Vec3d(2, 2, 2))));
  EXPECT_FALSE(box_occupied(g, box(Vec3d(0, 0, 0.75), Vec3d(2, 2, 2))));
  // Any overlap of positive volume.
  EXPECT_TRUE(box_occupied(g, box(Vec3d(0, 0, 0), Vec3d(0.7500001, 2, 2))));
  EXPECT_TRUE(box_occupied(g, box(Vec3d(0.9, 1.1, 0.6), Vec3d(0.91, 1.11, 0.61))));
  EXPECT_FALSE(box_occupied(g, box(Vec3d(1, 1, 1), Vec3d(0.5, 2, 2))));  // empty box
  // Outside the grid reads free unless outside_occupied.
  EXPECT_FALSE(box_occupied(g, box(Vec3d(-1, -1, -1), Vec3d(0.1, 0.1, 0.1))));
  g.set_outside_occupied(true);
  EXPECT_TRUE(box_occupied(g, box(Vec3d(-1, -1, -1), Vec3d(0.1, 0.1, 0.1))));
  g.set_outside_occupied(false);
  // Random boxes against brute force on the room.
  const Room& r = room();
  Rng rng({99});
  int hits = 0;
  for (int t = 0; t < 300; ++t) {
    const Vec3d c(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(0, 2));
    const Vec3d s(rng.uniform(0, 0.6), rng.uniform(0, 0.6), rng.uniform(0, 1.5));
    // Half of the boxes snapped to the voxel lattice (the boundary cases).
    Box3d b = box(c - 0.5 * s, c + 0.5 * s);
    if (t % 2 == 0)
      for (int a = 0; a < 3; ++a) {
        b.lo[a] = r.grid.origin()[a] + kH * std::round((b.lo[a] - r.grid.origin()[a]) / kH);
        b.hi[a] = r.grid.origin()[a] + kH * std::round((b.hi[a] - r.grid.origin()[a]) / kH);
      }
    const bool want = brute_occupied(r.grid, b);
    hits += want ? 1 : 0;
    ASSERT_EQ(box_occupied(r.grid, b), want)
        << "box " << b.lo.transpose() << " / " << b.hi.transpose();
  }
  EXPECT_GT(hits, 30);
  EXPECT_LT(hits, 270);
}

TEST(PelvisAugmentation, FarthestPointOrderIsSpreadOut) {
  // Known answer: on a line 0..9 from the start at 0: 0, 9, then the middle 4 (ties: lower
  // index), then 2, 6 (the widest gaps), ...
  std::vector<Vec3d> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(i, 0, 0);
  const auto o = farthest_point_order(line, Vec3d(0, 0, 0), 4);
  EXPECT_EQ(o, (std::vector<int>{0, 9, 4, 2}));
  EXPECT_EQ(farthest_point_order(line, Vec3d(0, 0, 0), 20).size(), 10u);
  EXPECT_TRUE(farthest_point_order({}, Vec3d(0, 0, 0), 3).empty());
  // Against the best subset (brute force; farthest-point sampling from any first point is a
  // 2-approximation of the max-min dispersion) and against random subsets.
  Rng rng({3});
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Vec3d> p;
    for (int i = 0; i < 12; ++i)
      p.emplace_back(rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 0.2));
    const int k = 4;
    const auto fps = farthest_point_order(p, p[0], k);
    ASSERT_EQ(fps.size(), 4u);
    ASSERT_EQ(fps[0], 0);
    const double got = min_pairwise(p, fps);
    double best = 0, random_sum = 0;
    for (int mask = 0; mask < (1 << 12); ++mask) {
      if (__builtin_popcount(static_cast<unsigned>(mask)) != k) continue;
      std::vector<int> s;
      for (int i = 0; i < 12; ++i)
        if (mask & (1 << i)) s.push_back(i);
      best = std::max(best, min_pairwise(p, s));
    }
    EXPECT_GE(got, 0.5 * best - 1e-12);
    for (int t = 0; t < 50; ++t) {
      std::vector<int> s;
      while (static_cast<int>(s.size()) < k) {
        const int i = static_cast<int>(rng.uniform_int(0, 11));
        if (std::find(s.begin(), s.end(), i) == s.end()) s.push_back(i);
      }
      random_sum += min_pairwise(p, s);
    }
    EXPECT_GT(got, random_sum / 50);
  }
}

TEST(PelvisAugmentation, KeptPointsAreFartherApartThanRandomSurvivors) {
  const Room& r = room();
  AugmentationOptions o;
  o.keep = 1000;  // every survivor
  Rng a({8, 8}), b({8, 8});
  const auto all = augment_pelvis_positions(r.input(), o, a);
  o.keep = 10;
  const auto kept = augment_pelvis_positions(r.input(), o, b);
  ASSERT_GT(all.positions.size(), 50u);
  std::vector<Vec3d> pts;
  for (const auto& x : all.positions) pts.push_back(x.position);
  std::vector<Vec3d> kp;
  std::vector<int> idx;
  for (const auto& x : kept.positions) {
    kp.push_back(x.position);
    idx.push_back(static_cast<int>(idx.size()));
  }
  const double got = min_pairwise(kp, idx);
  Rng rng({77});
  double worse = 0;
  for (int t = 0; t < 100; ++t) {
    std::vector<int> s;
    while (s.size() < 10) {
      const int i = static_cast<int>(rng.uniform_int(0, static_cast<std::int64_t>(pts.size()) - 1));
      if (std::find(s.begin(), s.end(), i) == s.end()) s.push_back(i);
    }
    worse += min_pairwise(pts, s) < got ? 1 : 0;
  }
  EXPECT_GE(worse, 99);
  // The first ten of the full order are the kept ones.
  for (std::size_t i = 0; i < 10; ++i) EXPECT_EQ(kp[i], pts[i]);
}

TEST(PelvisAugmentation, OverFootprintAndCuboid) {
  const Room& r = room();
  EXPECT_TRUE(over_footprint(r.footprint, Vec2d(0, 0)));
  EXPECT_TRUE(over_footprint(r.footprint, Vec2d(0.4, 0.3)));  // closed
  EXPECT_FALSE(over_footprint(r.footprint, Vec2d(0.41, 0)));
  EXPECT_FALSE(over_footprint(r.footprint, Vec2d(0, -0.31)));
  ReceptacleFootprint no_bounds = r.footprint;  // the same answers without the box
  no_bounds.bounds = Box3d{};
  for (const Vec2d& p : {Vec2d(0, 0), Vec2d(0.4, 0.3), Vec2d(0.41, 0), Vec2d(-0.2, 0.31)})
    EXPECT_EQ(over_footprint(no_bounds, p), over_footprint(r.footprint, p));
  AugmentationOptions o;
  const Box3d b = standing_cuboid(Vec3d(1, 2, 0.9), 0.02, o);
  EXPECT_LT((b.lo - Vec3d(0.8, 1.8, 0.07)).norm(), 1e-12);
  EXPECT_LT((b.hi - Vec3d(1.2, 2.2, 1.7)).norm(), 1e-12);
}

TEST(PelvisAugmentation, BadOptionsThrow) {
  const auto bad = [](auto change) {
    AugmentationOptions o;
    change(o);
    EXPECT_THROW(validate(o), ConfigError);
  };
  bad([](AugmentationOptions& o) { o.samples = 0; });
  bad([](AugmentationOptions& o) { o.radius = 0; });
  bad([](AugmentationOptions& o) { o.keep = 0; });
  bad([](AugmentationOptions& o) { o.height_band = -0.1; });
  bad([](AugmentationOptions& o) { o.min_floor_height = 1.5; });
  bad([](AugmentationOptions& o) { o.cuboid[1] = 0; });
  bad([](AugmentationOptions& o) { o.head_room = 0; });
  bad([](AugmentationOptions& o) { o.floor_clearance = std::nan(""); });
  EXPECT_NO_THROW(validate(AugmentationOptions{}));
}
