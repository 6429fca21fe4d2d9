#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/geometry/rasterize.hpp"

using namespace mogras;
using namespace mogras::geometry;

namespace {

const Vec3d kCenter(0.5, 0.5, 0.5), kHalf(0.5, 0.5, 0.5);  // the unit box [0, 1]^3
const double kTiny = std::ldexp(1.0, -20);                 // exact in double

bool overlap_unit(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  return triangle_box_overlap(kCenter, kHalf, a, b, c);
}

// Independent test: clip the triangle (as a polygon) by the six planes of the box [lo, hi];
// it meets the box iff something is left. Rounding in the clip means a caller compares with a
// slightly inflated / deflated box.
bool clip_nonempty(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& lo,
                   const Vec3d& hi) {
  std::vector<Vec3d> poly{a, b, c};
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const double bound = side == 0 ? lo[axis] : hi[axis];
      const double s = side == 0 ? -1.0 : 1.0;  // inside: s * (p - bound) <= 0
      std::vector<Vec3d> out;
      for (std::size_t q = 0; q < poly.size(); ++q) {
        const Vec3d& p0 = poly[q];
        const Vec3d& p1 = poly[(q + 1) % poly.size()];
        const double d0 = s * (p0[axis] - bound), d1 = s * (p1[axis] - bound);
        if (d0 <= 0) out.push_back(p0);
        if ((d0 < 0 && d1 > 0) || (d0 > 0 && d1 < 0))
          out.push_back(p0 + (p1 - p0) * (d0 / (d0 - d1)));
      }
      poly = std::move(out);
      if (poly.empty()) return false;
    }
  return true;
}

Vec3d rand_vec(Rng& r, double lo, double hi) {
  return Vec3d(r.uniform(lo, hi), r.uniform(lo, hi), r.uniform(lo, hi));
}

}  // namespace

TEST(TriangleBoxOverlap, InsideAndFarAway) {
  EXPECT_TRUE(overlap_unit({0.2, 0.2, 0.2}, {0.8, 0.3, 0.4}, {0.5, 0.7, 0.6}));
  EXPECT_FALSE(overlap_unit({2.2, 0.2, 0.2}, {2.8, 0.3, 0.4}, {2.5, 0.7, 0.6}));
  // A big triangle whose interior cuts the box though all vertices are far outside.
  EXPECT_TRUE(overlap_unit({-10, -10, 0.5}, {10, -10, 0.5}, {0, 20, 0.5}));
}

TEST(TriangleBoxOverlap, TouchingAFaceCounts) {
  // In the plane z = 1 (the top face), overlapping in x, y.
  EXPECT_TRUE(overlap_unit({0.25, 0.25, 1}, {2, 0.25, 1}, {0.25, 2, 1}));
  EXPECT_FALSE(overlap_unit({0.25, 0.25, 1 + kTiny}, {2, 0.25, 1 + kTiny}, {0.25, 2, 1 + kTiny}));
  // Vertical triangle standing on the face x = 1 from outside.
  EXPECT_TRUE(overlap_unit({1, 0.5, 0.5}, {3, 0.5, 0.25}, {3, 0.5, 0.75}));
  EXPECT_FALSE(overlap_unit({1 + kTiny, 0.5, 0.5}, {3, 0.5, 0.25}, {3, 0.5, 0.75}));
}

TEST(TriangleBoxOverlap, CornerAndEdgeContacts) {
  // Only the vertex (1, 1, 1) touches the corner: the rest has x, y, z > 1.
  EXPECT_TRUE(overlap_unit({1, 1, 1}, {2, 1, 2}, {1, 2, 2}));
  EXPECT_FALSE(overlap_unit({1 + kTiny, 1, 1}, {2 + kTiny, 1, 2}, {1 + kTiny, 2, 2}));
  // Horizontal triangle whose edge lies on x + y = 2: touches the vertical box edge x = y = 1.
  EXPECT_TRUE(overlap_unit({0, 2, 0.5}, {2, 0, 0.5}, {2, 2, 0.5}));
  // Same shape moved to x + y = 2.25: bounding boxes and the plane overlap the box, only the
  // edge-cross-axis test separates.
  EXPECT_FALSE(overlap_unit({0.25, 2, 0.5}, {2, 0.25, 0.5}, {2, 2, 0.5}));
  // An edge pierces the box; no vertex inside.
  EXPECT_TRUE(overlap_unit({-1, 0.5, 0.5}, {2, 0.5, 0.5}, {0.5, 5, 5}));
}

