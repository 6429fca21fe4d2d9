#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "expect_error.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/io/obj.hpp"
#include "ply_test_writer.hpp"
#include "test_paths.hpp"

namespace {

using mogras::Face;
using mogras::InputError;
using mogras::geometry::TriMesh;
using mogras::test::expect_input_error;

std::filesystem::path obj_file(const std::string& name, const std::string& text) {
  const auto p = mogras::test::scratch_dir() / name;
  mogras::test::write_bytes(p, text);
  return p;
}

TEST(ObjRead, AllIndexFormsNegativesPolygonsAndIgnoredStatements) {
  const std::string text =
      "# a comment\r\n"
      "mtllib thing.mtl\r\n"
      "o thing\r\n"
      "v 0 0 0\r\n"
      "v 1 0 0 1.0\r\n"  // with w
      "v 1 1 0   # inline comment\r\n"
      "v 0 1 0\r\n"
      "v 0.5 0.5 \\\r\n"  // continued line
      "  2.5\r\n"
      "vt 0 0\r\nvt 1 0\r\nvt 1 1 0\r\n"
      "vn 0 0 1\r\n"
      "g group1\r\ns off\r\nusemtl red\r\n"
      "f 1 2 3\r\n"              // a
      "f 1/1 3/3 4/2\r\n"        // a/b
      "f 1//1 2//1 5//1\r\n"     // a//c
      "f 2/2/1 3/3/1 5/1/1\r\n"  // a/b/c
      "f -2 -1 -4\r\n"           // negative: 4 5 2
      "f 1 2 3 4 5\r\n"          // pentagon -> 3 triangles
      "l 1 2\r\np 3\r\n"
      "v 9 9 9\r\nv 9 8 9\r\nv 8 9 9\r\n"
      "f -3/-1/-1 -2/-2/-1 \\\n -1/-3/-1\n";  // relative to the vertices defined so far
  const TriMesh m = mogras::io::read_obj(obj_file("forms.obj", text));
  ASSERT_EQ(m.num_vertices(), 8u);
  EXPECT_EQ(m.vertices[1], mogras::Vec3f(1, 0, 0));
  EXPECT_EQ(m.vertices[4], mogras::Vec3f(0.5f, 0.5f, 2.5f));
  const std::vector<Face> want = {{0, 1, 2}, {0, 2, 3}, {0, 1, 4}, {1, 2, 4}, {3, 4, 1},
                                  {0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {5, 6, 7}};
  EXPECT_EQ(m.faces, want);
  EXPECT_TRUE(m.colors.empty());
  EXPECT_TRUE(m.normals.empty());
}

TEST(ObjRead, VertexColoursKeptOnlyWhenEveryVertexHasThem) {
  TriMesh m = mogras::io::read_obj(
      obj_file("col.obj", "v 0 0 0 1 0 0.5\nv 1 0 0 0 1 0\nv 0 1 0 1.0 0 0 1\nf 1 2 3\n"));
  ASSERT_EQ(m.colors.size(), 3u);
  EXPECT_EQ(m.colors[0], (std::array<std::uint8_t, 4>{255, 0, 128, 255}));
  EXPECT_EQ(m.colors[2], (std::array<std::uint8_t, 4>{0, 0, 255, 255}));  // x y z w r g b
  m = mogras::io::read_obj(obj_file("col255.obj", "v 0 0 0 200 0 7\nv 1 0 0 0 1 0\n"));
  EXPECT_EQ(m.colors[0], (std::array<std::uint8_t, 4>{200, 0, 7, 255}));
  m = mogras::io::read_obj(obj_file("part.obj", "v 0 0 0 1 0 0.5\nv 1 0 0\n"));
  EXPECT_TRUE(m.colors.empty());
}

TEST(ObjRead, ErrorsNameFileAndLine) {
  expect_input_error([] { mogras::io::read_obj(mogras::test::scratch_dir() / "none.obj"); },
                     {"none.obj", "not found"});
  const std::string head = "# test\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";  // line 5 is next
  const struct {
    const char* name;
    std::string body;
    std::vector<std::string> frags;
  } cases[] = {
      {"num.obj", "v 1 x 3\n", {"line 5", "'x'"}},
      {"vfew.obj", "v 1 2\n", {"line 5", "2 values"}},
      {"vmany.obj", "v 1 2 3 4 5 6 7 8\n", {"line 5", "too many"}},
      {"range.obj", "f 1 2 9\n", {"line 5", "vertex index 9", "3 defined"}},
      {"neg.obj", "f -1 -2 -4\n", {"line 5", "vertex index -4"}},
      {"zero.obj", "f 0 1 2\n", {"line 5", "index 0"}},
      {"two.obj", "\n\nf 1 2\n", {"line 7", "at least 3"}},
      {"vt.obj", "vt 0 0\nf 1/1 2/2 3/1\n", {"line 6", "texture coordinate index 2"}},
      {"vn.obj", "f 1//1 2//1 3//1\n", {"line 5", "normal index 1"}},
      {"vnfew.obj", "vn 0 1\n", {"line 5", "'vn'"}},
      {"slash.obj", "vt 0 0\nvn 0 0 1\nf 1/1/1/1 2/1/1 3/1/1\n", {"line 7", "malformed"}},
      {"badidx.obj", "f 1 2 3x\n", {"line 5", "'3x'"}},
      {"cont.obj", "v 0 0 \\\n 0 \\\n 0\nf 1 2 \\\n  99\n", {"line 8", "99"}},
      {"inf.obj", "v 1 inf 0\n", {"line 5", "finite"}},
  };
  for (const auto& c : cases) {
    const auto p = obj_file(c.name, head + c.body);
    try {
      mogras::io::read_obj(p);
      ADD_FAILURE() << c.name << ": no InputError";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.name), std::string::npos) << msg;
      for (const auto& f : c.frags)
        EXPECT_NE(msg.find(f), std::string::npos) << c.name << ": '" << f << "' not in " << msg;
    }
  }
}

