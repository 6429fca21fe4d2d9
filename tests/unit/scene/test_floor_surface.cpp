// The floor surface (scene/floor_surface.hpp) and its height map (geometry/height_map.hpp):
// bilinear queries against known answers, and the map of constructed warped and stepped floors
// (with a floor-labelled box, walls, a hole and steep or high floor faces) against a brute-force
// maximum over every floor face.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/geometry/height_map.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/floor_surface.hpp"

using namespace mogras;
using namespace mogras::scene;

namespace {

void add_tri(Scene& s, const Vec3d& a, const Vec3d& b, const Vec3d& c, Label l) {
  const auto n = static_cast<std::uint32_t>(s.mesh.vertices.size());
  for (const Vec3d* p : {&a, &b, &c}) s.mesh.vertices.push_back(p->cast<float>());
  s.labels.insert(s.labels.end(), {l, l, l});
  s.mesh.faces.push_back({n, n + 1, n + 2});
}

double warp(double x, double y) {
  return 0.008 * std::sin(2.1 * x) * std::cos(1.7 * y) - 0.003;
}

// A 3 x 2 m warped floor of 0.1 m quads (cut diagonally), a hole [1.2, 1.5] x [0.8, 1.1], a
// floor-labelled 5 cm box on [2.0, 2.3] x [0.4, 0.7] (top and sides), a wall, a floor-labelled
// ramp too steep (normal z 0.3) and a floor-labelled tray 0.2 m high (both ignored).
Scene warped_room() {
  Scene s;
  s.id = "warped";
  const double c = 0.1;
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 30; ++i) {
      const double x = i * c, y = j * c;
      if (x >= 1.2 - 1e-9 && x < 1.5 - 1e-9 && y >= 0.8 - 1e-9 && y < 1.1 - 1e-9) continue;
      const Vec3d a(x, y, warp(x, y)), b(x + c, y, warp(x + c, y)),
          d(x + c, y + c, warp(x + c, y + c)), e(x, y + c, warp(x, y + c));
      add_tri(s, a, b, d, nyu40::floor);
      add_tri(s, a, d, e, nyu40::floor);
    }
  // The box: top at 0.05, four vertical sides.
  const double x0 = 2.0, x1 = 2.3, y0 = 0.4, y1 = 0.7, t = 0.05;
  add_tri(s, {x0, y0, t}, {x1, y0, t}, {x1, y1, t}, nyu40::floor);
  add_tri(s, {x0, y0, t}, {x1, y1, t}, {x0, y1, t}, nyu40::floor);
  add_tri(s, {x0, y0, 0}, {x1, y0, 0}, {x1, y0, t}, nyu40::floor);
  add_tri(s, {x0, y1, 0}, {x1, y1, t}, {x1, y1, 0}, nyu40::floor);
  // Wall (not floor), a steep floor-labelled ramp and a high floor-labelled tray.
  add_tri(s, {0, 0, 0}, {3, 0, 0}, {3, 0, 2.5}, nyu40::wall);
  add_tri(s, {0.2, 1.5, 0}, {0.5, 1.5, 0.0}, {0.5, 1.53, 0.095}, nyu40::floor);
  add_tri(s, {0.6, 0.3, 0.2}, {0.9, 0.3, 0.2}, {0.9, 0.6, 0.2}, nyu40::floor);
  return s;
}

}  // namespace

TEST(HeightMap, BilinearKnownAnswers) {
  // h = 0.01 + 0.02 x - 0.03 y at the samples: bilinear reproduces it exactly inside.
  const int nx = 6, ny = 5;
  const double h = 0.1;
  const Vec2d o(-0.2, 0.3);
  std::vector<float> s;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Vec2d p = o + h * Vec2d(i + 0.5, j + 0.5);
      s.push_back(float(0.01 + 0.02 * p.x() - 0.03 * p.y()));
    }
  const geometry::HeightMap m(o, h, nx, ny, s);
  EXPECT_EQ(m.known_samples, std::size_t(nx * ny));
  Rng rng(7);
  for (int k = 0; k < 200; ++k) {
    const double x = o.x() + h * (0.5 + rng.uniform() * (nx - 1));
    const double y = o.y() + h * (0.5 + rng.uniform() * (ny - 1));
    Vec2d g;
    EXPECT_NEAR(m.height(x, y, g), 0.01 + 0.02 * x - 0.03 * y, 1e-7);
    EXPECT_NEAR(g.x(), 0.02, 1e-5);
    EXPECT_NEAR(g.y(), -0.03, 1e-5);
    EXPECT_TRUE(m.known(x, y));
  }
  // Exact at a sample point; outside the grid the fallback 0 blends in.
  const Vec2d p = m.sample_point(2, 3);
  EXPECT_DOUBLE_EQ(m.height(p.x(), p.y()), double(m.sample(2, 3)));
  EXPECT_EQ(m.height(10, 10), 0.0);
  EXPECT_FALSE(m.known(o.x(), o.y()));  // the corner query reads samples outside
  // An unknown sample counts as 0 and makes the queries next to it unknown.
  s[std::size_t(2 + nx * 2)] = std::nanf("");
  const geometry::HeightMap u(o, h, nx, ny, s);
  const Vec2d q = u.sample_point(2, 2);
  EXPECT_NEAR(u.height(q.x(), q.y()), 0.0, 1e-12);  // not the -5.5 mm it had
  EXPECT_FALSE(u.known(q.x() + 0.01, q.y() + 0.01));
  EXPECT_TRUE(u.known(u.sample_point(4, 3).x() + 0.01, u.sample_point(4, 3).y() + 0.01));
  // Gradient against central differences inside a patch.
  const double x = q.x() + 0.031, y = q.y() + 0.047, e = 1e-6;
  Vec2d g;
  u.height(x, y, g);
  EXPECT_NEAR(g.x(), (u.height(x + e, y) - u.height(x - e, y)) / (2 * e), 1e-5);
  EXPECT_NEAR(g.y(), (u.height(x, y + e) - u.height(x, y - e)) / (2 * e), 1e-5);
  // The empty map is the plane.
  const geometry::HeightMap plane;
  EXPECT_EQ(plane.height(1, 2), 0.0);
  EXPECT_FALSE(plane.known(1, 2));
  EXPECT_THROW(geometry::HeightMap(o, 0.0, 1, 1, {0.f}), Error);
  EXPECT_THROW(geometry::HeightMap(o, h, 2, 2, {0.f}), Error);
}