TEST(TriangleBoxOverlap, DegenerateTriangles) {
  // Collinear (a segment) through the box.
  EXPECT_TRUE(overlap_unit({-1, -1, -1}, {2, 2, 2}, {0.5, 0.5, 0.5}));
  // A segment on x + y = 2.25 passing the box edge x = y = 1: separated by an edge axis.
  EXPECT_FALSE(overlap_unit({-1, 3.25, 0.5}, {3.25, -1, 0.5}, {1.125, 1.125, 0.5}));
  // ... and on x + y = 2: touches that edge.
  EXPECT_TRUE(overlap_unit({-1, 3, 0.5}, {3, -1, 0.5}, {1, 1, 0.5}));
  // A point.
  EXPECT_TRUE(overlap_unit({0.3, 0.6, 0.9}, {0.3, 0.6, 0.9}, {0.3, 0.6, 0.9}));
  EXPECT_TRUE(overlap_unit({1, 1, 1}, {1, 1, 1}, {1, 1, 1}));
  EXPECT_FALSE(overlap_unit({1, 1, 1 + kTiny}, {1, 1, 1 + kTiny}, {1, 1, 1 + kTiny}));
}

TEST(TriangleBoxOverlap, AgreesWithPolygonClippingOnRandomTriangles) {
  Rng rng({11, 1});
  const Vec3d lo(0, 0, 0), hi(1, 1, 1), margin = Vec3d::Constant(1e-9);
  int hits = 0, misses = 0;
  for (int n = 0; n < 40000; ++n) {
    Vec3d a, b, c;
    if (n % 3 == 0) {  // large triangles around the box
      a = rand_vec(rng, -1.5, 2.5), b = rand_vec(rng, -1.5, 2.5), c = rand_vec(rng, -1.5, 2.5);
    } else {  // small triangles near the box surface
      const Vec3d m = rand_vec(rng, -0.3, 1.3);
      const double s = n % 3 == 1 ? 0.3 : 0.05;
      a = m + rand_vec(rng, -s, s), b = m + rand_vec(rng, -s, s), c = m + rand_vec(rng, -s, s);
    }
    if (n % 97 == 0) c = a + 0.37 * (b - a);  // some degenerate (collinear) ones
    const bool sat = overlap_unit(a, b, c);
    if (sat) {
      ++hits;
      ASSERT_TRUE(clip_nonempty(a, b, c, lo - margin, hi + margin)) << "triangle " << n;
    } else {
      ++misses;
      ASSERT_FALSE(clip_nonempty(a, b, c, lo + margin, hi - margin))
          << "triangle " << n << ": " << a.transpose() << " | " << b.transpose() << " | "
          << c.transpose();
      // No sampled point of a separated triangle may lie in the box.
      for (int s = 0; s < 20; ++s) {
        double u = rng.uniform(), v = rng.uniform();
        if (u + v > 1) u = 1 - u, v = 1 - v;
        const Vec3d p = a + u * (b - a) + v * (c - a);
        ASSERT_FALSE((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all());
      }
    }
  }
  EXPECT_GT(hits, 5000);
  EXPECT_GT(misses, 5000);
}

namespace {

struct Soup {
  std::vector<Vec3f> v;
  std::vector<Face> f;
  void add(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    const auto n = static_cast<std::uint32_t>(v.size());
    v.push_back(a.cast<float>());
    v.push_back(b.cast<float>());
    v.push_back(c.cast<float>());
    f.push_back({n, n + 1, n + 2});
  }
};

std::vector<std::uint8_t> rasterize_with_threads(const Soup& s, const VoxelGrid& empty_grid,
                                                 int threads) {
  VoxelGrid g = empty_grid;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  rasterize_triangles(s.v, s.f, g);
  omp_set_num_threads(saved);
  return {g.data().begin(), g.data().end()};
}

}  // namespace

TEST(Rasterize, MatchesBruteForceForAnyThreadCount) {
  Rng rng({11, 2});
  // Non-dyadic origin and voxel size, grid partly missed by the triangles.
  const VoxelGrid grid(Vec3d(-0.13, 0.07, -0.21), 0.1, {23, 17, 13});
  Soup s;
  for (int n = 0; n < 400; ++n) {
    const double size = n % 10 == 0 ? 1.5 : (n % 3 == 0 ? 0.3 : 0.08);
    const Vec3d m = rand_vec(rng, -0.5, 2.5);
    s.add(m + rand_vec(rng, -size, size), m + rand_vec(rng, -size, size),
          m + rand_vec(rng, -size, size));
  }
  VoxelGrid ref = grid;
  rasterize_triangles_ref(s.v, s.f, ref);
  const std::vector<std::uint8_t> expected(ref.data().begin(), ref.data().end());
  std::size_t occupied = 0;
  for (auto x : expected) occupied += x;
  EXPECT_GT(occupied, 500u);
  EXPECT_LT(occupied, grid.num_voxels());
  for (int threads : {1, 2, 3, 4}) EXPECT_EQ(rasterize_with_threads(s, grid, threads), expected);
}

TEST(Rasterize, GridAlignedTrianglesMatchBruteForce) {
  // Dyadic voxel size and vertices on voxel corners: many exact face/edge/corner contacts.
  Rng rng({11, 3});
  const VoxelGrid grid(Vec3d(0, 0, 0), 0.25, {12, 10, 9});
  Soup s;
  const auto corner = [&](int range) {
    return Vec3d(0.25 * double(rng.uniform_int(-1, range)),
                 0.25 * double(rng.uniform_int(-1, range)),
                 0.25 * double(rng.uniform_int(-1, range)));
  };
  for (int n = 0; n < 300; ++n) {
    const Vec3d a = corner(12);
    s.add(a, a + corner(3), n % 2 ? a + corner(3) : Vec3d(a.x(), a.y() + 0.5, a.z()));
  }
  VoxelGrid ref = grid;
  rasterize_triangles_ref(s.v, s.f, ref);
  const std::vector<std::uint8_t> expected(ref.data().begin(), ref.data().end());
  for (int threads : {1, 2, 3}) EXPECT_EQ(rasterize_with_threads(s, grid, threads), expected);
}

namespace {

// Closed box [lo, hi] as 12 outward-facing triangles.
Soup box_mesh(const Vec3d& lo, const Vec3d& hi) {
  Soup s;
  const auto p = [&](int x, int y, int z) {
    return Vec3d(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z());
  };
  const int quads[6][4][3] = {
      {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}, {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
      {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}}, {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}},
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}}, {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}};
  for (const auto& q : quads) {
    const Vec3d a = p(q[0][0], q[0][1], q[0][2]), b = p(q[1][0], q[1][1], q[1][2]),
                c = p(q[2][0], q[2][1], q[2][2]), d = p(q[3][0], q[3][1], q[3][2]);
    s.add(a, b, c);
    s.add(a, c, d);
  }
  return s;
}