TEST(ObjWrite, RoundTripThroughWriteMeshAndReadMesh) {
  mogras::Rng rng(11);
  TriMesh m;
  for (int i = 0; i < 300; ++i) {
    m.vertices.emplace_back(static_cast<float>(rng.normal()), static_cast<float>(rng.uniform()),
                            static_cast<float>(rng.uniform(-1e-3, 1e3)));
    m.colors.push_back({static_cast<std::uint8_t>(rng.uniform_int(0, 255)),
                        static_cast<std::uint8_t>(rng.uniform_int(0, 255)),
                        static_cast<std::uint8_t>(rng.uniform_int(0, 255)), 255});
  }
  for (int f = 0; f < 500; ++f)
    m.faces.push_back({static_cast<std::uint32_t>(rng.uniform_int(0, 299)),
                       static_cast<std::uint32_t>(rng.uniform_int(0, 299)),
                       static_cast<std::uint32_t>(rng.uniform_int(0, 299))});
  const auto dir = mogras::test::scratch_dir();
  for (const char* name : {"rt.obj", "RT.OBJ", "rt.ply", "Rt.Ply"}) {
    mogras::io::write_mesh(dir / name, m);
    const TriMesh back = mogras::io::read_mesh(dir / name);
    EXPECT_EQ(back.vertices, m.vertices) << name;
    EXPECT_EQ(back.faces, m.faces) << name;
    EXPECT_EQ(back.colors, m.colors) << name;
  }
  expect_input_error([&] { mogras::io::read_mesh(dir / "rt.stl"); }, {"rt.stl", ".stl"});
  EXPECT_THROW(mogras::io::write_mesh(dir / "rt.stl", m), mogras::Error);
}

}  // namespace

TEST(ObjRobustness, CorruptedFilesThrowInputErrorOrLoad) {
  const std::string good =
      "v 0 0 0\nv 1 0 0\nv 1 1 0 0.5 0.5 0.5\nv 0 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\n"
      "f 1/1/1 2/2/1 3/1/1 4/2/1\nf -1 -2 -3\nf 1//1 3//1 4//1\n";
  mogras::Rng rng(5);
  const auto p = mogras::test::scratch_dir() / "fuzz.obj";
  int errors = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string bad = good;
    const char pool[] = {'\0', '/', '-', ' ', '\n', '\\', '#', '9', 'x', '0'};
    for (int e = 0; e < 2; ++e)
      bad[static_cast<std::size_t>(rng.uniform_int(0, bad.size() - 1))] =
          pool[rng.uniform_int(0, 9)];
    mogras::test::write_bytes(p, bad);
    try {
      const TriMesh m = mogras::io::read_obj(p);
      EXPECT_NO_THROW(m.validate("fuzz"));
    } catch (const InputError& e) {
      ++errors;
      EXPECT_NE(std::string(e.what()).find("fuzz.obj: line "), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(errors, 50);
}
