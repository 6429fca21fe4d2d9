// Grasp metrics with known answers: synthetic vertex sets with hand-made groups placed in a
// voxel grid, next to a floor and around an analytic sphere (sampled SDF, posed by a rotation
// and a translation); exact distances through MeshPredicates on a cube; contact scores.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include <random>

#include "mogras/core/error.hpp"
#include "mogras/eval/frame_contacts.hpp"
#include "mogras/eval/grasp_metrics.hpp"

using namespace mogras;
using namespace mogras::eval;

namespace {

geometry::DistanceField sample_field(const std::function<double(const Vec3d&)>& phi,
                                     const Vec3d& lo, const Vec3d& hi, double h) {
  std::array<int, 3> dims;
  for (int a = 0; a < 3; ++a) dims[a] = std::max(1, int(std::ceil((hi[a] - lo[a]) / h)));
  std::vector<float> values(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
  std::size_t i = 0;
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
        values[i++] = float(phi(lo + h * Vec3d(x + 0.5, y + 0.5, z + 0.5)));
  return geometry::DistanceField(lo, h, dims, values);
}

double box_sdf(const Vec3d& p, const Vec3d& half) {
  const Vec3d q = p.cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

struct Builder {
  std::vector<Vec3d> points;
  std::uint32_t add(const Vec3d& p) {
    points.push_back(p);
    return std::uint32_t(points.size() - 1);
  }
  body::RowMatX3d matrix() const {
    body::RowMatX3d v(points.size(), 3);
    for (std::size_t i = 0; i < points.size(); ++i) v.row(i) = points[i].transpose();
    return v;
  }
};

// Sphere of radius 5 cm, object frame at its centre, placed at `centre` with a rotation.
struct SphereScene {
  double radius = 0.05;
  Mat3d R = Eigen::AngleAxisd(0.6, Vec3d(1, -2, 0.5).normalized()).toRotationMatrix();
  Vec3d centre = Vec3d(1.0, 0.8, 0.9);
  geometry::DistanceField sdf = sample_field([this](const Vec3d& p) { return p.norm() - radius; },
                                             Vec3d::Constant(-0.09), Vec3d::Constant(0.09), 0.002);
  PlacedObject placed() const {
    PlacedObject o;
    o.sdf = &sdf;
    o.rotation = R;
    o.translation = centre;
    return o;
  }
  // World point at distance r from the centre along a direction.
  Vec3d at(double r, const Vec3d& dir) const { return centre + r * dir.normalized(); }
};

TEST(GraspMetrics, KnownCountsDepthsContactsAndFeet) {
  const SphereScene sphere;
  Builder b;
  body::VertexGroups g;

  // Scene: 2 cm voxels from the origin, 20^3, occupied below k = 3 (z < 6 cm), far from the
  // sphere. 20 vertices at occupied voxel centres, 30 at free ones, 10 outside the grid.
  geometry::VoxelGrid grid(Vec3d::Zero(), 0.02, {20, 20, 20});
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) grid.set(i, j, k, true);
  for (int n = 0; n < 20; ++n) b.add(grid.voxel_center(n % 20, (3 * n) % 20, n % 3));
  for (int n = 0; n < 30; ++n) b.add(grid.voxel_center(n % 20, (7 * n) % 20, 3 + n % 17));
  for (int n = 0; n < 10; ++n) b.add(Vec3d(-1.0 - 0.1 * n, 0.2, 0.3));

  // Feet and lower legs: 10 per side, 3 below the floor in all; soles: two per side.
  const double feet_z[20] = {-0.004, 0.01, 0.3, 0.2, 0.1, -0.001, 0.05, 0.015, 0.4, 0.5,
                             0.015,  0.03, 0.3, 0.2, 0.1, -0.02,  0.05, 0.25,  0.4, 0.5};
  for (int n = 0; n < 20; ++n) {
    const std::uint32_t i = b.add(Vec3d(-3.0 + 0.01 * n, -3.0, feet_z[n]));
    g.feet_lower_legs[n / 10].push_back(i);
    if (n % 10 < 2) g.soles[n / 10].push_back(i);
  }

  // Right hand around the sphere: depths 10 mm and 5 mm inside, others outside.
  const int R = int(body::Side::right);
  const double hand_r[6] = {0.04, 0.045, 0.06, 0.09, 0.051, 0.2};
  for (int n = 0; n < 6; ++n) g.hand[R].push_back(b.add(sphere.at(hand_r[n], Vec3d(1, n, 2))));
  // Fingertips: two vertices each; the closer one decides.
  const double tip[5] = {0.003, 0.004, 0.01, -0.001, 0.025};
  for (int f = 0; f < 5; ++f) {
    g.fingertips[R][f].push_back(b.add(sphere.at(0.05 + tip[f], Vec3d(-1, f, 1))));
    g.fingertips[R][f].push_back(b.add(sphere.at(0.05 + tip[f] + 0.008, Vec3d(f, -1, 1))));
  }
  g.palm[R] = {b.add(sphere.at(0.052, Vec3d(0, 0, -1))), b.add(sphere.at(0.075, Vec3d(0, 1, -1)))};
  // A left-hand vertex inside the sphere: not part of the hand metrics.
  g.hand[0].push_back(b.add(sphere.at(0.01, Vec3d(1, 1, 1))));

  const body::RowMatX3d v = b.matrix();
  const PlacedObject obj = sphere.placed();
  const GraspMetrics m = grasp_metrics(v, g, obj, &grid);

  EXPECT_EQ(m.body_vertices, std::size_t(v.rows()));
  EXPECT_EQ(m.scene_inside, 20u);
  EXPECT_DOUBLE_EQ(m.scene_penetration, 20.0 / double(v.rows()));
  EXPECT_EQ(m.foot_vertices, 20u);
  EXPECT_EQ(m.feet_below, 3u);
  EXPECT_DOUBLE_EQ(m.floor_penetration, 3.0 / 20.0);
  EXPECT_NEAR(m.foot_height[0], -0.004, 1e-12);
  EXPECT_NEAR(m.foot_height[1], 0.015, 1e-12);
  EXPECT_NEAR(m.feet_height, 0.015, 1e-12);

  const double tol = 1e-4;  // SDF interpolation error on a 5 cm sphere at 2 mm voxels
  EXPECT_EQ(m.hand_inside, 2u);
  EXPECT_NEAR(m.hand_mean_depth, 0.0075, tol);
  EXPECT_NEAR(m.hand_max_depth, 0.01, tol);
  for (int f = 0; f < 5; ++f) EXPECT_NEAR(m.fingertip_distance[f], tip[f], tol);
  EXPECT_EQ(m.fingertips_in_contact, 3);
  EXPECT_TRUE(m.fingertip_contact[0] && m.fingertip_contact[1] && m.fingertip_contact[3]);
  EXPECT_FALSE(m.fingertip_contact[2] || m.fingertip_contact[4]);
  EXPECT_NEAR(m.palm_distance, 0.002, tol);
  EXPECT_TRUE(m.palm_contact);

  // Contact labels against a direct computation with the analytic sphere.
  std::vector<std::uint32_t> expected;
  for (std::uint32_t i = 0; i < v.rows(); ++i)
    if ((Vec3d(v.row(i).transpose()) - sphere.centre).norm() - sphere.radius <= 0.02)
      expected.push_back(i);
  EXPECT_EQ(m.object_contact, expected);
  EXPECT_EQ(m.object_contact.size(), 14u);  // 4 hand, 8 fingertip, 1 palm, 1 left-hand vertex
  std::vector<std::uint32_t> floor_expected;
  for (int s = 0; s < 2; ++s)
    for (std::uint32_t i : g.feet_lower_legs[s])
      if (v(i, 2) <= 0.02) floor_expected.push_back(i);
  std::sort(floor_expected.begin(), floor_expected.end());
  EXPECT_EQ(m.floor_contact, floor_expected);
  EXPECT_EQ(m.floor_contact.size(), 6u);

  // On a floor surface 12 mm above the plane under the feet (a constant height map): the plane
  // metrics stay, the surface ones count against it.
  const float hf = 0.012f;
  const double hv = double(hf);
  const geometry::HeightMap floor(Vec2d(-3.1, -3.1), 0.02, 20, 10, std::vector<float>(200, hf));
  const GraspMetrics mf = grasp_metrics(v, g, obj, &grid, {}, &floor);
  EXPECT_DOUBLE_EQ(mf.floor_penetration, 3.0 / 20.0);
  EXPECT_EQ(mf.surface_below, 4u);  // -0.004, 0.01, -0.001 and -0.02 lie below 12 mm
  EXPECT_DOUBLE_EQ(mf.surface_penetration, 4.0 / 20.0);
  EXPECT_NEAR(mf.surface_depth, hv + 0.02, 1e-9);
  EXPECT_NEAR(mf.foot_surface_height[0], -0.004 - hv, 1e-9);
  EXPECT_NEAR(mf.foot_surface_height[1], 0.015 - hv, 1e-9);
  EXPECT_NEAR(mf.feet_surface_height, 0.004 + hv, 1e-9);
  EXPECT_NEAR(mf.feet_height, 0.015, 1e-12);
  EXPECT_EQ(mf.floor_contact.size(), 7u);  // z <= 12 mm + 2 cm
  // Without a surface the surface metrics are the plane's.
  EXPECT_EQ(m.surface_below, m.feet_below);
  EXPECT_DOUBLE_EQ(m.surface_depth, 0.02);
  EXPECT_DOUBLE_EQ(m.feet_surface_height, m.feet_height);
  const FloorSurfaceMetrics fs = floor_surface_metrics(v, g, &floor, true);
  EXPECT_EQ(fs.foot_vertices, 4u);
  EXPECT_EQ(fs.surface_below, 2u);  // soles -0.004 and 0.01 (side 0); 0.015, 0.03 are above

  // Soles as the floor group; no scene grid.
  MetricOptions soles;
  soles.floor_group_soles = true;
  const GraspMetrics ms = grasp_metrics(v, g, obj, nullptr, soles);
  EXPECT_EQ(ms.scene_inside, 0u);
  EXPECT_EQ(ms.foot_vertices, 4u);
  EXPECT_EQ(ms.feet_below, 1u);

  // A bad group index is an error.
  body::VertexGroups bad = g;
  bad.palm[R].push_back(std::uint32_t(v.rows()));
  EXPECT_THROW(grasp_metrics(v, bad, obj, &grid), Error);
}

geometry::TriMesh cube_mesh(double a) {
  geometry::TriMesh m;
  for (int c = 0; c < 8; ++c)
    m.vertices.push_back(
        Vec3f(float((c & 1) ? a : -a), float((c & 2) ? a : -a), float((c & 4) ? a : -a)));
  // Outward (counter-clockwise seen from outside).
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f)
    m.faces.push_back(Face{std::uint32_t(t[0]), std::uint32_t(t[1]), std::uint32_t(t[2])});
  return m;
}

TEST(GraspMetrics, ExactDistancesNearTheSurfaceGridFarAway) {
  const double a = 0.04;
  const geometry::TriMesh mesh = cube_mesh(a);
  const geometry::MeshPredicates exact(mesh, "cube");
  ASSERT_TRUE(exact.is_manifold());
  // A deliberately coarse grid (1 cm): its error near edges is visible.
  const auto sdf = sample_field([&](const Vec3d& p) { return box_sdf(p, Vec3d::Constant(a)); },
                                Vec3d::Constant(-0.1), Vec3d::Constant(0.1), 0.01);
  PlacedObject o;
  o.sdf = &sdf;
  o.rotation = Eigen::AngleAxisd(0.3, Vec3d::UnitZ()).toRotationMatrix();
  o.translation = Vec3d(0.5, -0.2, 0.7);
  o.exact_band = 0.01;
  PlacedObject grid_only = o;
  grid_only.exact = nullptr;
  o.exact = &exact;
  double grid_error = 0.0;
  for (int n = 0; n < 200; ++n) {
    // Points near an edge of the cube and near the surface, object frame.
    const double t = -0.035 + 0.07 * n / 199.0;
    const Vec3d q(a + 0.004 * std::sin(n), a - 0.003 * std::cos(0.7 * n), t);
    const Vec3d w = o.rotation * q + o.translation;
    const double truth = box_sdf(q, Vec3d::Constant(a));
    EXPECT_NEAR(o.signed_distance(w), truth, 1e-6);
    grid_error = std::max(grid_error, std::abs(grid_only.signed_distance(w) - truth));
  }
  EXPECT_GT(grid_error, 1e-3);
  // Far from the surface the grid value is used (equal to the grid-only field).
  const Vec3d far = o.rotation * Vec3d(0.0, 0.0, 0.09) + o.translation;
  EXPECT_EQ(o.signed_distance(far), grid_only.signed_distance(far));
}

TEST(GraspMetrics, ContactScores) {
  const std::vector<std::uint32_t> p = {4, 1, 2, 3, 3}, t = {5, 3, 4};
  const ContactScores c = contact_scores(p, t);
  EXPECT_EQ(c.true_positives, 2u);
  EXPECT_EQ(c.predicted, 4u);
  EXPECT_EQ(c.truth, 3u);
  EXPECT_DOUBLE_EQ(c.precision, 0.5);
  EXPECT_DOUBLE_EQ(c.recall, 2.0 / 3.0);
  EXPECT_NEAR(c.f1, 2 * 0.5 * (2.0 / 3.0) / (0.5 + 2.0 / 3.0), 1e-15);
  const ContactScores none = contact_scores({}, t);
  EXPECT_DOUBLE_EQ(none.precision, 1.0);
  EXPECT_DOUBLE_EQ(none.recall, 0.0);
  EXPECT_DOUBLE_EQ(none.f1, 0.0);
  const ContactScores same = contact_scores(t, t);
  EXPECT_DOUBLE_EQ(same.f1, 1.0);
  const ContactScores empty = contact_scores({}, {});
  EXPECT_DOUBLE_EQ(empty.f1, 1.0);
}

}  // namespace

