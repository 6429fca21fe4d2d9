// The grasp benchmark's figures with known answers: scene penetration against a table slab on
// the dataset's, the shifted, the fine grid and exactly; the optimised field against the
// reference built grid by grid; a body inside and outside a box, lowered below the floor, a
// hand at a known distance from a sphere, contact sets with known overlaps, and the micro and
// macro averages.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <set>
#include <string>

#include "box_scene.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/eval/benchmark.hpp"
#include "mogras/eval/object_distances.hpp"
#include "mogras/eval/scene_penetration.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/geometry/ray_caster.hpp"
#include "mogras/object/procedural_objects.hpp"

using namespace mogras;
using namespace mogras::eval;

namespace {

using test::box_mesh;

// Lattice of 1/32 m voxels (exact in float) over 2 m, and a table slab x, y in [0.5, 1.5],
// z in [0.75, 0.8125].
constexpr double kH = 0.03125;
Lattice table_lattice() {
  Lattice l;
  l.origin = Vec3d::Zero();
  l.voxel_size = kH;
  l.dims = {64, 64, 64};
  return l;
}
geometry::TriMesh table() {
  return box_mesh(Vec3d(0.5, 0.5, 0.75), Vec3d(1.5, 1.5, 0.8125));
}

}  // namespace

TEST(GridOffsets, EveryCombinationOfZeroAndHalf) {
  std::set<std::array<double, 3>> seen;
  for (int k = 0; k < kGridOffsets; ++k) {
    const auto o = grid_offset(k);
    for (double v : o) EXPECT_TRUE(v == 0.0 || v == 0.5);
    seen.insert(o);
  }
  EXPECT_EQ(seen.size(), 8u);
  EXPECT_EQ(grid_offset(0), (std::array<double, 3>{0, 0, 0}));
  EXPECT_THROW(grid_offset(8), Error);
}

TEST(ScenePenetration, TableSlabKnownFiguresOnEveryGrid) {
  // 10 points deep under the table, 4 a quarter voxel beyond its edge... three quarters: in
  // the dataset's voxel touching the edge but not in the x-shifted one, 6 free points.
  std::vector<Vec3f> pts;
  for (int n = 0; n < 10; ++n) pts.push_back(Vec3f(0.9f + 0.02f * n, 1.0f, 0.3f));
  for (int n = 0; n < 4; ++n) pts.push_back(Vec3f(float(1.5 + 0.75 * kH), 0.7f + 0.1f * n, 0.3f));
  pts.push_back(Vec3f(1.0f, 1.0f, 1.0f));   // above the table
  pts.push_back(Vec3f(0.2f, 0.2f, 0.3f));   // beside it
  pts.push_back(Vec3f(-0.5f, 1.0f, 0.3f));  // outside the lattice
  pts.push_back(Vec3f(1.0f, 1.0f, 2.5f));   // above the lattice
  pts.push_back(Vec3f(1.0f, 1.0f, 0.79f));  // inside the slab: inside (ray hits the top face)
  pts.push_back(Vec3f(0.3f, 1.0f, 0.01f));  // beside, near the floor
  const ScenePenetrationField field(table(), table_lattice());
  const ScenePenetration r = field.measure(pts);
  EXPECT_EQ(r.vertices, 20u);
  for (int k = 0; k < kGridOffsets; ++k) {
    const bool x_shifted = (k & 1) != 0;
    EXPECT_EQ(r.offset_inside[std::size_t(k)], x_shifted ? 11u : 15u) << "offset " << k;
  }
  EXPECT_DOUBLE_EQ(r.offset_worst, 15.0 / 20.0);
  EXPECT_DOUBLE_EQ(r.offset_mean, 13.0 / 20.0);
  EXPECT_EQ(r.fine_inside, 11u);
  EXPECT_EQ(r.exact_inside, 11u);
  EXPECT_DOUBLE_EQ(r.exact_fraction, 11.0 / 20.0);
  // Depths: 0.45 m for the ten below (straight up to the slab's underside), and the slab point
  // 0.8125 - 0.79 from its top face (float rounding of 0.79).
  const double slab = 0.8125 - double(0.79f);
  EXPECT_NEAR(r.exact_max_depth, 0.45, 1e-6);
  EXPECT_NEAR(r.exact_mean_depth, (10 * 0.45 + slab) / 11.0, 1e-6);
}

