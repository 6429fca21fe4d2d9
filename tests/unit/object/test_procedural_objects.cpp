// Built-in shapes: closed, manifold, outward, no self-intersections, in range, deterministic.
#include <gtest/gtest.h>

#include <cmath>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/object/procedural_objects.hpp"

namespace mogras::object {
namespace {

class BuiltinShape : public ::testing::TestWithParam<std::string> {};

TEST_P(BuiltinShape, ClosedManifoldOutwardNoSelfIntersectionInRange) {
  const auto m = make_builtin_mesh(GetParam());
  geometry::MeshPredicates pred(m, GetParam());
  EXPECT_TRUE(pred.is_manifold()) << GetParam();
  ASSERT_TRUE(pred.is_polygon_mesh());
  EXPECT_FALSE(pred.has_self_intersections()) << GetParam();
  EXPECT_GT(pred.volume(), 0) << "outward normals";
  const Box3d b = m.bounds();
  EXPECT_NEAR(b.lo.z(), 0, 1e-7);
  EXPECT_NEAR(b.lo.x() + b.hi.x(), 0, 1e-6);
  EXPECT_NEAR(b.lo.y() + b.hi.y(), 0, 1e-6);
  EXPECT_GE(b.size().maxCoeff(), 0.05);
  EXPECT_LE(b.size().maxCoeff(), 0.25);
  EXPECT_LT(m.num_faces(), 20000u);
  std::printf("%s: %zu faces, %.3f x %.3f x %.3f m, %.1f cm^3\n", GetParam().c_str(), m.num_faces(),
              b.size().x(), b.size().y(), b.size().z(), pred.volume() * 1e6);
}

INSTANTIATE_TEST_SUITE_P(All, BuiltinShape, ::testing::ValuesIn(builtin_object_names()),
                         [](const auto& param_info) { return param_info.param; });

TEST(BuiltinShapes, KnownVolumesAndSizeParameters) {
  ShapeParams p;
  p.width = 0.06;
  const auto s = make_builtin_mesh("sphere", p);
  geometry::MeshPredicates ps(s);
  EXPECT_NEAR(ps.volume(), 4.0 / 3.0 * kPi * 0.03 * 0.03 * 0.03, 0.02 * 1.13e-4);
  EXPECT_NEAR(s.bounds().size().z(), 0.06, 0.001);
  p = {};
  p.width = 0.05;
  p.height = 0.1;
  const auto c = make_builtin_mesh("can", p);
  geometry::MeshPredicates pc(c);
  // Cylinder minus the rounded edges (3 mm): within 3 %.
  const double cyl = kPi * 0.025 * 0.025 * 0.1;
  EXPECT_NEAR(pc.volume(), cyl, 0.03 * cyl);
  EXPECT_NEAR(c.bounds().size().x(), 0.05, 0.001);
  EXPECT_NEAR(c.bounds().size().z(), 0.1, 0.001);
  p = {};
  p.width = 0.1;
  p.depth = 0.06;
  p.height = 0.04;
  const auto bx = make_builtin_mesh("box", p);
  EXPECT_NEAR(bx.bounds().size().x(), 0.1, 0.002);
  EXPECT_NEAR(bx.bounds().size().y(), 0.06, 0.002);
  EXPECT_NEAR(bx.bounds().size().z(), 0.04, 0.002);
}

TEST(BuiltinShapes, Deterministic) {
  const auto a = make_builtin_mesh("banana"), b = make_builtin_mesh("banana");
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.faces, b.faces);
  for (std::size_t i = 0; i < a.vertices.size(); ++i) ASSERT_EQ(a.vertices[i], b.vertices[i]);
}

TEST(BuiltinShapes, BadNamesAndSizes) {
  try {
    make_builtin_mesh("teapot");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("teapot"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("mug"), std::string::npos);
  }
  ShapeParams p;
  p.width = -1;
  EXPECT_THROW(make_builtin_mesh("can", p), ConfigError);
  p = {};
  p.width = 0.03;
  p.wall = 0.02;
  EXPECT_THROW(make_builtin_mesh("cup", p), ConfigError);
}

TEST(BuiltinShapes, MarchingTetrahedraOfASphereIsClosed) {
  const auto m = polygonize([](const Vec3d& p) { return p.norm() - 0.02; },
                            Box3d{Vec3d::Constant(-0.02), Vec3d::Constant(0.02)}, 0.004);
  geometry::MeshPredicates pred(m);
  EXPECT_TRUE(pred.is_manifold());
  EXPECT_FALSE(pred.has_self_intersections());
  for (const auto& v : m.vertices) EXPECT_NEAR(v.norm(), 0.02, 0.0005);
}

}  // namespace
}  // namespace mogras::object
