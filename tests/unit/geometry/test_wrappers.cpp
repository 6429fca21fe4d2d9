// Embree (RayCaster) and CGAL (MeshPredicates) wrappers: known answers on a cube and a sphere,
// batched vs single queries, Voronoi-region closest point vs a brute-force reference, and the
// two libraries cross-checked against each other.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/geometry/ray_caster.hpp"

using namespace mogras;
using namespace mogras::geometry;

namespace {

/// Axis-aligned box [lo, hi], 12 triangles, counter-clockwise seen from outside.
void add_box(TriMesh& m, const Vec3d& lo, const Vec3d& hi) {
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(Vec3f(float(i & 1 ? hi.x() : lo.x()), float(i & 2 ? hi.y() : lo.y()),
                                  float(i & 4 ? hi.z() : lo.z())));
  // Quads (a, b, c, d) counter-clockwise from outside; vertex i has bits x=1, y=2, z=4.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.push_back({base + q[0], base + q[1], base + q[2]});
    m.faces.push_back({base + q[0], base + q[2], base + q[3]});
  }
}

TriMesh unit_cube() {
  TriMesh m;
  add_box(m, Vec3d::Zero(), Vec3d::Ones());
  return m;
}

/// Icosphere of radius r centred at c, `levels` midpoint subdivisions.
TriMesh sphere(double r, int levels, const Vec3d& c = Vec3d::Zero()) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                          {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                          {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Face> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                         {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                         {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                         {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const auto id = static_cast<std::uint32_t>(v.size() - 1);
      mid.emplace(key, id);
      return id;
    };
    std::vector<Face> g;
    for (const auto& x : f) {
      const auto a = midpoint(x[0], x[1]), b = midpoint(x[1], x[2]), d = midpoint(x[2], x[0]);
      g.push_back({x[0], a, d});
      g.push_back({x[1], b, a});
      g.push_back({x[2], d, b});
      g.push_back({a, b, d});
    }
    f = std::move(g);
  }
  TriMesh m;
  for (const auto& p : v) m.vertices.push_back((c + r * p).cast<float>());
  m.faces = f;
  return m;
}

Vec3d vtx(const TriMesh& m, std::uint32_t f, int k) {
  return m.vertices[m.faces[f][k]].cast<double>();
}

Vec3d random_unit(Rng& rng) {
  Vec3d d(rng.normal(), rng.normal(), rng.normal());
  return d.normalized();
}

/// Reference closest distance to a triangle: the plane projection when it falls inside,
/// else the best of the three edges (each a clamped segment projection).
double reference_triangle_distance(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  auto seg = [&](const Vec3d& s, const Vec3d& e) {
    const double tt = std::clamp((p - s).dot(e - s) / (e - s).squaredNorm(), 0.0, 1.0);
    return (p - (s + tt * (e - s))).norm();
  };
  double best = std::min({seg(a, b), seg(b, c), seg(c, a)});
  const Vec3d n = (b - a).cross(c - a).normalized();
  const Vec3d q = p - n.dot(p - a) * n;
  const bool in = n.dot((b - a).cross(q - a)) >= 0 && n.dot((c - b).cross(q - b)) >= 0 &&
                  n.dot((a - c).cross(q - c)) >= 0;
  if (in) best = std::min(best, (p - q).norm());
  return best;
}

double brute_mesh_distance(const TriMesh& m, const Vec3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t f = 0; f < m.faces.size(); ++f)
    best = std::min(best, reference_triangle_distance(p, vtx(m, f, 0), vtx(m, f, 1), vtx(m, f, 2)));
  return best;
}

/// Divergence-theorem volume of a closed, outward-oriented mesh.
double reference_volume(const TriMesh& m) {
  double v = 0;
  for (std::uint32_t f = 0; f < m.faces.size(); ++f)
    v += vtx(m, f, 0).dot(vtx(m, f, 1).cross(vtx(m, f, 2))) / 6.0;
  return v;
}

}  // namespace

// ---------------------------------------------------------------------------- RayCaster