TEST(ScenePenetration, AgreesWithTheGridByGridReference) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Lattice l;
  l.origin = Vec3d(0.1, -0.2, 0.05);
  l.voxel_size = 0.05;
  l.dims = {12, 10, 8};
  const Vec3d size(0.6, 0.5, 0.4);
  geometry::TriMesh mesh;
  for (int t = 0; t < 30; ++t) {
    const Vec3d c = l.origin + size.cwiseProduct(Vec3d(u(rng), u(rng), u(rng)));
    for (int v = 0; v < 3; ++v)
      mesh.vertices.push_back(
          (c + 0.3 * Vec3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5)).cast<float>());
    const auto b = std::uint32_t(3 * t);
    mesh.faces.push_back(Face{b, b + 1, b + 2});
  }
  std::vector<Vec3f> pts;
  for (int n = 0; n < 3000; ++n)
    pts.push_back((l.origin - Vec3d::Constant(0.1) +
                   (size + Vec3d::Constant(0.2)).cwiseProduct(Vec3d(u(rng), u(rng), u(rng))))
                      .cast<float>());
  // As many again on or next to the faces of the half-size voxels (each axis snapped with
  // probability 1/2, then rounded to float): where the product with 1 / h and the quotient
  // disagree about the voxel, and the shortcuts of measure() must still decide as the grids.
  for (int n = 0; n < 3000; ++n) {
    Vec3d q = pts[std::size_t(n)].cast<double>();
    for (int k = 0; k < 3; ++k)
      if (u(rng) < 0.5) {
        const double hf = 0.5 * l.voxel_size, o = l.origin[k] - hf;
        q[k] = o + hf * std::round((q[k] - o) / hf);
      }
    pts.push_back(q.cast<float>());
  }
  const ScenePenetration ref = scene_penetration_ref(mesh, l, pts);
  ASSERT_GT(ref.exact_inside, 100u);  // the test has something to compare
  ASSERT_LT(ref.offset_inside[0], pts.size() - 100);
  Box3d region;
  for (const auto& p : pts) region.extend(p.cast<double>());
  for (const Box3d& box : {Box3d{}, region}) {
    const ScenePenetrationField field(mesh, l, box);
    const ScenePenetration r = field.measure(pts);
    for (int k = 0; k < kGridOffsets; ++k)
      EXPECT_EQ(r.offset_inside[std::size_t(k)], ref.offset_inside[std::size_t(k)]) << k;
    EXPECT_EQ(r.fine_inside, ref.fine_inside);
    EXPECT_EQ(r.exact_inside, ref.exact_inside);
    EXPECT_NEAR(r.exact_max_depth, ref.exact_max_depth, 1e-9);
    EXPECT_NEAR(r.exact_mean_depth, ref.exact_mean_depth, 1e-9);
    EXPECT_DOUBLE_EQ(r.offset_worst, ref.offset_worst);
    EXPECT_DOUBLE_EQ(r.offset_mean, ref.offset_mean);
    // Every figure lies between the exact one and the coarse grids' union (finer is smaller).
    EXPECT_LE(r.exact_inside, r.fine_inside);
  }
}

