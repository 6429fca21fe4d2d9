#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mogras/io/mesh_io.hpp"
#include "mogras/io/obj.hpp"
#include "mogras/io/ply.hpp"
#include "ply_test_writer.hpp"
#include "test_paths.hpp"

namespace {

using mogras::geometry::TriMesh;
using mogras::io::PlyData;

void expect_indices_valid(const TriMesh& m) {
  std::size_t bad = 0;
  for (const auto& f : m.faces)
    for (auto i : f) bad += i >= m.num_vertices();
  EXPECT_EQ(bad, 0u);
  EXPECT_NO_THROW(m.validate("real mesh"));
}

// Re-emits a PlyData through the independent test writer.
std::string reencode(const PlyData& d, mogras::test::TFormat f) {
  std::vector<mogras::test::TElem> elems;
  for (const auto& e : d.elements) {
    mogras::test::TElem t{e.name, {}, {}};
    for (const auto& p : e.properties) t.props.push_back({p.name, p.type, p.is_list, p.count_type});
    for (std::size_t r = 0; r < e.count; ++r) {
      t.rows.emplace_back();
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        if (e.properties[k].is_list) {
          const auto b = e.list_offsets[k][r], en = e.list_offsets[k][r + 1];
          t.rows.back().emplace_back(e.list_values[k].begin() + b, e.list_values[k].begin() + en);
        } else {
          t.rows.back().push_back({e.columns[k][r]});
        }
      }
    }
    elems.push_back(std::move(t));
  }
  return mogras::test::make_ply(elems, f);
}

TEST(RealMeshes, BunnyBinary) {
  MOGRAS_REQUIRE_REAL_FILE(path, "objects/bunny_binary.ply");
  const PlyData h = mogras::io::read_ply_header(path);
  ASSERT_EQ(h.elements.size(), 2u);
  EXPECT_EQ(h.elements[0].count, 34834u);
  EXPECT_EQ(h.elements[1].count, 69451u);

  const PlyData d = mogras::io::read_ply(path);
  EXPECT_EQ(d.format, "binary_little_endian");
  const TriMesh m = mogras::io::mesh_from_ply(d, path.string());
  EXPECT_EQ(m.num_vertices(), 34834u);
  EXPECT_EQ(m.num_faces(), 69451u);  // all triangles
  expect_indices_valid(m);
  const auto size = m.bounds().size();
  EXPECT_NEAR(size.maxCoeff(), 0.155, 0.002);
  EXPECT_NEAR(size.x(), 0.15570, 1e-4);
  EXPECT_NEAR(size.y(), 0.15433, 1e-4);
  EXPECT_NEAR(size.z(), 0.12067, 1e-4);
  EXPECT_GT(mogras::geometry::surface_area(m), 0.05);  // ~0.057 m^2 for the bunny
  EXPECT_LT(mogras::geometry::surface_area(m), 0.065);
}

TEST(RealMeshes, BunnyAsciiWithExtraPropertiesMatchesBinary) {
  MOGRAS_REQUIRE_REAL_FILE(ascii_path, "objects/bunny_ascii.ply");
  MOGRAS_REQUIRE_REAL_FILE(binary_path, "objects/bunny_binary.ply");
  const PlyData d = mogras::io::read_ply(ascii_path);
  EXPECT_EQ(d.format, "ascii");
  const auto* v = d.find("vertex");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->count, 35947u);
  for (const char* extra : {"confidence", "intensity"}) {
    const int k = v->find(extra);
    ASSERT_GE(k, 0) << extra;
    ASSERT_EQ(v->columns[k].size(), 35947u);
    for (double x : v->columns[k]) ASSERT_TRUE(x >= 0.0 && x <= 1.0) << extra << " " << x;
  }
  EXPECT_EQ(d.find("face")->properties[0].count_type, mogras::io::PlyType::uint8);
  EXPECT_EQ(d.find("face")->properties[0].type, mogras::io::PlyType::int32);

  const TriMesh a = mogras::io::read_mesh(ascii_path);
  const TriMesh b = mogras::io::read_mesh(binary_path);
  EXPECT_EQ(a.num_vertices(), 35947u);
  EXPECT_EQ(a.num_faces(), 69451u);
  expect_indices_valid(a);
  // The same bunny: bounding boxes agree to well below a millimetre.
  const auto ba = a.bounds(), bb = b.bounds();
  EXPECT_LT((ba.lo - bb.lo).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((ba.hi - bb.hi).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(RealMeshes, BunnyDecodesIdenticallyReencodedInEveryFormat) {
  // Reference check of the binary fast path: the real data re-encoded by the independent
  // test writer as ASCII and big-endian must decode to exactly the same values.
  MOGRAS_REQUIRE_REAL_FILE(path, "objects/bunny_binary.ply");
  const PlyData le = mogras::io::read_ply(path);
  const auto dir = mogras::test::scratch_dir();
  for (auto f :
       {mogras::test::TFormat::ascii, mogras::test::TFormat::be, mogras::test::TFormat::le}) {
    const auto p = dir / (std::string("bunny_") + mogras::test::format_name(f) + ".ply");
    mogras::test::write_bytes(p, reencode(le, f));
    const PlyData back = mogras::io::read_ply(p);
    ASSERT_EQ(back.elements.size(), le.elements.size());
    for (std::size_t e = 0; e < le.elements.size(); ++e) {
      EXPECT_EQ(back.elements[e].columns, le.elements[e].columns) << p;
      EXPECT_EQ(back.elements[e].list_offsets, le.elements[e].list_offsets) << p;
      EXPECT_EQ(back.elements[e].list_values, le.elements[e].list_values) << p;
    }
  }
  // The direct path gives the same mesh as the reference.
  const TriMesh direct = mogras::io::read_ply_mesh(path).mesh;
  const TriMesh ref = mogras::io::mesh_from_ply(le, path.string());
  EXPECT_EQ(direct.vertices, ref.vertices);
  EXPECT_EQ(direct.faces, ref.faces);
  // write_ply of the real mesh reads back identically.
  const TriMesh m = mogras::io::mesh_from_ply(le, path.string());
  mogras::io::write_ply(dir / "bunny_written.ply", m);
  const TriMesh back = mogras::io::read_mesh(dir / "bunny_written.ply");
  EXPECT_EQ(back.vertices, m.vertices);
  EXPECT_EQ(back.faces, m.faces);
}

TEST(RealMeshes, YcbMustardBottleObj) {
  MOGRAS_REQUIRE_REAL_FILE(path, "objects/ycb_mustard_bottle.obj");
  const TriMesh m = mogras::io::read_obj(path);
  EXPECT_EQ(m.num_vertices(), 7866u);
  EXPECT_EQ(m.num_faces(), 15728u);
  expect_indices_valid(m);
  const auto size = m.bounds().size();
  EXPECT_NEAR(size.x(), 0.0964, 1e-3);
  EXPECT_NEAR(size.y(), 0.0581, 1e-3);
  EXPECT_NEAR(size.z(), 0.1915, 1e-3);
  EXPECT_TRUE(m.colors.empty());
  // read_mesh dispatches to the same reader.
  EXPECT_EQ(mogras::io::read_mesh(path).faces, m.faces);
}

}  // namespace