// Lengths of the runs of occupied voxels along x in row (j, k).
std::vector<int> runs_along_x(const VoxelGrid& g, int j, int k) {
  std::vector<int> runs;
  int run = 0;
  for (int i = 0; i < g.nx(); ++i) {
    if (g.occupied(i, j, k)) {
      ++run;
    } else if (run) {
      runs.push_back(run);
      run = 0;
    }
  }
  if (run) runs.push_back(run);
  return runs;
}

void check_shell(const Vec3d& lo, const Vec3d& hi, double h, int expected_thickness) {
  VoxelGrid g(Vec3d(0, 0, 0), h,
              {int(std::lround(2.0 / h)), int(std::lround(2.0 / h)), int(std::lround(2.0 / h))});
  const Soup s = box_mesh(lo, hi);
  rasterize_triangles(s.v, s.f, g);
  // Every voxel is occupied iff its box meets the box surface: occupied voxels touch the
  // closed box and are not strictly inside it (shrunk by a voxel).
  const Vec3d ulo = lo / h, uhi = hi / h;
  std::size_t interior_free = 0;
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const Vec3d vlo(i, j, k), vhi(i + 1, j + 1, k + 1);
        const bool touches =
            (vhi.array() >= ulo.array()).all() && (vlo.array() <= uhi.array()).all();
        const bool strictly_inside =
            (vlo.array() > ulo.array()).all() && (vhi.array() < uhi.array()).all();
        ASSERT_EQ(g.occupied(i, j, k), touches && !strictly_inside) << i << " " << j << " " << k;
        interior_free += strictly_inside;
      }
  EXPECT_GT(interior_free, 0u);  // hollow
  // A row through the middle crosses two walls, each expected_thickness voxels thick.
  const int jm = int((lo.y() + hi.y()) / 2 / h), km = int((lo.z() + hi.z()) / 2 / h);
  EXPECT_EQ(runs_along_x(g, jm, km), std::vector<int>({expected_thickness, expected_thickness}));
}

}  // namespace

TEST(Rasterize, ClosedBoxGivesOneVoxelShellOffGrid) {
  check_shell(Vec3d(0.33, 0.41, 0.29), Vec3d(1.52, 1.27, 1.61), 0.05, 1);
}

TEST(Rasterize, ClosedBoxGivesTwoVoxelShellOnVoxelFaces) {
  // Faces exactly on voxel faces (dyadic): the voxels on both sides touch them.
  check_shell(Vec3d(0.375, 0.5, 0.25), Vec3d(1.5, 1.25, 1.625), 0.0625, 2);
}

TEST(Rasterize, RejectsBadFaces) {
  VoxelGrid g(Vec3d(0, 0, 0), 0.1, {4, 4, 4});
  std::vector<Vec3f> v{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  std::vector<Face> f{{0, 1, 3}};
  EXPECT_THROW(rasterize_triangles(v, f, g), Error);
  f = {{0, 1, 2}};
  v[1].x() = std::nanf("");
  EXPECT_THROW(rasterize_triangles(v, f, g), Error);
}