TEST(ScenePenetration, RunsDecidedByTheirBoxChangeNoFigure) {
  // Clusters of 16 points within 4 cm of a centre, each cluster one run of the order (the
  // runs shuffled, and the points inside them): measure() with the order must give every
  // figure of measure() without it to the bit, near the faces and far from them.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Lattice l;
  l.origin = Vec3d(-0.3, 0.2, 0.0);
  l.voxel_size = 0.04;
  l.dims = {20, 16, 12};
  const Vec3d size(0.8, 0.64, 0.48);
  geometry::TriMesh mesh;
  for (int t = 0; t < 12; ++t) {
    const Vec3d c = l.origin + size.cwiseProduct(Vec3d(u(rng), u(rng), 0.5 * u(rng)));
    for (int v = 0; v < 3; ++v)
      mesh.vertices.push_back(
          (c + 0.2 * Vec3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5)).cast<float>());
    const auto b = std::uint32_t(3 * t);
    mesh.faces.push_back(Face{b, b + 1, b + 2});
  }
  constexpr std::size_t kRun = 16, kRuns = 400;
  std::vector<Vec3f> pts;
  for (std::size_t r = 0; r < kRuns; ++r) {
    // Half the runs anywhere, half just above a face (where a box test that is off by a level
    // would decide wrongly).
    Vec3d c = l.origin - Vec3d::Constant(0.05) +
              (size + Vec3d::Constant(0.1)).cwiseProduct(Vec3d(u(rng), u(rng), u(rng)));
    if (r % 2 == 1) {
      const Face& f = mesh.faces[std::size_t(rng() % mesh.faces.size())];
      double w0 = u(rng), w1 = u(rng);
      if (w0 + w1 > 1) w0 = 1 - w0, w1 = 1 - w1;
      c = (w0 * mesh.vertices[f[0]] + w1 * mesh.vertices[f[1]] +
           (1 - w0 - w1) * mesh.vertices[f[2]])
              .cast<double>() +
          Vec3d(0, 0, 0.02 + 0.12 * u(rng));
    }
    for (std::size_t k = 0; k < kRun; ++k)
      pts.push_back((c + 0.04 * Vec3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5)).cast<float>());
  }
  std::vector<std::uint32_t> order(pts.size());
  std::vector<std::size_t> runs(kRuns);
  for (std::size_t r = 0; r < kRuns; ++r) runs[r] = r;
  std::shuffle(runs.begin(), runs.end(), rng);
  for (std::size_t r = 0; r < kRuns; ++r) {
    std::vector<std::uint32_t> run(kRun);
    for (std::size_t k = 0; k < kRun; ++k) run[k] = std::uint32_t(runs[r] * kRun + k);
    std::shuffle(run.begin(), run.end(), rng);
    std::copy(run.begin(), run.end(), order.begin() + std::ptrdiff_t(r * kRun));
  }
  const ScenePenetrationField field(mesh, l);
  const ScenePenetration a = field.measure(pts), b = field.measure(pts, order, kRun);
  ASSERT_GT(a.exact_inside, 50u);  // something inside to be decided
  for (int k = 0; k < kGridOffsets; ++k)
    EXPECT_EQ(b.offset_inside[std::size_t(k)], a.offset_inside[std::size_t(k)]) << k;
  EXPECT_EQ(b.fine_inside, a.fine_inside);
  EXPECT_EQ(b.exact_inside, a.exact_inside);
  EXPECT_EQ(b.exact_max_depth, a.exact_max_depth);
  EXPECT_EQ(b.exact_mean_depth, a.exact_mean_depth);
  EXPECT_EQ(b.offset_worst, a.offset_worst);
  EXPECT_EQ(b.offset_mean, a.offset_mean);
  // The same with runs of the wrong length (boxes of unrelated points: rarely decided) and
  // with an order that does not cover the points (an error, not a silent figure).
  const ScenePenetration c = field.measure(pts, order, 7);
  EXPECT_EQ(c.exact_mean_depth, a.exact_mean_depth);
  EXPECT_EQ(c.offset_inside, a.offset_inside);
  order.pop_back();
  EXPECT_THROW(field.measure(pts, order, kRun), Error);
}

TEST(ScenePenetration, ARegionSmallerThanTheQueriesIsAnError) {
  Box3d region;
  region.extend(Vec3d(0.9, 0.9, 0.0));
  region.extend(Vec3d(1.1, 1.1, 0.0));
  const ScenePenetrationField field(table(), table_lattice(), region);
  const std::vector<Vec3f> inside{Vec3f(1.0f, 1.0f, 0.3f)};
  EXPECT_EQ(field.measure(inside).exact_inside, 1u);
  EXPECT_LT(field.half_voxels(), std::size_t(130 * 130 * 130));
  const std::vector<Vec3f> outside{Vec3f(1.4f, 1.0f, 0.3f)};
  EXPECT_THROW(field.measure(outside), Error);
  // Outside the lattice the figures are defined (free) whatever the region.
  const std::vector<Vec3f> beyond{Vec3f(3.0f, 1.0f, 0.3f)};
  EXPECT_EQ(field.measure(beyond).offset_inside[0], 0u);
}