TEST(HeightMap, PaddedLookupEqualsTheSampleByReference) {
  // The padded fast path against a reference from sample() alone: bit for bit, on a map with
  // unknown samples, at points inside, on the border, just outside and far outside.
  const int nx = 7, ny = 4;
  const double h = 0.05;
  const Vec2d o(1.3, -0.4);
  Rng rng(11);
  std::vector<float> s(std::size_t(nx * ny));
  for (auto& v : s) v = rng.uniform() < 0.2 ? std::nanf("") : float(rng.uniform(-0.02, 0.03));
  const geometry::HeightMap m(o, h, nx, ny, s);
  const auto ref = [&](double x, double y) {
    const double gx = (x - o.x()) * (1.0 / h) - 0.5, gy = (y - o.y()) * (1.0 / h) - 0.5;
    const double fx = std::floor(gx), fy = std::floor(gy), u = gx - fx, v = gy - fy;
    const auto val = [&](double i, double j) {
      if (std::abs(i) > 1e6 || std::abs(j) > 1e6) return 0.0;
      const float f = m.sample(int(i), int(j));
      return std::isnan(f) ? 0.0 : double(f);
    };
    const double a = val(fx, fy), b = val(fx + 1, fy), c = val(fx, fy + 1), d = val(fx + 1, fy + 1);
    return (a * (1 - u) + b * u) * (1 - v) + (c * (1 - u) + d * u) * v;
  };
  for (int k = 0; k < 5000; ++k) {
    const double span = k % 3 == 0 ? 3.0 : 1.3;  // a third far outside the grid
    const double x = o.x() + nx * h * rng.uniform(-span + 1, span);
    const double y = o.y() + ny * h * rng.uniform(-span + 1, span);
    Vec2d g;
    ASSERT_EQ(m.height(x, y), ref(x, y)) << x << " " << y;
    ASSERT_EQ(m.height(x, y, g), ref(x, y)) << x << " " << y;
  }
  EXPECT_EQ(m.height(1e30, -1e30), 0.0);
}

TEST(HeightMap, MaxHeightBoundsEveryQueryAndIsReached) {
  // max_height is the largest known sample (or 0, the height of unknown samples and of points
  // outside): reached at that sample's point, never exceeded (beyond 1e-12 (1 + |max|)) by a
  // query anywhere; on a map of negative heights it is 0.
  Rng rng(5);
  const Vec2d o(-0.3, 0.2);
  const double h = 0.04;
  for (const double shift : {0.0, -0.5}) {
    std::vector<float> s(9 * 6);
    for (auto& v : s)
      v = rng.uniform() < 0.15 ? std::nanf("") : float(shift + rng.uniform(-0.03, 0.04));
    const geometry::HeightMap m(o, h, 9, 6, s);
    float top = 0.0f;
    int at = -1;
    for (int k = 0; k < int(s.size()); ++k)
      if (s[std::size_t(k)] > top) top = s[std::size_t(at = k)];
    EXPECT_EQ(m.max_height(), double(top));
    if (at >= 0) {
      const Vec2d p = m.sample_point(at % 9, at / 9);
      EXPECT_NEAR(m.height(p.x(), p.y()), m.max_height(), 1e-12);
    } else {
      EXPECT_EQ(m.max_height(), 0.0);  // every sample below 0 or unknown
    }
    double highest = -1.0;
    for (int k = 0; k < 20000; ++k) {
      const double x = o.x() + 9 * h * rng.uniform(-0.2, 1.2);
      const double y = o.y() + 6 * h * rng.uniform(-0.2, 1.2);
      highest = std::max(highest, m.height(x, y));
    }
    EXPECT_LE(highest, m.max_height() + 1e-12 * (1.0 + std::abs(m.max_height())));
    EXPECT_GT(highest, m.max_height() - 0.03);  // the bound is reached, not merely held
  }
  EXPECT_EQ(geometry::HeightMap().max_height(), 0.0);
}