// floor_figures skips the height look-ups of vertices more than the band above the surface's
// highest point and of soles that cannot lower a gap: vertices right at that limit (over the
// highest sample, where the surface reaches it) get the labels, depths and gaps of the separate
// computations, which look every height up.
TEST(FloorFigures, SkippedLookUpsChangeNothingAtTheSurfacesTop) {
  std::vector<float> hs(6 * 5, 0.002f);
  hs[13] = 0.031f;  // the highest sample, at (1, 2)
  hs[7] = std::nanf("");
  const geometry::HeightMap floor(Vec2d(0.0, 0.0), 0.05, 6, 5, hs);
  ASSERT_EQ(floor.max_height(), double(0.031f));
  const Vec2d top = floor.sample_point(1, 2);
  const double band = 0.02, limit = double(0.031f) + band;
  const std::vector<double> zs = {limit - 1e-12, limit,        limit + 1e-12, limit + 1e-9,
                                  limit + 3e-9,  limit + 0.01, 0.0315,        0.030};
  body::RowMatX3d v(Eigen::Index(zs.size() + 2), 3);
  body::VertexGroups g;
  for (std::size_t k = 0; k < zs.size(); ++k) {
    v.row(Eigen::Index(k)) << top.x(), top.y(), zs[k];
    g.feet_lower_legs[k % 2].push_back(std::uint32_t(k));
  }
  // Soles: one far above the other on each side (its look-up skipped once the lower one has
  // set the gap), over the highest sample.
  v.row(Eigen::Index(zs.size())) << top.x(), top.y(), 0.0312;
  v.row(Eigen::Index(zs.size() + 1)) << top.x(), top.y(), 0.2;
  for (int side = 0; side < 2; ++side) {
    g.soles[side] = {std::uint32_t(zs.size()), std::uint32_t(zs.size() + 1)};
    g.soles[side].push_back(std::uint32_t(side));  // and a foot vertex at the limit
  }
  const FloorFigures f = floor_figures(v, g, &floor, band);
  const FloorSurfaceMetrics m = floor_surface_metrics(v, g, &floor);
  FrameContactOptions co;
  co.floor_band = band;
  EXPECT_EQ(f.labels, frame_contacts(v, g, nullptr, co, &floor).floor);
  std::vector<std::uint32_t> direct;  // z - h <= band, every height looked up
  const double h_top = floor.height(top.x(), top.y());
  for (std::size_t k = 0; k < zs.size(); ++k)
    if (zs[k] - h_top <= band) direct.push_back(std::uint32_t(k));
  EXPECT_EQ(f.labels, direct);
  EXPECT_GE(direct.size(), 3u);  // both sides of the limit are in the list
  EXPECT_LE(direct.size(), 5u);
  EXPECT_EQ(f.surface.surface_below, m.surface_below);
  EXPECT_EQ(f.surface.surface_below, 1u);  // 0.030 under 0.031
  EXPECT_EQ(f.surface.surface_depth, m.surface_depth);
  EXPECT_EQ(f.surface.foot_surface_height[0], m.foot_surface_height[0]);
  EXPECT_EQ(f.surface.foot_surface_height[1], m.foot_surface_height[1]);
  EXPECT_EQ(f.surface.foot_surface_height[0], 0.0312 - h_top);
  EXPECT_EQ(f.feet, zs.size());
}