namespace {

geometry::DistanceField sample_field(const std::function<double(const Vec3d&)>& phi,
                                     const Vec3d& lo, const Vec3d& hi, double h) {
  std::array<int, 3> dims;
  for (int a = 0; a < 3; ++a)
    dims[std::size_t(a)] = std::max(1, int(std::ceil((hi[a] - lo[a]) / h)));
  std::vector<float> values(static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1]) *
                            static_cast<std::size_t>(dims[2]));
  std::size_t i = 0;
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
        values[i++] = float(phi(lo + h * Vec3d(x + 0.5, y + 0.5, z + 0.5)));
  return geometry::DistanceField(lo, h, dims, values);
}

// A 5 cm sphere at `centre`, and a little body: a right hand on a shell around it (fingertips
// and palm among the hand vertices), 20 foot and lower-leg vertices, and 40 torso vertices.
struct Rig {
  double radius = 0.05;
  Vec3d centre = Vec3d(1.0, 1.0, 0.4);
  geometry::DistanceField sdf = sample_field([this](const Vec3d& p) { return p.norm() - radius; },
                                             Vec3d::Constant(-0.1), Vec3d::Constant(0.1), 0.002);
  body::VertexGroups groups;
  std::vector<Vec3d> points;
  Rig(double hand_offset, double feet_drop, const Vec3d& torso_at) {
    const int R = int(body::Side::right);
    for (int n = 0; n < 30; ++n) {
      const Vec3d dir(std::cos(0.7 * n), std::sin(0.7 * n), 0.3 * std::sin(1.3 * n));
      groups.hand[R].push_back(add(centre + (radius + hand_offset) * dir.normalized()));
    }
    for (int f = 0; f < 5; ++f)
      groups.fingertips[R][std::size_t(f)] = {groups.hand[R][std::size_t(f)]};
    groups.palm[R] = {groups.hand[R][5], groups.hand[R][6]};
    for (int n = 0; n < 20; ++n) {
      const auto i = add(Vec3d(0.2 + 0.01 * n, 0.2, 0.01 * (n % 10) - feet_drop));
      groups.feet_lower_legs[std::size_t(n / 10)].push_back(i);
      if (n % 10 == 0) groups.soles[std::size_t(n / 10)].push_back(i);
    }
    for (int n = 0; n < 40; ++n)
      add(torso_at + Vec3d(0.01 * (n % 5), 0.01 * ((n / 5) % 4), 0.01 * (n / 20)));
  }
  std::uint32_t add(const Vec3d& p) {
    points.push_back(p);
    return std::uint32_t(points.size() - 1);
  }
  body::RowMatX3d vertices() const {
    body::RowMatX3d v(Eigen::Index(points.size()), 3);
    for (std::size_t i = 0; i < points.size(); ++i) v.row(Eigen::Index(i)) = points[i].transpose();
    return v;
  }
  PlacedObject object() const {
    PlacedObject o;
    o.sdf = &sdf;
    o.translation = centre;
    return o;
  }
};

}  // namespace

TEST(ScoreSample, BodyInsideABoxIsFullyPenetratingAndOutsideNot) {
  Lattice l;
  l.origin = Vec3d::Zero();
  l.voxel_size = kH;
  l.dims = {64, 64, 48};
  // The whole rig inside a closed box; then the box moved away.
  const Rig rig(0.01, 0.0, Vec3d(0.6, 0.6, 0.6));
  const ScenePenetrationField inside(box_mesh(Vec3d(0.05, 0.05, 0.001), Vec3d(1.3, 1.3, 1.2)), l);
  const ScenePenetrationField away(box_mesh(Vec3d(1.6, 1.6, 0.5), Vec3d(1.9, 1.9, 1.4)), l);
  const BenchmarkOptions opt;
  const SampleScore in =
      score_sample(rig.vertices(), rig.groups, rig.object(), &inside, nullptr, {}, opt);
  EXPECT_DOUBLE_EQ(in.scene.offset_worst, 1.0);
  EXPECT_DOUBLE_EQ(in.scene.offset_mean, 1.0);
  EXPECT_DOUBLE_EQ(in.scene.fine_fraction, 1.0);
  EXPECT_DOUBLE_EQ(in.scene.exact_fraction, 1.0);
  EXPECT_TRUE(in.failed & kFailScene);
  const SampleScore out =
      score_sample(rig.vertices(), rig.groups, rig.object(), &away, nullptr, {}, opt);
  EXPECT_EQ(out.scene.offset_worst, 0.0);
  EXPECT_EQ(out.scene.exact_fraction, 0.0);
  EXPECT_EQ(out.scene.exact_max_depth, 0.0);
  EXPECT_FALSE(out.failed & kFailScene);
}