TEST(RayCaster, CubeKnownDistancesAndNormals) {
  const TriMesh cube = unit_cube();
  const RayCaster rc(cube);
  EXPECT_EQ(rc.num_faces(), 12u);
  struct Case {
    Vec3d o, d;
    double t;
    Vec3d n;
  };
  const std::vector<Case> cases = {
      {{0.3, 0.6, -1.0}, {0, 0, 1}, 1.0, {0, 0, -1}},    // from below, bottom face
      {{0.3, 0.6, 3.0}, {0, 0, -1}, 2.0, {0, 0, 1}},     // from above, top face
      {{0.5, 0.5, 0.5}, {1, 0, 0}, 0.5, {1, 0, 0}},      // from inside, +X face
      {{0.2, 0.7, 0.4}, {0, -1, 0}, 0.7, {0, -1, 0}},    // from inside, -Y face
      {{-2.0, 0.25, 0.75}, {1, 0, 0}, 2.0, {-1, 0, 0}},  // from outside, -X face
      {{0.3, 0.6, -1.0}, {0, 0, 2}, 0.5, {0, 0, -1}},    // non-unit direction: t in |d| units
  };
  for (const auto& c : cases) {
    Ray r;
    r.origin = c.o;
    r.direction = c.d;
    const RayHit h = rc.intersect(r);
    ASSERT_TRUE(h.hit) << c.o.transpose();
    EXPECT_NEAR(h.t, c.t, 1e-6);
    EXPECT_NEAR((h.normal - c.n).norm(), 0.0, 1e-9) << h.normal.transpose();
    ASSERT_LT(h.face, cube.faces.size());
    // The barycentrics reproduce the hit point on the reported face.
    const Vec3d p = (1 - h.u - h.v) * vtx(cube, h.face, 0) + h.u * vtx(cube, h.face, 1) +
                    h.v * vtx(cube, h.face, 2);
    EXPECT_NEAR((p - (c.o + h.t * c.d)).norm(), 0.0, 1e-5);
    EXPECT_TRUE(rc.occluded(r));
  }
  // Misses: beside the cube, pointing away, and stopped short by tfar.
  Ray beside{{2, 2, -1}, {0, 0, 1}};
  Ray away{{0.5, 0.5, -1}, {0, 0, -1}};
  Ray short_ray{{0.5, 0.5, -1}, {0, 0, 1}, 0.0, 0.9};
  Ray after{{0.5, 0.5, -1}, {0, 0, 1}, 2.5, 10.0};  // starts past the top face
  for (const Ray& r : {beside, away, short_ray, after}) {
    EXPECT_FALSE(rc.intersect(r).hit);
    EXPECT_FALSE(rc.occluded(r));
  }
  // tnear past the first face: the second face is hit.
  Ray through{{0.5, 0.5, -1}, {0, 0, 1}, 1.5, 10.0};
  EXPECT_NEAR(rc.intersect(through).t, 2.0, 1e-6);
}

TEST(RayCaster, RejectsBadRaysAndMeshes) {
  const RayCaster rc(unit_cube());
  EXPECT_THROW(rc.intersect(Ray{{0, 0, 0}, {0, 0, 0}}), Error);
  EXPECT_THROW(rc.intersect(Ray{{NAN, 0, 0}, {1, 0, 0}}), Error);
  // A bad ray inside a batch is reported, not lost inside the parallel region.
  std::vector<Ray> batch(600);
  batch[450].direction = Vec3d::Zero();
  EXPECT_THROW(rc.intersect(batch), Error);
  EXPECT_THROW(rc.occluded(batch), Error);
  TriMesh bad = unit_cube();
  bad.faces.push_back({0, 1, 99});
  EXPECT_THROW(RayCaster{bad}, InputError);
  // An empty mesh is valid and hits nothing.
  const RayCaster empty{TriMesh{}};
  EXPECT_FALSE(empty.intersect(Ray{}).hit);
  EXPECT_EQ(empty.closest_point(Vec3d::Zero()).face, kNoFace);
}