// floor_figures (the benchmark's one pass) against the separate computations it replaces:
// floor_surface_metrics, the plane count and frame_contacts' floor labels, to the bit; with
// ascending groups whose soles are feet (the built-in body's), with soles that are no feet, and
// with groups in any order with repeats; on a wavy height map with unknown samples and without.
TEST(FloorFigures, EqualTheSeparateComputationsToTheBit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-1.2, 1.2), z(-0.05, 0.3), u01(0, 1);
  std::vector<float> hs(30 * 25);
  for (std::size_t k = 0; k < hs.size(); ++k)
    hs[k] = u01(rng) < 0.05 ? std::nanf("") : float(0.01 * std::sin(0.7 * double(k)) + 0.004);
  const geometry::HeightMap wavy(Vec2d(-1.0, -0.9), 0.07, 30, 25, hs);
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t n = 400;
    body::RowMatX3d v(n, 3);
    for (std::size_t i = 0; i < n; ++i) v.row(Eigen::Index(i)) << xy(rng), xy(rng), z(rng);
    body::VertexGroups g;
    for (std::uint32_t i = 0; i < n; ++i) {
      const double r = u01(rng);
      const int side = r < 0.3 ? 0 : r < 0.6 ? 1 : -1;
      if (side >= 0) {
        g.feet_lower_legs[side].push_back(i);
        if (u01(rng) < 0.3) g.soles[side].push_back(i);
      } else if (trial % 3 == 1 && u01(rng) < 0.05) {
        g.soles[i % 2].push_back(i);  // a sole that is no foot
      }
    }
    if (trial % 3 == 2)  // any order, with repeats
      for (int side = 0; side < 2; ++side) {
        auto& f = g.feet_lower_legs[side];
        f.push_back(f.front());
        std::shuffle(f.begin(), f.end(), rng);
        std::shuffle(g.soles[side].begin(), g.soles[side].end(), rng);
      }
    const geometry::HeightMap* floor = trial % 2 ? &wavy : nullptr;
    const double band = 0.005 + 0.03 * u01(rng);
    const FloorFigures f = floor_figures(v, g, floor, band);
    const FloorSurfaceMetrics m = floor_surface_metrics(v, g, floor);
    std::size_t below = 0, feet = 0;
    for (int side = 0; side < 2; ++side)
      for (std::uint32_t i : g.feet_lower_legs[side]) {
        ++feet;
        below += v(i, 2) < 0.0 ? 1 : 0;
      }
    FrameContactOptions co;
    co.floor_band = band;
    const auto labels = frame_contacts(v, g, nullptr, co, floor).floor;
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_EQ(f.feet, feet);
    EXPECT_EQ(f.plane_below, below);
    EXPECT_EQ(f.labels, labels);
    EXPECT_FALSE(labels.empty());
    EXPECT_EQ(f.surface.foot_vertices, m.foot_vertices);
    EXPECT_EQ(f.surface.surface_below, m.surface_below);
    EXPECT_EQ(f.surface.surface_penetration, m.surface_penetration);
    EXPECT_EQ(f.surface.surface_depth, m.surface_depth);
    EXPECT_EQ(f.surface.foot_surface_height[0], m.foot_surface_height[0]);
    EXPECT_EQ(f.surface.foot_surface_height[1], m.foot_surface_height[1]);
    EXPECT_EQ(f.surface.feet_surface_height, m.feet_surface_height);
  }
}