TEST(ScoreSample, LoweredFeetGiveTheExactFloorPenetration) {
  // Feet at z = 0.00 .. 0.09 per side; lowered by 3.5 cm: z < 0 for 4 of 10 per side.
  const Rig rig(0.0, 0.035, Vec3d(2, 2, 1));
  const SampleScore s =
      score_sample(rig.vertices(), rig.groups, rig.object(), nullptr, nullptr, {}, {});
  EXPECT_DOUBLE_EQ(s.floor_penetration, 8.0 / 20.0);
  EXPECT_DOUBLE_EQ(s.surface_penetration, 8.0 / 20.0);  // no surface: the plane
  EXPECT_NEAR(s.surface_depth, 0.035, 1e-12);
  EXPECT_NEAR(s.feet_height, 0.035, 1e-12);  // the soles are the lowest foot vertices
  EXPECT_EQ(s.floating, 0.0);
  EXPECT_TRUE(s.failed & kFailFloor);
  const Rig up(0.0, -0.02, Vec3d(2, 2, 1));  // raised by 2 cm: floating
  const SampleScore f =
      score_sample(up.vertices(), up.groups, up.object(), nullptr, nullptr, {}, {});
  EXPECT_EQ(f.floor_penetration, 0.0);
  EXPECT_NEAR(f.floating, 0.02, 1e-12);
  EXPECT_TRUE(f.failed & kFailFeetHeight);
}

TEST(ScoreSample, HandAtAKnownDistanceGivesTheKnownSignedDistance) {
  const double tol = 1e-4;  // SDF interpolation on a 5 cm sphere at 2 mm voxels
  for (double offset : {0.012, 0.003, -0.004}) {
    const Rig rig(offset, 0.0, Vec3d(2, 2, 1));
    const SampleScore s =
        score_sample(rig.vertices(), rig.groups, rig.object(), nullptr, nullptr, {}, {});
    EXPECT_NEAR(s.hand_sdf_mean, offset, tol) << offset;
    EXPECT_DOUBLE_EQ(s.hand_inside_fraction, offset < 0 ? 1.0 : 0.0);
    EXPECT_NEAR(s.hand_max_depth, std::max(0.0, -offset), tol);
    EXPECT_NEAR(s.hand_mean_depth, std::max(0.0, -offset), tol);
    EXPECT_EQ(s.fingertips, offset <= 0.005 ? 5 : 0);
    EXPECT_EQ(s.palm, offset <= 0.005);
    EXPECT_EQ(bool(s.failed & kFailHandContact), offset > 0.005);
    EXPECT_EQ(bool(s.failed & kFailHandDepth), -offset > 0.002);
  }
}