TEST(FloorSurface, MeasuredSamplesMatchBruteForce) {
  const Scene s = warped_room();
  FloorSurfaceOptions o;
  o.fill_radius = 0;  // measured samples only
  const geometry::HeightMap m = build_floor_surface(s, o);
  ASSERT_FALSE(m.empty());
  EXPECT_NEAR(m.cell_size(), 0.02, 1e-15);
  int measured = 0, box = 0, hole = 0;
  for (int j = 0; j < m.ny(); ++j)
    for (int i = 0; i < m.nx(); ++i) {
      const Vec2d p = m.sample_point(i, j);
      const double ref = floor_surface_height_ref(s, p.x(), p.y(), o);
      const float v = m.sample(i, j);
      if (std::isnan(ref)) {
        EXPECT_TRUE(std::isnan(v)) << i << " " << j;
        if (p.x() > 1.2 && p.x() < 1.5 && p.y() > 0.8 && p.y() < 1.1) ++hole;
        continue;
      }
      ASSERT_FALSE(std::isnan(v)) << i << " " << j;
      EXPECT_NEAR(v, ref, 1e-6) << i << " " << j;
      ++measured;
      const bool on_box = p.x() > 2.0 && p.x() < 2.3 && p.y() > 0.4 && p.y() < 0.7;
      if (on_box) {
        EXPECT_NEAR(v, 0.05, 1e-6);  // the clutter's top, not the floor below it
        ++box;
      } else {
        EXPECT_NEAR(v, warp(p.x(), p.y()), 0.0011);  // planar patches of a smooth warp
      }
    }
  EXPECT_GT(measured, 13000);
  EXPECT_EQ(box, 15 * 15);
  EXPECT_EQ(hole, 15 * 15);
  // Between samples: bilinear, continuous; the steep ramp and the high tray are ignored.
  EXPECT_NEAR(m.height(0.35, 1.515), warp(0.35, 1.515), 0.002);
  EXPECT_NEAR(m.height(0.8, 0.4), warp(0.8, 0.4), 0.002);
}

TEST(FloorSurface, HolesFilledWithinTheRadiusOnly) {
  const Scene s = warped_room();
  FloorSurfaceOptions o;
  o.fill_radius = 0.1;  // 5 passes: the 0.3 m hole's centre (7 cells in) stays unknown
  const geometry::HeightMap m = build_floor_surface(s, o);
  int filled = 0, unknown = 0;
  for (int j = 0; j < m.ny(); ++j)
    for (int i = 0; i < m.nx(); ++i) {
      const Vec2d p = m.sample_point(i, j);
      if (!(p.x() > 1.2 && p.x() < 1.5 && p.y() > 0.8 && p.y() < 1.1)) continue;
      const float v = m.sample(i, j);
      const double edge = std::min({p.x() - 1.2, 1.5 - p.x(), p.y() - 0.8, 1.1 - p.y()});
      if (edge < 0.1 - 1e-9) {
        ASSERT_FALSE(std::isnan(v)) << p.transpose();
        EXPECT_NEAR(v, warp(p.x(), p.y()), 0.004);  // the mean of measured neighbours
        ++filled;
      } else {
        EXPECT_TRUE(std::isnan(v)) << p.transpose();
        ++unknown;
      }
    }
  EXPECT_EQ(filled + unknown, 15 * 15);
  EXPECT_EQ(unknown, 5 * 5);
  // The default radius fills the whole hole; disabled gives the plane.
  const geometry::HeightMap full = build_floor_surface(s);
  EXPECT_TRUE(full.known(1.35, 0.95));
  FloorSurfaceOptions off;
  off.enabled = false;
  EXPECT_TRUE(build_floor_surface(s, off).empty());
}

TEST(FloorSurface, BuiltWithTheCollisionFieldsAndValidated) {
  const Scene s = warped_room();
  CollisionOptions co;
  co.voxel_size = 0.05;
  const CollisionFields f = build_collision_fields(s, co);
  EXPECT_FALSE(f.floor_surface.empty());
  EXPECT_EQ(&f.placement_floor(), &f.floor_surface);
  co.floor_surface.placement = false;
  const CollisionFields g = build_collision_fields(s, co);
  EXPECT_FALSE(g.floor_surface.empty());
  EXPECT_TRUE(g.placement_floor().empty());
  FloorSurfaceOptions bad;
  bad.cell_size = 0;
  EXPECT_THROW(validate(bad), ConfigError);
  bad = {};
  bad.min_normal_z = 1.5;
  EXPECT_THROW(validate(bad), ConfigError);
  bad = {};
  bad.fill_radius = -1;
  EXPECT_THROW(validate(bad), ConfigError);
  Scene wrong = s;
  wrong.labels.pop_back();
  EXPECT_THROW(build_floor_surface(wrong), InputError);
}
