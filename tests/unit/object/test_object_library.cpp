// Object library: real meshes (PLY binary/ASCII, OBJ), holes, sizes and units, rest pose.
#include <gtest/gtest.h>

#include <cmath>

#include "expect_error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/geometry/ray_caster.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/object/object_library.hpp"
#include "test_paths.hpp"

namespace mogras::object {
namespace {

TEST(ObjectLibrary, BunnyHolesFilledAndInsideIsInside) {
  MOGRAS_REQUIRE_REAL_FILE(path, "objects/bunny_binary.ply");
  LibraryOptions opt;
  opt.up_axis = "+y";  // the Stanford bunny is Y-up
  const Object o = load_object(path, opt);
  EXPECT_EQ(o.id, "bunny_binary");
  EXPECT_EQ(o.check.input_border_edges, 223u);
  EXPECT_EQ(o.check.holes_filled, 5u);
  EXPECT_TRUE(o.check.watertight);
  EXPECT_TRUE(o.check.outward);
  EXPECT_EQ(o.sdf_stats.sign, SignMethod::pseudonormal);
  EXPECT_NEAR(o.bounds.lo.z(), 0, 1e-7);
  EXPECT_NEAR(o.bounds.size().z(), 0.154, 0.002);  // Y extent of the file: now the height
  // The holes are at the bottom: the fan centres (appended last) lie low.
  for (std::size_t v = o.mesh.num_vertices() - 5; v < o.mesh.num_vertices(); ++v)
    EXPECT_LT(o.mesh.vertices[v].z(), 0.03) << v;
  // Known inside: the centre of mass of the body; far outside: the grid corners.
  const double dc = o.sdf.value(o.centroid);
  EXPECT_LT(dc, -0.02);
  geometry::MeshPredicates pred(o.mesh);
  EXPECT_NEAR(-dc, std::sqrt(pred.squared_distance(o.centroid)), 1e-3);
  EXPECT_GT(o.sdf.value(o.bounds.lo - Vec3d::Constant(0.02)), 0.02);
  EXPECT_GT(o.sdf.value(o.bounds.hi + Vec3d(0.02, 0, 0)), 0.015);
  // The sign agrees with ray parity on the ORIGINAL open scan (majority of 3 rays; a ray
  // through a hole can flip one vote) away from the surface and the holes.
  const auto original = io::read_mesh(path);
  geometry::TriMesh moved = original;
  for (auto& v : moved.vertices)
    v = (o.source_to_object * v.cast<double>().homogeneous()).head<3>().cast<float>();
  geometry::RayCaster rays(moved);
  Rng rng({11});
  int agree = 0, tested = 0;
  for (int n = 0; n < 3000; ++n) {
    const Vec3d p(rng.uniform(o.bounds.lo.x(), o.bounds.hi.x()),
                  rng.uniform(o.bounds.lo.y(), o.bounds.hi.y()),
                  rng.uniform(0.02, o.bounds.hi.z()));
    const double d = o.sdf.value(p);
    if (std::abs(d) < 0.003) continue;
    ++tested;
    agree += (d < 0) == rays.inside(p);
  }
  EXPECT_GT(tested, 1000);
  EXPECT_GE(agree, tested * 0.99) << agree << " of " << tested;
}

TEST(ObjectLibrary, AsciiAndBinaryBunnyGiveTheSameObject) {
  MOGRAS_REQUIRE_REAL_FILE(bin, "objects/bunny_binary.ply");
  MOGRAS_REQUIRE_REAL_FILE(asc, "objects/bunny_ascii.ply");
  LibraryOptions opt;
  opt.object.sdf_voxel_size = 0.004;
  const Object a = load_object(bin, opt), b = load_object(asc, opt);
  EXPECT_EQ(a.mesh.num_faces(), b.mesh.num_faces());
  EXPECT_NEAR((a.bounds.size() - b.bounds.size()).norm(), 0, 1e-5);
  EXPECT_NEAR(a.volume, b.volume, 1e-8);
  EXPECT_GT(a.volume, 7e-4);  // the bunny: about 0.76 litres
  EXPECT_LT(a.volume, 8e-4);
}

TEST(ObjectLibrary, MustardBottleObj) {
  MOGRAS_REQUIRE_REAL_FILE(path, "objects/ycb_mustard_bottle.obj");
  LibraryOptions opt;
  opt.object.sdf_voxel_size = 0.003;
  const Object o = load_object(path, opt);
  EXPECT_TRUE(o.check.watertight);
  EXPECT_EQ(o.check.holes_filled, 0u);
  EXPECT_NEAR(o.bounds.size().z(), 0.192, 0.002);
  EXPECT_LT(o.sdf.value(o.centroid), -0.015);
  EXPECT_NEAR(o.volume, 6.12e-4, 0.1e-4);
}

TEST(ObjectLibrary, TooLargeIsRejectedWithAUnitGuessOrRescaled) {
  MOGRAS_REQUIRE_REAL_FILE(path, "objects/ycb_mustard_bottle.obj");
  LibraryOptions opt;
  opt.unit_scale = 100;  // as if the file were in centimetres
  test::expect_input_error([&] { load_object(path, opt); },
                           {"ycb_mustard_bottle.obj", "diagonal is 22", "max_size = 0.3",
                            "centimetres", "unit_scale = 0.01"});
  opt.unit_scale = 1000;
  test::expect_input_error([&] { load_object(path, opt); }, {"millimetres"});
  opt.unit_scale = 0.01;
  test::expect_input_error([&] { load_object(path, opt); }, {"below objects.min_size"});
  opt.unit_scale = 100;
  opt.size_policy = SizePolicy::rescale;
  opt.size_measure = SizeMeasure::largest_extent;
  opt.object.sdf_voxel_size = 0.005;
  const Object o = load_object(path, opt);
  EXPECT_NEAR(o.max_extent(), 0.3, 1e-5);
  const double det = o.source_to_object.topLeftCorner<3, 3>().determinant();
  EXPECT_NEAR(std::cbrt(det), 0.3 / 0.192, 0.02);
}

TEST(ObjectLibrary, UpAxisRotations) {
  for (const char* up : {"+z", "-z", "+y", "-y", "+x", "-x"}) {
    const Mat3d R = up_axis_rotation(up);
    EXPECT_NEAR(R.determinant(), 1, 1e-12);
    Vec3d a = Vec3d::Zero();
    a[up[1] - 'x'] = up[0] == '+' ? 1 : -1;
    EXPECT_NEAR((R * a - Vec3d::UnitZ()).norm(), 0, 1e-12) << up;
  }
  EXPECT_NEAR((up_axis_rotation("+y") * Vec3d::UnitZ() + Vec3d::UnitY()).norm(), 0, 1e-12);
  EXPECT_THROW(up_axis_rotation("up"), ConfigError);
}

TEST(ObjectLibrary, UpAxisDetectedFromTheMostStableAxisAlignedRest) {
  // The real files: the Stanford bunny is Y-up, the YCB mustard bottle Z-up.
  MOGRAS_REQUIRE_REAL_FILE(bunny, "objects/bunny_binary.ply");
  MOGRAS_REQUIRE_REAL_FILE(ascii, "objects/bunny_ascii.ply");
  MOGRAS_REQUIRE_REAL_FILE(mustard, "objects/ycb_mustard_bottle.obj");
  std::array<double, 6> margins{};
  EXPECT_EQ(detect_up_axis(io::read_mesh(bunny), &margins), "+y");
  EXPECT_GT(margins[1], 0.01);  // its base holds the centre of mass a centimetre inside
  EXPECT_EQ(detect_up_axis(io::read_mesh(ascii)), "+y");
  const geometry::TriMesh bottle = io::read_mesh(mustard);
  EXPECT_EQ(detect_up_axis(bottle), "+z");
  // The bottle turned so that its up is -X (then +Y): detected as such.
  for (const char* up : {"-x", "+y"}) {
    geometry::TriMesh turned = bottle;
    const Mat3d R = up_axis_rotation(up).transpose();  // takes +Z to `up`
    for (auto& v : turned.vertices) v = (R * v.cast<double>()).cast<float>();
    EXPECT_EQ(detect_up_axis(turned), up);
  }
  // Loaded with "auto": upright, as with the explicit axis.
  LibraryOptions opt;
  opt.object.sdf_voxel_size = 0.005;
  const Object a = load_object(bunny, opt);
  opt.up_axis = "y";  // the short form of +y
  const Object b = load_object(bunny, opt);
  EXPECT_NEAR((a.bounds.size() - b.bounds.size()).norm(), 0, 1e-9);
  EXPECT_NEAR(a.bounds.size().z(), 0.154, 0.002);
  // A cube stays as it is; a 10 x 2 x 5 cm box rests on its 10 x 5 face.
  const auto box = [](const Vec3d& hi) {
    geometry::TriMesh m;
    for (int c = 0; c < 8; ++c)
      m.vertices.push_back(
          Vec3d(c & 1 ? hi.x() : 0.0, c & 2 ? hi.y() : 0.0, c & 4 ? hi.z() : 0.0).cast<float>());
    const std::array<std::array<std::uint32_t, 4>, 6> quads = {
        {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
    for (const auto& f : quads) {
      m.faces.push_back({f[0], f[1], f[2]});
      m.faces.push_back({f[0], f[2], f[3]});
    }
    return m;
  };
  EXPECT_EQ(detect_up_axis(box(Vec3d(0.05, 0.05, 0.05))), "+z");
  EXPECT_EQ(detect_up_axis(box(Vec3d(0.1, 0.02, 0.05)), &margins), "+y");
  EXPECT_NEAR(margins[0], 0.01, 1e-9);   // on the 10 x 2 face: 1 cm
  EXPECT_NEAR(margins[1], 0.025, 1e-9);  // on the 10 x 5 face: 2.5 cm
  opt.up_axis = "sideways";
  EXPECT_THROW(validate(opt), ConfigError);
}

TEST(ObjectLibrary, StableRestOnTheLargestFaceOfABox) {
  // 10 x 2 x 5 cm box standing on its 10 x 2 face: the most stable rest is the 10 x 5 face.
  geometry::TriMesh m;
  const Vec3d lo(0, 0, 0), hi(0.1, 0.02, 0.05);
  for (int c = 0; c < 8; ++c)
    m.vertices.push_back(
        Vec3d(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z())
            .cast<float>());
  const std::array<std::array<std::uint32_t, 4>, 6> quads = {
      {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
  for (const auto& f : quads) {
    m.faces.push_back({f[0], f[1], f[2]});
    m.faces.push_back({f[0], f[2], f[3]});
  }
  double stability = 0;
  const Mat3d R = stable_rest_rotation(m, &stability);
  EXPECT_NEAR(stability, 0.025, 1e-9);
  Box3d b;
  for (const auto& v : m.vertices) b.extend(R * v.cast<double>());
  EXPECT_NEAR(b.size().z(), 0.02, 1e-9);
  const auto dir = test::scratch_dir();
  io::write_mesh(dir / "tall.ply", m);
  LibraryOptions opt;
  opt.stable_rest = true;
  opt.object.sdf_voxel_size = 0.004;
  const Object o = load_object(dir / "tall.ply", opt);
  EXPECT_NEAR(o.bounds.size().z(), 0.02, 1e-6);
}

TEST(ObjectLibrary, LoadObjectsMixesBuiltinsAndFilesWithUniqueIds) {
  MOGRAS_REQUIRE_REAL_FILE(path, "objects/ycb_mustard_bottle.obj");
  LibraryOptions opt;
  opt.object.sdf_voxel_size = 0.005;
  const auto objs = load_objects({"builtin:can", path.string(), path.string()}, opt);
  ASSERT_EQ(objs.size(), 3u);
  EXPECT_EQ(objs[0].id, "can");
  EXPECT_EQ(objs[0].source, "builtin");
  EXPECT_EQ(objs[1].id, "ycb_mustard_bottle");
  EXPECT_EQ(objs[2].id, "ycb_mustard_bottle_2");
  // A file whose stem is a suffixed id does not collide: the next free suffix is taken.
  const auto ids = [](const std::vector<std::string>& names) {
    std::vector<Object> taken;
    for (const auto& n : names) {
      Object o;
      o.id = unique_object_id(taken, n);
      taken.push_back(o);
    }
    std::vector<std::string> out;
    for (const auto& o : taken) out.push_back(o.id);
    return out;
  };
  EXPECT_EQ(ids({"mug", "mug", "mug_2", "mug", "cup"}),
            (std::vector<std::string>{"mug", "mug_2", "mug_2_2", "mug_3", "cup"}));
  EXPECT_THROW(load_objects({"builtin:teapot"}, opt), ConfigError);
  test::expect_input_error([&] { load_objects({"/nonexistent/x.ply"}, opt); }, {"x.ply"});
}

}  // namespace
}  // namespace mogras::object