TEST(ScoreSample, ContactScoresOfKnownOverlaps) {
  // Predicted object contacts: the 30 hand vertices (indices 0..29, within 2 cm); floor
  // contacts: feet with z <= 2 cm: 3 per side (z = 0, 0.01, 0.02).
  const Rig rig(0.01, 0.0, Vec3d(2, 2, 1));
  SampleTruth truth;
  for (std::uint32_t i = 20; i < 50; ++i) truth.object.push_back(i);  // 10 of them predicted
  truth.floor = {30, 31, 40, 45};  // 30, 31, 40 predicted (feet start at index 30)
  const SampleScore s =
      score_sample(rig.vertices(), rig.groups, rig.object(), nullptr, nullptr, truth, {});
  EXPECT_EQ(s.object_contact.true_positives, 10u);
  EXPECT_EQ(s.object_contact.predicted, 30u);
  EXPECT_EQ(s.object_contact.truth, 30u);
  EXPECT_DOUBLE_EQ(s.object_contact.precision, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.object_contact.f1, 1.0 / 3.0);
  EXPECT_EQ(s.floor_contact.predicted, 6u);
  EXPECT_EQ(s.floor_contact.true_positives, 3u);
  EXPECT_DOUBLE_EQ(s.floor_contact.precision, 0.5);
  EXPECT_DOUBLE_EQ(s.floor_contact.recall, 0.75);
  EXPECT_DOUBLE_EQ(s.floor_contact.f1, 0.6);

  // Micro vs macro over two samples: the second predicts its truth exactly.
  SampleTruth exact;
  for (std::uint32_t i = 0; i < 30; ++i) exact.object.push_back(i);
  exact.floor = {30, 31, 32, 40, 41, 42};
  const SampleScore t =
      score_sample(rig.vertices(), rig.groups, rig.object(), nullptr, nullptr, exact, {});
  EXPECT_DOUBLE_EQ(t.object_contact.f1, 1.0);
  const BenchmarkSummary b = summarize({s, t});
  EXPECT_EQ(b.samples, 2u);
  EXPECT_DOUBLE_EQ(b.object_contact.macro_precision, (1.0 / 3.0 + 1.0) / 2.0);
  EXPECT_DOUBLE_EQ(b.object_contact.micro_precision, 40.0 / 60.0);
  EXPECT_DOUBLE_EQ(b.object_contact.micro_recall, 40.0 / 60.0);
  EXPECT_DOUBLE_EQ(b.floor_contact.micro_precision, 9.0 / 12.0);
  EXPECT_DOUBLE_EQ(b.floor_contact.micro_recall, 9.0 / 10.0);
  EXPECT_DOUBLE_EQ(b.floor_contact.macro_recall, (0.75 + 1.0) / 2.0);
  EXPECT_EQ(summarize({}).samples, 0u);
}

TEST(Benchmark, FailedLimitNamesAndOptionChecks) {
  EXPECT_EQ(failed_limit_names(0), "");
  EXPECT_EQ(failed_limit_names(kFailScene | kFailHandDepth), "scene+hand_depth");
  BenchmarkOptions o;
  EXPECT_NO_THROW(validate(o));
  o.limits.max_scene_penetration = 1.5;
  EXPECT_THROW(validate(o), ConfigError);
  o = {};
  o.object_contact_band = -0.01;
  EXPECT_THROW(validate(o), ConfigError);
}

class GridDecidedLabels : public ::testing::TestWithParam<const char*> {};

TEST_P(GridDecidedLabels, EqualTheExactDistancesLabels) {
  // A built-in object (a closed mesh, 2 mm distance grid; the box's edges and corners are
  // where the grid errs most), turned and moved, and 4,000 hand vertices scattered around it,
  // most within a millimetre of the surface, of the 5 mm touch distance or of the 2 cm
  // contact band, where the grid alone cannot decide. Every label of score_sample (grid where
  // it decides, Embree where it cannot) equals the label of the exact signed distance (CGAL),
  // and the depths of the vertices inside are exact.
  const object::Object apple = object::make_builtin_object(GetParam());
  ASSERT_TRUE(apple.check.watertight);
  const geometry::MeshPredicates exact(apple.mesh, "apple");
  const ObjectDistances mesh(apple.sdf, apple.mesh, "apple");
  PlacedObject o;
  o.sdf = &apple.sdf;
  o.rotation = Eigen::AngleAxisd(0.7, Vec3d(1, 2, 3).normalized()).toRotationMatrix();
  o.translation = Vec3d(0.4, -0.2, 0.9);
  Rng rng(7);
  const int R = int(body::Side::right);
  body::VertexGroups groups;
  std::vector<Vec3d> points;
  const double shells[] = {0.0, 0.005, 0.02};
  std::vector<double> truth_phi;
  while (points.size() < 4000) {
    // A random point of the grown box, pulled towards one of the three thresholds.
    Vec3d q;
    for (int a = 0; a < 3; ++a)
      q[a] = rng.uniform(apple.bounds.lo[a] - 0.03, apple.bounds.hi[a] + 0.03);
    const double phi = exact.signed_distance(q);
    const double t = shells[points.size() % 3];
    if (std::abs(phi - t) > 0.001 && rng.uniform() < 0.9) continue;
    truth_phi.push_back(phi);
    points.push_back(o.rotation * q + o.translation);
  }
  for (std::uint32_t i = 0; i < 4000; ++i) {
    groups.hand[R].push_back(i);
    if (i < 1000) groups.fingertips[R][i / 200].push_back(i);
    if (i >= 1000 && i < 1200) groups.palm[R].push_back(i);
  }
  body::RowMatX3d v(4000, 3);
  for (std::size_t i = 0; i < points.size(); ++i) v.row(Eigen::Index(i)) = points[i].transpose();
  BenchmarkOptions opt;
  SampleTruth truth;
  std::size_t inside = 0;
  double deepest = 0.0;
  for (std::uint32_t i = 0; i < 4000; ++i) {
    if (truth_phi[i] <= opt.object_contact_band) truth.object.push_back(i);
    if (truth_phi[i] < 0) {
      ++inside;
      deepest = std::max(deepest, -truth_phi[i]);
    }
  }
  int tips = 0;
  for (const auto& tip : groups.fingertips[R])
    tips += std::any_of(tip.begin(), tip.end(),
                        [&](std::uint32_t i) { return truth_phi[i] <= opt.contact_distance; });
  ASSERT_GT(inside, 200u);
  ASSERT_GT(truth.object.size(), 1500u);
  const SampleScore s = score_sample(v, groups, o, nullptr, nullptr, truth, opt, &mesh);
  EXPECT_EQ(s.object_contact.predicted, truth.object.size());
  EXPECT_EQ(s.object_contact.true_positives, truth.object.size());
  EXPECT_EQ(s.fingertips, tips);
  EXPECT_DOUBLE_EQ(s.hand_inside_fraction, double(inside) / 4000.0);
  EXPECT_NEAR(s.hand_max_depth, deepest, 1e-6);
  // Touching, one vertex at a time: a fingertip group of one vertex each.
  int mismatched_touch = 0;
  for (std::uint32_t i = 0; i < 4000; i += 7) {
    body::VertexGroups g;
    g.hand[R] = {i};
    g.fingertips[R][0] = {i};
    const SampleScore one = score_sample(v, g, o, nullptr, nullptr, {}, opt, &mesh);
    mismatched_touch += (one.fingertips == 1) != (truth_phi[i] <= opt.contact_distance);
    mismatched_touch += (one.hand_inside_fraction == 1.0) != (truth_phi[i] < 0);
  }
  EXPECT_EQ(mismatched_touch, 0);
}

