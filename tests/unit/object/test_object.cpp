// Object model: frame, repair, SDF accuracy against the exact mesh distance.
#include <gtest/gtest.h>

#include <cmath>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/object/object.hpp"
#include "mogras/object/procedural_objects.hpp"

namespace mogras::object {
namespace {

/// Unit-free axis-aligned box mesh [lo, hi], outward faces; `skip` drops one face (0..5).
geometry::TriMesh box_mesh(const Vec3d& lo, const Vec3d& hi, int skip = -1) {
  geometry::TriMesh m;
  for (int c = 0; c < 8; ++c)
    m.vertices.push_back(
        Vec3d(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z())
            .cast<float>());
  const std::array<std::array<std::uint32_t, 4>, 6> quads = {
      {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
  for (int q = 0; q < 6; ++q) {
    if (q == skip) continue;
    const auto& f = quads[q];
    m.faces.push_back({f[0], f[1], f[2]});
    m.faces.push_back({f[0], f[2], f[3]});
  }
  return m;
}

struct Errors {
  double at_centres = 0, far_centres = 0, anywhere = 0, near_out = 0, near_in = 0;
};

Errors sdf_errors(const Object& o, int samples) {
  geometry::MeshPredicates pred(o.mesh);
  const auto& f = o.sdf;
  const double h = f.voxel_size();
  Rng rng({7, std::uint64_t(o.mesh.num_faces())});
  Errors e;
  for (int n = 0; n < samples; ++n) {
    const int i = int(rng.uniform_int(0, f.dims()[0] - 1)),
              j = int(rng.uniform_int(0, f.dims()[1] - 1)),
              k = int(rng.uniform_int(0, f.dims()[2] - 1));
    const Vec3d c = f.origin() + h * Vec3d(i + 0.5, j + 0.5, k + 0.5);
    const double ec = pred.signed_distance(c);
    double& slot = std::abs(ec) <= 0.006 ? e.at_centres : e.far_centres;
    slot = std::max(slot, std::abs(f.at(i, j, k) - ec) / std::max(1.0, std::abs(ec) / 0.006));
    // A random point of the grid box and one within 5 mm of the surface.
    const Vec3d p = f.origin() + h * Vec3d(rng.uniform(0.5, f.dims()[0] - 0.5),
                                           rng.uniform(0.5, f.dims()[1] - 0.5),
                                           rng.uniform(0.5, f.dims()[2] - 0.5));
    const double ep = pred.signed_distance(p);
    const double err = std::abs(f.value(p) - ep);
    e.anywhere = std::max(e.anywhere, err);
    if (std::abs(ep) <= 0.005)
      (ep >= 0 ? e.near_out : e.near_in) = std::max(ep >= 0 ? e.near_out : e.near_in, err);
  }
  return e;
}

TEST(ObjectSdf, MatchesExactDistanceSphere) {
  const Object o = make_builtin_object("sphere");
  EXPECT_EQ(o.sdf_stats.sign, SignMethod::pseudonormal);
  const Errors e = sdf_errors(o, 8000);
  const double h = o.sdf.voxel_size();
  EXPECT_LT(e.at_centres, 1e-6);     // exact distances within the band (float rounding)
  EXPECT_LT(e.far_centres, 0.3e-3);  // beyond: upper bounds within 5 % of the distance
  // Trilinear interpolation of a 1-Lipschitz function exact at the centres: |err| <= h sqrt(3)/2.
  EXPECT_LE(e.anywhere, h * std::sqrt(3.0) / 2 + 1e-6);
  EXPECT_LT(e.near_out, 0.2e-3);  // smooth surface: far below the bound
  EXPECT_LT(e.near_in, 0.2e-3);
  std::printf("sphere: far centres %.3g mm (relative to d / 6 mm)\n", e.far_centres * 1e3);
  std::printf("sphere: centres %.2g, anywhere %.3g mm, near outside %.3g mm, inside %.3g mm\n",
              e.at_centres, e.anywhere * 1e3, e.near_out * 1e3, e.near_in * 1e3);
}

TEST(ObjectSdf, MatchesExactDistanceMug) {
  const Object o = make_builtin_object("mug");
  const Errors e = sdf_errors(o, 8000);
  const double h = o.sdf.voxel_size();
  EXPECT_LT(e.at_centres, 1e-6);
  EXPECT_LT(e.far_centres, 0.3e-3);
  EXPECT_LE(e.anywhere, h * std::sqrt(3.0) / 2 + 1e-6);
  // Outside: creases (rim, handle joints) and the medial axis of the hole; inside the 5 mm
  // wall the medial axis lies 2.5 mm deep, where the interpolated |x|-kink errs most.
  EXPECT_LT(e.near_out, 0.7e-3);
  EXPECT_LT(e.near_in, 1.2e-3);
  std::printf("mug: far centres %.3g mm (relative to d / 6 mm)\n", e.far_centres * 1e3);
  std::printf("mug: centres %.2g, anywhere %.3g mm, near outside %.3g mm, inside %.3g mm\n",
              e.at_centres, e.anywhere * 1e3, e.near_out * 1e3, e.near_in * 1e3);
}

TEST(ObjectSdf, GradientPointsOutwardWithUnitLength) {
  const Object o = make_builtin_object("sphere");
  const Vec3d c(0, 0, 0.035);
  Rng rng({3});
  for (int n = 0; n < 200; ++n) {
    Vec3d d(rng.normal(), rng.normal(), rng.normal());
    d.normalize();
    const Vec3d p = c + (0.035 + rng.uniform(-0.004, 0.004)) * d;
    Vec3d g;
    o.sdf.value_and_gradient(p, g);
    EXPECT_NEAR(g.norm(), 1.0, 0.05);
    EXPECT_GT(g.normalized().dot(d), 0.99);
  }
}

TEST(ObjectSdf, IndependentOfThreadCount) {
  const auto mesh = make_builtin_mesh("torus");
  ObjectOptions opt;
  opt.sdf_voxel_size = 0.003;
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
#endif
  const auto a = signed_distance_field(mesh, opt);
#ifdef _OPENMP
  omp_set_num_threads(3);
#endif
  const auto b = signed_distance_field(mesh, opt);
#ifdef _OPENMP
  omp_set_num_threads(saved);
#endif
  ASSERT_EQ(a.values().size(), b.values().size());
  for (std::size_t i = 0; i < a.values().size(); ++i) ASSERT_EQ(a.values()[i], b.values()[i]) << i;
}

TEST(ObjectModel, FrameBaseAtZeroCentredAndRecorded) {
  const Vec3d lo(1.0, -2.0, 0.5), hi(1.1, -1.94, 0.53);
  const auto mesh = box_mesh(lo, hi);
  ObjectOptions opt;
  opt.sdf_voxel_size = 0.004;
  const Object o = make_object(mesh, "b", "test", "box", opt);
  EXPECT_NEAR(o.bounds.lo.z(), 0, 1e-7);
  EXPECT_NEAR(o.bounds.lo.x() + o.bounds.hi.x(), 0, 1e-6);
  EXPECT_NEAR(o.bounds.lo.y() + o.bounds.hi.y(), 0, 1e-6);
  EXPECT_TRUE(o.check.watertight);
  EXPECT_NEAR(o.volume, 0.1 * 0.06 * 0.03, 1e-9);
  EXPECT_NEAR(o.centroid.z(), 0.015, 1e-6);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3d p = (o.source_to_object * mesh.vertices[v].cast<double>().homogeneous()).head<3>();
    EXPECT_NEAR((p - o.mesh.vertices[v].cast<double>()).norm(), 0, 1e-6);
  }
  // Inside the box the SDF is minus the distance to the nearest face.
  EXPECT_NEAR(o.sdf.value(Vec3d(0, 0, 0.015)), -0.015, 1e-6);
  EXPECT_NEAR(o.sdf.value(Vec3d(0, 0, 0.04)), 0.01, 1e-6);
}

TEST(ObjectModel, InwardFacesAreFlipped) {
  auto mesh = box_mesh(Vec3d(0, 0, 0), Vec3d(0.05, 0.05, 0.05));
  for (auto& f : mesh.faces) std::swap(f[1], f[2]);
  ObjectOptions opt;
  opt.sdf_voxel_size = 0.004;
  const Object o = make_object(mesh, "b", "test", "box", opt);
  EXPECT_TRUE(o.check.outward);
  EXPECT_NEAR(o.volume, 1.25e-4, 1e-9);
  EXPECT_LT(o.sdf.value(Vec3d(0, 0, 0.025)), -0.02);
}

TEST(ObjectModel, HolesAreFilledSoTheInsideIsInside) {
  auto mesh = box_mesh(Vec3d(0, 0, 0), Vec3d(0.06, 0.05, 0.04), /*skip bottom*/ 0);
  EXPECT_EQ(geometry::edge_stats(mesh).border_edges, 4u);
  ObjectOptions opt;
  opt.sdf_voxel_size = 0.004;
  const Object o = make_object(mesh, "open", "test", "box", opt);
  EXPECT_EQ(o.check.input_border_edges, 4u);
  EXPECT_EQ(o.check.holes_filled, 1u);
  EXPECT_TRUE(o.check.watertight);
  EXPECT_NEAR(o.volume, 0.06 * 0.05 * 0.04, 1e-9);
  EXPECT_NEAR(o.sdf.value(Vec3d(0, 0, 0.02)), -0.02, 1e-6);
  EXPECT_GT(o.sdf.value(Vec3d(0, 0, -0.01)), 0.0099);
}

TEST(ObjectModel, OpenMeshWithoutRepairUsesRayParity) {
  auto mesh = box_mesh(Vec3d(0, 0, 0), Vec3d(0.06, 0.05, 0.04), 0);
  ObjectOptions opt;
  opt.sdf_voxel_size = 0.005;
  opt.fill_holes = false;
  const Object o = make_object(mesh, "open", "test", "box", opt);
  EXPECT_FALSE(o.check.watertight);
  EXPECT_EQ(o.sdf_stats.sign, SignMethod::ray_parity);
  EXPECT_LT(o.sdf.value(Vec3d(0, 0, 0.02)), -0.015);  // centre: inside
  EXPECT_GT(o.sdf.value(Vec3d(0, 0, 0.06)), 0.015);   // above: outside
  EXPECT_GT(o.sdf.value(Vec3d(0.06, 0, 0.02)), 0.025);
}

TEST(ObjectModel, BadOptionsAndMeshes) {
  const auto mesh = box_mesh(Vec3d(0, 0, 0), Vec3d(0.05, 0.05, 0.05));
  ObjectOptions opt;
  opt.sdf_voxel_size = 0;
  EXPECT_THROW(signed_distance_field(mesh, opt), ConfigError);
  opt = {};
  opt.sign_rays = 4;
  EXPECT_THROW(signed_distance_field(mesh, opt), ConfigError);
  opt = {};
  opt.sdf_voxel_size = 1e-5;
  EXPECT_THROW(signed_distance_field(mesh, opt), ConfigError);  // above max_sdf_voxels
  EXPECT_THROW(make_object(geometry::TriMesh{}, "e", "empty.ply", "x"), InputError);
}

}  // namespace
}  // namespace mogras::object