TEST(RayCaster, AnyWithinAgreesWithTheClosestPoint) {
  // Random points and radii, many within 1e-4 of the exact distance: any_within(p, r) is
  // closest_point(p).distance <= r, every time; the empty mesh has nothing within any radius.
  const TriMesh mesh = sphere(1.0, 3);
  const RayCaster rc(mesh);
  Rng rng({11, 2});
  int mismatches = 0;
  for (int n = 0; n < 4000; ++n) {
    const Vec3d p(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
    const double d = rc.closest_point(p).distance;
    const double r = n % 2 ? d + rng.uniform(-1e-4, 1e-4) : rng.uniform(0.0, 2.0);
    mismatches += rc.any_within(p, r) != (d <= r);
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_TRUE(rc.any_within(Vec3d(0, 0, 1), 0.0) ==
              (rc.closest_point(Vec3d(0, 0, 1)).distance <= 0.0));
  EXPECT_FALSE(RayCaster(TriMesh{}).any_within(Vec3d::Zero(), 1e9));
  EXPECT_THROW((void)rc.any_within(Vec3d::Zero(), -1.0), Error);
}

TEST(RayCaster, PointQueriesAllowForTheQueryPointsFloatRounding) {
  // Embree searches around the query point rounded to float, in float arithmetic. Far from the
  // origin the rounding moves it by up to half a float ulp (3e-5 m at 1 km): a face within the
  // radius of the exact point, by far less than that, must still be found by any_within and
  // closest_point, at any distance from the origin.
  for (const float x0 : {1.0f, 37.0f, 1000.0f, 30000.0f}) {
    TriMesh m;
    m.vertices = {Vec3f(x0, -1, -1), Vec3f(x0, 1, -1), Vec3f(x0, 0, 1)};  // the plane x = x0
    m.faces = {{0, 1, 2}};
    // Small faces elsewhere, so that the face lies in a leaf of a tree with inner nodes.
    for (int k = 0; k < 400; ++k) {
      const auto i = static_cast<std::uint32_t>(m.vertices.size());
      const float y = -50.0f + 0.25f * float(k);
      for (const float z : {5.0f, 5.01f, 5.02f}) m.vertices.emplace_back(x0 - 3.0f, y, z);
      m.faces.push_back({i, i + 1, i + 2});
    }
    const RayCaster rc(m);
    const double ulp = std::ldexp(1.0, std::ilogb(x0) - 23);
    int checked = 0;
    for (int k = 1; k < 400; ++k) {
      // p a little beyond the plane, its float rounding farther still.
      const double px = double(x0) + 0.01 + ulp * 0.013 * k;
      const double moved = double(static_cast<float>(px)) - px;
      if (moved < 0.2 * ulp) continue;
      ++checked;
      const Vec3d p(px, 0.1, 0.0);
      const double d = px - double(x0);
      const Vec3d a(x0, -1, -1), b(x0, 1, -1), c(x0, 0, 1);
      ASSERT_EQ(closest_point_on_triangle(p, a, b, c).distance, d);
      const double r = d * (1 + 1e-12);  // within, by far less than the rounding
      EXPECT_TRUE(rc.any_within(p, r)) << "x0 " << x0 << " p.x " << px;
      EXPECT_EQ(rc.closest_point(p, r).distance, d) << "x0 " << x0 << " p.x " << px;
      EXPECT_FALSE(rc.any_within(p, d * (1 - 1e-12))) << "x0 " << x0 << " p.x " << px;
    }
    EXPECT_GT(checked, 20) << x0;
  }
}

TEST(RayCaster, BatchedEqualsSingle) {
  const TriMesh mesh = sphere(1.0, 3);
  const RayCaster rc(mesh);
  Rng rng({11, 1});
  std::vector<Ray> rays(3000);
  for (auto& r : rays) {
    r.origin = Vec3d(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
    r.direction = random_unit(rng) * rng.uniform(0.5, 2.0);
    r.tfar = rng.uniform(0.5, 5.0);
  }
  const auto batch = rc.intersect(rays);
  const auto occ = rc.occluded(rays);
  ASSERT_EQ(batch.size(), rays.size());
  ASSERT_EQ(occ.size(), rays.size());
  int hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const RayHit s = rc.intersect(rays[i]);
    ASSERT_EQ(s.hit, batch[i].hit) << i;
    EXPECT_EQ(occ[i] != 0, s.hit) << i;
    EXPECT_EQ(rc.occluded(rays[i]), s.hit) << i;
    if (!s.hit) continue;
    ++hits;
    EXPECT_EQ(s.face, batch[i].face);
    EXPECT_NEAR(s.t, batch[i].t, 1e-5);
    EXPECT_NEAR(s.u, batch[i].u, 1e-5);
    EXPECT_NEAR(s.v, batch[i].v, 1e-5);
    // The hit point lies on the unit sphere's polyhedral approximation.
    const double rad = (rays[i].origin + s.t * rays[i].direction).norm();
    EXPECT_GT(rad, 0.98);
    EXPECT_LT(rad, 1.0 + 1e-5);
  }
  EXPECT_GT(hits, 300);  // the sample exercises both hits and misses
  EXPECT_LT(hits, 2900);
}

TEST(ClosestPointOnTriangle, RegionsMatchBruteForce) {
  const Vec3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  // Vertex, edge and face regions with known answers.
  auto cp = closest_point_on_triangle({-1, -1, 0.5}, a, b, c);
  EXPECT_NEAR((cp.barycentric - Vec3d(1, 0, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR(cp.distance, std::sqrt(2.25), 1e-12);
  cp = closest_point_on_triangle({2, -0.5, 0}, a, b, c);
  EXPECT_NEAR((cp.point - b).norm(), 0, 1e-15);
  cp = closest_point_on_triangle({0.5, -2, 1}, a, b, c);  // edge ab
  EXPECT_NEAR((cp.point - Vec3d(0.5, 0, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR(cp.barycentric[2], 0, 1e-15);
  cp = closest_point_on_triangle({1, 1, 0}, a, b, c);  // edge bc
  EXPECT_NEAR((cp.point - Vec3d(0.5, 0.5, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR(cp.barycentric[0], 0, 1e-15);
  cp = closest_point_on_triangle({0.2, 0.3, -0.7}, a, b, c);  // face
  EXPECT_NEAR((cp.point - Vec3d(0.2, 0.3, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR(cp.distance, 0.7, 1e-15);
  EXPECT_NEAR((cp.barycentric - Vec3d(0.5, 0.2, 0.3)).norm(), 0, 1e-15);

  // Random triangles and points: the same distance as the brute-force reference, and the
  // barycentrics reproduce the point.
  Rng rng({11, 2});
  int region_count[3] = {0, 0, 0};  // points landing on a vertex, an edge, the interior
  for (int i = 0; i < 20000; ++i) {
    const Vec3d ta = random_unit(rng), tb = random_unit(rng), tc = random_unit(rng);
    const Vec3d p = 2.0 * Vec3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const auto r = closest_point_on_triangle(p, ta, tb, tc);
    ASSERT_NEAR(r.distance, reference_triangle_distance(p, ta, tb, tc), 1e-12) << i;
    EXPECT_NEAR(r.barycentric.sum(), 1.0, 1e-12);
    EXPECT_GE(r.barycentric.minCoeff(), -1e-12);
    const Vec3d q = r.barycentric[0] * ta + r.barycentric[1] * tb + r.barycentric[2] * tc;
    EXPECT_NEAR((q - r.point).norm(), 0.0, 1e-12);
    const int zeros = (r.barycentric.array() < 1e-12).count();
    ++region_count[std::min(2, 2 - zeros)];
  }
  for (int k = 0; k < 3; ++k) EXPECT_GT(region_count[k], 500) << k;  // all regions reached
}

TEST(ClosestPointOnTriangle, DegenerateTriangles) {
  const Vec3d a(0, 0, 0), b(1, 0, 0), c(2, 0, 0);  // collinear
  auto r = closest_point_on_triangle({1.5, 1, 0}, a, b, c);
  EXPECT_NEAR((r.point - Vec3d(1.5, 0, 0)).norm(), 0, 1e-14);
  EXPECT_NEAR(r.distance, 1.0, 1e-14);
  r = closest_point_on_triangle({3, 0, 1}, a, b, c);
  EXPECT_NEAR((r.point - c).norm(), 0, 1e-14);
  r = closest_point_on_triangle({0, 0, 2}, a, a, a);  // a point
  EXPECT_NEAR(r.distance, 2.0, 1e-14);
  EXPECT_TRUE(r.barycentric.allFinite());
}

TEST(RayCaster, ClosestPointMatchesBruteForce) {
  const TriMesh mesh = sphere(1.0, 2, Vec3d(0.1, -0.2, 0.3));
  const RayCaster rc(mesh);
  Rng rng({11, 3});
  std::vector<Vec3d> pts(500);
  for (auto& p : pts) p = Vec3d(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
  for (const auto& p : pts) {
    const ClosestPoint c = rc.closest_point(p);
    ASSERT_LT(c.face, mesh.faces.size());
    EXPECT_NEAR(c.distance, brute_mesh_distance(mesh, p), 1e-12);
    EXPECT_NEAR((c.point - p).norm(), c.distance, 1e-12);
    const Vec3d q = c.barycentric[0] * vtx(mesh, c.face, 0) +
                    c.barycentric[1] * vtx(mesh, c.face, 1) +
                    c.barycentric[2] * vtx(mesh, c.face, 2);
    EXPECT_NEAR((q - c.point).norm(), 0, 1e-12);
    // A search radius below the distance finds nothing; above it finds the same point.
    EXPECT_EQ(rc.closest_point(p, 0.9 * c.distance).face, kNoFace);
    EXPECT_NEAR(rc.closest_point(p, 1.1 * c.distance + 1e-9).distance, c.distance, 1e-12);
  }
}

TEST(RayCaster, InsideClosedSphereAndThreadSafety) {
  const TriMesh mesh = sphere(1.0, 3);
  const RayCaster rc(mesh);
  Rng rng({11, 4});
  std::vector<Vec3d> pts(2000);
  std::vector<int> expect(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const bool in = i % 2 == 0;
    pts[i] = random_unit(rng) * (in ? rng.uniform(0.0, 0.97) : rng.uniform(1.001, 3.0));
    expect[i] = in;
  }
  // Also points on the rays through the mesh's first vertices, slightly in and out.
  for (std::size_t v = 0; v < 12; ++v) {
    const Vec3d d = mesh.vertices[v].cast<double>();
    pts.push_back(0.9 * d);
    expect.push_back(1);
    pts.push_back(1.1 * d);
    expect.push_back(0);
  }
  std::vector<int> got(pts.size()), got_par(pts.size());
  std::vector<double> dist(pts.size()), dist_par(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    got[i] = rc.inside(pts[i]);
    dist[i] = rc.closest_point(pts[i]).distance;
  }
  const auto n = static_cast<std::ptrdiff_t>(pts.size());
#pragma omp parallel for schedule(dynamic, 7) num_threads(4)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    got_par[i] = rc.inside(pts[i]);
    dist_par[i] = rc.closest_point(pts[i]).distance;
  }
  EXPECT_EQ(got, expect);
  EXPECT_EQ(got_par, got);
  EXPECT_EQ(dist_par, dist);
  // Cube: parity from a grid that includes points on the cube's mid-planes.
  const RayCaster cube(unit_cube());
  EXPECT_TRUE(cube.inside({0.5, 0.5, 0.5}));
  EXPECT_TRUE(cube.inside({0.01, 0.99, 0.5}));
  EXPECT_FALSE(cube.inside({1.01, 0.5, 0.5}));
  EXPECT_FALSE(cube.inside({-3, -3, -3}));
  Ray up{{0.5, 0.5, -1}, {0, 0, 1}};
  EXPECT_EQ(cube.count_crossings(up), 2);  // along the diagonal edges of both faces
  Ray diag{{-1, -1, -1}, {1, 1, 1}};       // through two opposite corners
  EXPECT_EQ(cube.count_crossings(diag), 2);
}

// ---------------------------------------------------------------------- MeshPredicates

TEST(MeshPredicates, CubeIsClosedManifoldVolumeOne) {
  const MeshPredicates mp(unit_cube());
  EXPECT_TRUE(mp.is_closed());
  EXPECT_TRUE(mp.is_polygon_mesh());
  EXPECT_TRUE(mp.is_manifold());
  EXPECT_FALSE(mp.has_self_intersections());
  EXPECT_NEAR(mp.volume(), 1.0, 1e-12);
  EXPECT_EQ(mp.stats().edges, 18u);
  EXPECT_EQ(mp.stats().border_edges, 0u);
  EXPECT_EQ(mp.side({0.5, 0.5, 0.5}), -1);
  EXPECT_EQ(mp.side({1.5, 0.5, 0.5}), 1);
  EXPECT_EQ(mp.side({1.0, 0.5, 0.5}), 0);
  EXPECT_NEAR(mp.signed_distance({0.5, 0.5, 0.2}), -0.2, 1e-12);
  EXPECT_NEAR(mp.signed_distance({2.0, 0.5, 0.5}), 1.0, 1e-12);
  EXPECT_NEAR(mp.squared_distance({2.0, 2.0, 0.5}), 2.0, 1e-12);
}

TEST(MeshPredicates, OpenAndBadlyOrientedMeshes) {
  TriMesh open = unit_cube();
  open.faces.erase(open.faces.begin() + 2, open.faces.begin() + 4);  // drop the top square
  const MeshPredicates po(open);
  EXPECT_FALSE(po.is_closed());
  EXPECT_TRUE(po.is_polygon_mesh());
  EXPECT_FALSE(po.is_manifold());
  EXPECT_EQ(po.stats().border_edges, 4u);
  EXPECT_FALSE(po.has_self_intersections());
  EXPECT_THROW(po.volume(), Error);
  EXPECT_THROW(po.signed_distance(Vec3d::Zero()), Error);
  // The top is gone: the closest points are on the rim edges at z = 1, 0.5 m sideways.
  EXPECT_NEAR(po.squared_distance({0.5, 0.5, 3.0}), 4.0 + 0.25, 1e-12);

  TriMesh flipped = unit_cube();
  std::swap(flipped.faces[5][1], flipped.faces[5][2]);
  const MeshPredicates pf(flipped);
  EXPECT_TRUE(pf.is_closed());
  EXPECT_FALSE(pf.is_manifold());
  EXPECT_FALSE(pf.is_polygon_mesh());
  EXPECT_GT(pf.stats().misoriented_edges, 0u);
  EXPECT_THROW(pf.has_self_intersections(), Error);

  TriMesh fin = unit_cube();  // a third face on the bottom edge 0-1: non-manifold edge
  fin.vertices.emplace_back(0.5f, -0.5f, -0.5f);
  fin.faces.push_back({0, 1, static_cast<std::uint32_t>(fin.vertices.size() - 1)});
  const MeshPredicates pn(fin);
  EXPECT_FALSE(pn.is_closed());  // the fin's two other edges are border edges
  EXPECT_FALSE(pn.is_polygon_mesh());
  EXPECT_FALSE(pn.is_manifold());
  EXPECT_EQ(pn.stats().nonmanifold_edges, 1u);
}

TEST(MeshPredicates, SelfIntersections) {
  TriMesh two;
  add_box(two, Vec3d::Zero(), Vec3d::Ones());
  add_box(two, Vec3d::Constant(0.5), Vec3d::Constant(1.5));
  const MeshPredicates p2(two);
  EXPECT_TRUE(p2.is_manifold());  // two closed components, each fine on its own
  EXPECT_TRUE(p2.has_self_intersections());

  TriMesh apart;
  add_box(apart, Vec3d::Zero(), Vec3d::Ones());
  add_box(apart, Vec3d::Constant(2.0), Vec3d(3, 4, 5));
  const MeshPredicates pa(apart);
  EXPECT_FALSE(pa.has_self_intersections());
  EXPECT_NEAR(pa.volume(), 1.0 + 6.0, 1e-12);
}

TEST(MeshPredicates, SphereAgreesWithRayCaster) {
  const TriMesh mesh = sphere(0.8, 3, Vec3d(1, 2, 3));
  const MeshPredicates mp(mesh);
  const RayCaster rc(mesh);
  ASSERT_TRUE(mp.is_manifold());
  EXPECT_FALSE(mp.has_self_intersections());
  EXPECT_NEAR(mp.volume(), reference_volume(mesh), 1e-9);
  EXPECT_NEAR(mp.volume(), 4.0 / 3.0 * kPi * 0.8 * 0.8 * 0.8, 0.03);
  Rng rng({11, 5});
  for (int i = 0; i < 1000; ++i) {
    const Vec3d p = Vec3d(1, 2, 3) + random_unit(rng) * rng.uniform(0.0, 2.0);
    const ClosestPoint a = mp.closest_point(p), b = rc.closest_point(p);
    EXPECT_NEAR(a.distance, b.distance, 1e-9) << i;
    EXPECT_NEAR(mp.squared_distance(p), b.distance * b.distance, 1e-9);
    EXPECT_NEAR(a.barycentric.sum(), 1.0, 1e-12);
    const double sd = mp.signed_distance(p);
    EXPECT_NEAR(std::abs(sd), b.distance, 1e-9);
    if (b.distance > 1e-6) {
      EXPECT_EQ(sd < 0, rc.inside(p)) << p.transpose();
    }
  }
}