INSTANTIATE_TEST_SUITE_P(BuiltinObjects, GridDecidedLabels,
                         ::testing::Values("apple", "box", "can"));

TEST(ObjectDistances, LowerBoundsNeverExceedTheDistanceAndAreTightOnConvexObjects) {
  // Random points around each object, at every distance up to 4 cm: the bound from any hint
  // direction (random ones too) is below the exact distance (Embree) of every point; with the
  // grid's gradient as the hint it is within 0.5 mm of it for 90 % of the points 1.5 - 2.5 cm
  // from a convex object (the band's region; measured 91 - 98 %), and never above it for a
  // concave one (the mug: 54 %).
  for (const char* name : {"apple", "box", "can", "mug"}) {
    const object::Object obj = object::make_builtin_object(name);
    const ObjectDistances d(obj.sdf, obj.mesh, name);
    const ObjectDistances off(obj.sdf, obj.mesh, name, false);
    Rng rng(5);
    int near_band = 0, tight = 0;
    for (int n = 0; n < 3000; ++n) {
      Vec3d p;
      for (int a = 0; a < 3; ++a)
        p[a] = rng.uniform(obj.bounds.lo[a] - 0.04, obj.bounds.hi[a] + 0.04);
      const double exact = d.mesh().closest_point(p).distance;
      const Vec3d hint(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      ASSERT_LE(d.lower_bound(p, hint), exact) << name << " " << p.transpose();
      ASSERT_LE(d.lower_bound(p, Vec3d::Zero()), exact) << name;
      EXPECT_EQ(off.lower_bound(p, hint), -std::numeric_limits<double>::infinity());
      Vec3d g;
      const double phi = obj.sdf.value_and_gradient(p, g);
      const double b = d.lower_bound(p, g);
      ASSERT_LE(b, exact) << name << " " << p.transpose();
      if (phi > 0 && exact > 0.015 && exact < 0.025) {
        ++near_band;
        tight += b > exact - 5e-4;
      }
    }
    ASSERT_GT(near_band, 100) << name;
    if (std::string(name) != "mug") {
      EXPECT_GT(tight, 0.9 * near_band) << name;
    }
  }
}

TEST(ObjectDistances, SideFromTheClosestFaceAgreesWithTheRayParity) {
  // Points within 3 mm of the surface of closed objects: where the closest face decides the
  // side, it is the side of the ray parity; it decides for most of them.
  for (const char* name : {"apple", "box", "mug"}) {
    const object::Object obj = object::make_builtin_object(name);
    const ObjectDistances d(obj.sdf, obj.mesh, name);
    Rng rng(9);
    int decided = 0, tried = 0;
    while (tried < 2000) {
      Vec3d p;
      for (int a = 0; a < 3; ++a)
        p[a] = rng.uniform(obj.bounds.lo[a] - 0.005, obj.bounds.hi[a] + 0.005);
      const geometry::ClosestPoint c = d.mesh().closest_point(p);
      if (c.distance > 0.003) continue;
      ++tried;
      const int side = d.side(p, c);
      if (side == 0) continue;
      ++decided;
      ASSERT_EQ(side < 0, d.mesh().inside(p)) << name << " " << p.transpose();
    }
    EXPECT_GT(decided, 1500) << name;
  }
}

TEST(ObjectDistances, CertificatesGiveTheScoresOfTheQueriesToTheBit) {
  // Without the support table (every open label goes to Embree) and with it (most "no face
  // within the band" answers proved by a support plane): 6,000 hand vertices scattered within
  // 3 mm of the band or of the touch distance around a turned object. Every figure equal to the
  // bit, and every label that of the exact distance.
  for (const char* name : {"apple", "box", "mug"}) {
    const object::Object obj = object::make_builtin_object(name);
    const ObjectDistances queries_only(obj.sdf, obj.mesh, name, false);
    const ObjectDistances certified(obj.sdf, obj.mesh, name);
    const geometry::MeshPredicates exact(obj.mesh, name);
    PlacedObject o;
    o.sdf = &obj.sdf;
    o.rotation = Eigen::AngleAxisd(-0.4, Vec3d(3, 1, 2).normalized()).toRotationMatrix();
    o.translation = Vec3d(-0.3, 0.5, 0.8);
    Rng rng(11);
    const int R = int(body::Side::right);
    body::VertexGroups groups;
    body::RowMatX3d v(6000, 3);
    SampleTruth truth;
    for (std::uint32_t n = 0; n < 6000;) {
      Vec3d q;
      for (int a = 0; a < 3; ++a)
        q[a] = rng.uniform(obj.bounds.lo[a] - 0.03, obj.bounds.hi[a] + 0.03);
      const double phi = exact.signed_distance(q);
      const double t = n % 5 == 0 ? 0.005 : 0.02;
      if (std::abs(phi - t) > 0.003) continue;
      v.row(n) = (o.rotation * q + o.translation).transpose();
      groups.hand[R].push_back(n);
      if (n % 5 == 0 && n < 1000) groups.fingertips[R][n / 200].push_back(n);
      if (phi <= 0.02) truth.object.push_back(n);
      ++n;
    }
    const BenchmarkOptions opt;
    const SampleScore a = score_sample(v, groups, o, nullptr, nullptr, truth, opt, &queries_only);
    const SampleScore b = score_sample(v, groups, o, nullptr, nullptr, truth, opt, &certified);
    EXPECT_EQ(a.object_contact.true_positives, truth.object.size()) << name;
    EXPECT_EQ(a.object_contact.predicted, truth.object.size()) << name;
    EXPECT_EQ(b.object_contact.predicted, a.object_contact.predicted) << name;
    EXPECT_EQ(b.object_contact.true_positives, a.object_contact.true_positives) << name;
    EXPECT_EQ(b.hand_sdf_mean, a.hand_sdf_mean) << name;
    EXPECT_EQ(b.hand_inside_fraction, a.hand_inside_fraction) << name;
    EXPECT_EQ(b.hand_max_depth, a.hand_max_depth) << name;
    EXPECT_EQ(b.fingertips, a.fingertips) << name;
    EXPECT_EQ(b.palm, a.palm) << name;
    // Built for another grid: refused.
    const object::Object other = object::make_builtin_object(name);
    PlacedObject elsewhere = o;
    elsewhere.sdf = &other.sdf;
    EXPECT_THROW(score_sample(v, groups, elsewhere, nullptr, nullptr, truth, opt, &certified),
                 Error);
  }
}
