#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/io/ply.hpp"
#include "ply_test_writer.hpp"
#include "test_paths.hpp"

namespace {

using mogras::InputError;
using mogras::geometry::TriMesh;
using mogras::io::PlyData;
using mogras::io::PlyElement;
using mogras::io::PlyType;
using mogras::test::expect_input_error;
using mogras::test::TElem;
using mogras::test::TFormat;
using mogras::test::TProp;

constexpr TFormat kFormats[] = {TFormat::ascii, TFormat::le, TFormat::be};

// Checks that a PlyData element holds exactly the rows of the test element.
void expect_element_equals(const PlyElement& got, const TElem& want) {
  ASSERT_EQ(got.name, want.name);
  ASSERT_EQ(got.count, want.rows.size());
  ASSERT_EQ(got.properties.size(), want.props.size());
  for (std::size_t k = 0; k < want.props.size(); ++k) {
    const auto& p = got.properties[k];
    EXPECT_EQ(p.name, want.props[k].name);
    EXPECT_EQ(p.type, want.props[k].type);
    EXPECT_EQ(p.is_list, want.props[k].list);
    if (p.is_list) {
      EXPECT_EQ(p.count_type, want.props[k].count_type);
      ASSERT_EQ(got.list_offsets[k].size(), want.rows.size() + 1);
      EXPECT_TRUE(got.columns[k].empty());
    } else {
      ASSERT_EQ(got.columns[k].size(), want.rows.size());
      EXPECT_TRUE(got.list_values[k].empty());
    }
    for (std::size_t r = 0; r < want.rows.size(); ++r) {
      const auto& w = want.rows[r][k];
      if (p.is_list) {
        const auto b = got.list_offsets[k][r], e = got.list_offsets[k][r + 1];
        ASSERT_EQ(e - b, w.size()) << want.name << " row " << r << " " << p.name;
        for (std::size_t i = 0; i < w.size(); ++i)
          EXPECT_EQ(got.list_values[k][b + i], w[i]) << want.name << " row " << r << " " << p.name;
      } else {
        EXPECT_EQ(got.columns[k][r], w[0]) << want.name << " row " << r << " " << p.name;
      }
    }
  }
}

// A vertex element with properties in an unusual order and of mixed types, an `edge`
// element between vertex and face that must be skipped over correctly, faces with a uint
// count, quads, and a scalar after the list.
std::vector<TElem> unusual_layout() {
  TElem v{"vertex",
          {{"z", PlyType::float64},
           {"red", PlyType::uint8},
           {"x", PlyType::float32},
           {"quality", PlyType::int16},
           {"green", PlyType::uint8},
           {"y", PlyType::int32},
           {"blue", PlyType::uint8},
           {"nz", PlyType::float32},
           {"ny", PlyType::float32},
           {"nx", PlyType::float32}},
          {}};
  const double pts[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1.25}};
  for (int i = 0; i < 5; ++i)
    v.rows.push_back({{pts[i][2]},
                      {10.0 * i},
                      {pts[i][0]},
                      {-3.0 * i},
                      {20.0 + i},
                      {static_cast<double>(static_cast<int>(pts[i][1]))},
                      {250.0 - i},
                      {1.0},
                      {0.0},
                      {0.0}});
  TElem edge{"edge",
             {{"vertex1", PlyType::int32}, {"vertex2", PlyType::int32}, {"crease", PlyType::uint8}},
             {{{0}, {1}, {7}}, {{1}, {2}, {8}}, {{2}, {3}, {9}}}};
  TElem face{
      "face",
      {{"vertex_indices", PlyType::int32, true, PlyType::uint32}, {"flags", PlyType::uint16}},
      {{{0, 1, 2, 3}, {65535}}, {{0, 1, 4}, {1}}, {{1, 2, 4}, {2}}}};
  return {v, edge, face};
}

TEST(PlyRead, UnusualLayoutIdenticalInAllFormats) {
  const auto dir = mogras::test::scratch_dir();
  const auto layout = unusual_layout();
  for (TFormat f : kFormats) {
    const auto path = dir / (std::string("unusual_") + mogras::test::format_name(f) + ".ply");
    mogras::test::write_bytes(path, mogras::test::make_ply(layout, f, "comment hello world\n"));
    const PlyData d = mogras::io::read_ply(path);
    EXPECT_EQ(d.format, mogras::test::format_name(f));
    ASSERT_EQ(d.elements.size(), 3u);
    ASSERT_EQ(d.comments.size(), 1u);
    EXPECT_EQ(d.comments[0], "hello world");
    for (int e = 0; e < 3; ++e) expect_element_equals(d.elements[e], layout[e]);

    const TriMesh m = mogras::io::mesh_from_ply(d, path.string());
    ASSERT_EQ(m.num_vertices(), 5u);
    EXPECT_EQ(m.vertices[4], mogras::Vec3f(0.5f, 0.0f, 1.25f));  // y is an int32 property
    EXPECT_EQ(m.vertices[2], mogras::Vec3f(1, 1, 0));
    // Quad (0 1 2 3) fan-triangulated, then two triangles.
    const std::vector<mogras::Face> want = {{0, 1, 2}, {0, 2, 3}, {0, 1, 4}, {1, 2, 4}};
    EXPECT_EQ(m.faces, want);
    ASSERT_EQ(m.colors.size(), 5u);
    EXPECT_EQ(m.colors[3], (std::array<std::uint8_t, 4>{30, 23, 247, 255}));  // alpha absent
    ASSERT_EQ(m.normals.size(), 5u);
    EXPECT_EQ(m.normals[1], mogras::Vec3f(0, 0, 1));
  }
}

TEST(PlyRead, EveryTypeAndListCountTypeAtItsLimits) {
  const PlyType all[] = {PlyType::int8,  PlyType::uint8,  PlyType::int16,   PlyType::uint16,
                         PlyType::int32, PlyType::uint32, PlyType::float32, PlyType::float64};
  auto limits = [](PlyType t) -> std::vector<double> {
    switch (t) {
      case PlyType::int8:
        return {-128, 127, 0, -1};
      case PlyType::uint8:
        return {0, 255, 1, 128};
      case PlyType::int16:
        return {-32768, 32767, -2, 3};
      case PlyType::uint16:
        return {0, 65535, 4, 40000};
      case PlyType::int32:
        return {-2147483648.0, 2147483647.0, -5, 6};
      case PlyType::uint32:
        return {0, 4294967295.0, 7, 3000000000.0};
      case PlyType::float32:
        return {-std::numeric_limits<float>::max(), std::numeric_limits<float>::denorm_min(), 0.1f,
                -1.5e-20f};
      case PlyType::float64:
        return {std::numeric_limits<double>::max(), -std::numeric_limits<double>::min(), 0.1,
                -1e300};
    }
    return {};
  };
  TElem scalars{"scalars", {}, {}};
  for (PlyType t : all)
    scalars.props.push_back({"s_" + std::string(mogras::io::ply_type_name(t)), t});
  for (int r = 0; r < 4; ++r) {
    scalars.rows.emplace_back();
    for (PlyType t : all) scalars.rows.back().push_back({limits(t)[r]});
  }
  // Lists: every integer count type with every item type.
  const PlyType counts[] = {PlyType::int8,   PlyType::uint8, PlyType::int16,
                            PlyType::uint16, PlyType::int32, PlyType::uint32};
  TElem lists{"lists", {}, {}};
  for (PlyType c : counts)
    for (PlyType t : all)
      lists.props.push_back({"l_" + std::string(mogras::io::ply_type_name(c)) + "_" +
                                 std::string(mogras::io::ply_type_name(t)),
                             t, true, c});
  for (int r = 0; r < 3; ++r) {
    lists.rows.emplace_back();
    for (PlyType c : counts)
      for (PlyType t : all) {
        (void)c;
        auto l = limits(t);
        l.resize(static_cast<std::size_t>(r + (static_cast<int>(t) % 3)));  // 0..4 items
        lists.rows.back().push_back(l);
      }
  }
  const auto dir = mogras::test::scratch_dir();
  std::vector<TElem> layout = {scalars, lists, TElem{"empty", {{"a", PlyType::int32}}, {}}};
  for (TFormat f : kFormats) {
    const auto path = dir / (std::string("types_") + mogras::test::format_name(f) + ".ply");
    mogras::test::write_bytes(path, mogras::test::make_ply(layout, f));
    const PlyData d = mogras::io::read_ply(path);
    ASSERT_EQ(d.elements.size(), 3u);
    for (int e = 0; e < 3; ++e) expect_element_equals(d.elements[e], layout[e]);
  }
}

TEST(PlyRead, HandWrittenBigEndianBytes) {
  // Two vertices (float x y z, uchar red), one triangle-less face list with a ushort count:
  // every byte spelled out.
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty float x\nproperty float "
      "y\nproperty float z\nproperty short q\nelement face 1\nproperty list ushort int "
      "vertex_indices\nend_header\n";
  const unsigned char data[] = {
      0x3f, 0x80, 0x00, 0x00,  // 1.0f
      0xc0, 0x00, 0x00, 0x00,  // -2.0f
      0x40, 0x49, 0x0f, 0xdb,  // 3.14159274f
      0xff, 0xfe,              // short -2
      0x00, 0x00, 0x00, 0x00,  // 0.0f
      0x3e, 0x80, 0x00, 0x00,  // 0.25f
      0x42, 0xc8, 0x00, 0x00,  // 100.0f
      0x01, 0x00,              // short 256
      0x00, 0x03,              // ushort count 3
      0x00, 0x00, 0x00, 0x01,  // 1
      0x00, 0x00, 0x00, 0x00,  // 0
      0x00, 0x00, 0x00, 0x01,  // 1
  };
  bytes.append(reinterpret_cast<const char*>(data), sizeof data);
  const auto path = mogras::test::scratch_dir() / "be.ply";
  mogras::test::write_bytes(path, bytes);
  const PlyData d = mogras::io::read_ply(path);
  const auto& v = d.elements[0];
  EXPECT_EQ(v.columns[0], (std::vector<double>{1.0, 0.0}));
  EXPECT_EQ(v.columns[1], (std::vector<double>{-2.0, 0.25}));
  EXPECT_EQ(v.columns[2], (std::vector<double>{3.14159274101257324, 100.0}));
  EXPECT_EQ(v.columns[3], (std::vector<double>{-2.0, 256.0}));
  EXPECT_EQ(d.elements[1].list_values[0], (std::vector<double>{1, 0, 1}));
  // The same values little-endian through the test writer give the same data.
  const auto le = mogras::test::scratch_dir() / "le.ply";
  mogras::test::write_bytes(
      le,
      mogras::test::make_ply(
          {TElem{"vertex",
                 {{"x"}, {"y"}, {"z"}, {"q", PlyType::int16}},
                 {{{1}, {-2}, {3.14159274101257324}, {-2}}, {{0}, {0.25}, {100}, {256}}}},
           TElem{
               "face", {{"vertex_indices", PlyType::int32, true, PlyType::uint16}}, {{{1, 0, 1}}}}},
          TFormat::le));
  const PlyData d2 = mogras::io::read_ply(le);
  EXPECT_EQ(d2.elements[0].columns, v.columns);
  EXPECT_EQ(d2.elements[1].list_values, d.elements[1].list_values);
}

TEST(PlyRead, CrlfHeadersObjInfoAndBlankAsciiLines) {
  const auto dir = mogras::test::scratch_dir();
  const auto layout = unusual_layout();
  for (TFormat f : kFormats) {
    const auto path = dir / (std::string("crlf_") + mogras::test::format_name(f) + ".ply");
    mogras::test::write_bytes(
        path, mogras::test::make_ply(layout, f, "comment made on windows\r\nobj_info scanner 3\r\n",
                                     "\r\n"));
    const PlyData d = mogras::io::read_ply(path);
    ASSERT_EQ(d.comments.size(), 1u);
    EXPECT_EQ(d.comments[0], "made on windows");
    ASSERT_EQ(d.obj_info.size(), 1u);
    EXPECT_EQ(d.obj_info[0], "scanner 3");
    for (int e = 0; e < 3; ++e) expect_element_equals(d.elements[e], layout[e]);
  }
  // Blank lines in ASCII data and trailing blanks are skipped.
  const auto path = dir / "blank.ply";
  mogras::test::write_bytes(path,
                            "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty "
                            "float y\nproperty float z\nend_header\n\n1 2 3  \n\n+4 5e-1 -6\n\n");
  const PlyData d = mogras::io::read_ply(path);
  EXPECT_EQ(d.elements[0].columns[0], (std::vector<double>{1, 4}));
  EXPECT_EQ(d.elements[0].columns[1], (std::vector<double>{2, 0.5}));
  EXPECT_EQ(d.elements[0].columns[2], (std::vector<double>{3, -6}));
}

TEST(PlyRead, HeaderOnlyReadsNoData) {
  const auto path = mogras::test::scratch_dir() / "header.ply";
  // The data is truncated: read_ply must fail, read_ply_header must not need it.
  std::string bytes = mogras::test::make_ply(unusual_layout(), TFormat::le);
  bytes.resize(bytes.size() - 20);
  mogras::test::write_bytes(path, bytes);
  const PlyData h = mogras::io::read_ply_header(path);
  ASSERT_EQ(h.elements.size(), 3u);
  EXPECT_EQ(h.elements[0].count, 5u);
  EXPECT_EQ(h.elements[1].name, "edge");
  EXPECT_EQ(h.elements[2].properties[0].count_type, PlyType::uint32);
  EXPECT_TRUE(h.elements[0].columns[0].empty());
  EXPECT_THROW(mogras::io::read_ply(path), InputError);
}

// ---------------------------------------------------------------------------------------------
// Writer

TriMesh random_mesh(std::size_t nv, std::size_t nf, bool colors, bool normals, std::uint64_t seed) {
  mogras::Rng rng(seed);
  TriMesh m;
  for (std::size_t i = 0; i < nv; ++i) {
    m.vertices.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0, 3));
    if (colors)
      m.colors.push_back({static_cast<std::uint8_t>(rng.uniform_int(0, 255)),
                          static_cast<std::uint8_t>(rng.uniform_int(0, 255)),
                          static_cast<std::uint8_t>(rng.uniform_int(0, 255)),
                          static_cast<std::uint8_t>(rng.uniform_int(0, 255))});
    if (normals) m.normals.push_back(mogras::Vec3f::Random().normalized());
  }
  for (std::size_t f = 0; f < nf; ++f)
    m.faces.push_back({static_cast<std::uint32_t>(rng.uniform_int(0, nv - 1)),
                       static_cast<std::uint32_t>(rng.uniform_int(0, nv - 1)),
                       static_cast<std::uint32_t>(rng.uniform_int(0, nv - 1))});
  return m;
}

TEST(PlyWrite, RoundTripVerticesFacesColoursNormalsExtrasComments) {
  const TriMesh m = random_mesh(500, 900, true, true, 1);
  mogras::Rng rng(2);
  std::vector<double> label, conf, tiny, wide, big;
  for (std::size_t i = 0; i < m.num_vertices(); ++i) {
    label.push_back(static_cast<double>(rng.uniform_int(0, 65535)));
    conf.push_back(static_cast<float>(rng.uniform()));
    tiny.push_back(static_cast<double>(rng.uniform_int(-128, 127)));
    wide.push_back(rng.normal() * 1e10);
    big.push_back(static_cast<double>(rng.uniform_int(0, 4294967295LL)));
  }
  const std::vector<mogras::io::PlyVertexProperty> extra = {{"label", PlyType::uint16, label},
                                                            {"confidence", PlyType::float32, conf},
                                                            {"tiny", PlyType::int8, tiny},
                                                            {"wide", PlyType::float64, wide},
                                                            {"big", PlyType::uint32, big}};
  const std::vector<std::string> comments = {"scene0000_00", "  two leading blanks"};
  const auto path = mogras::test::scratch_dir() / "rt.ply";
  mogras::io::write_ply(path, m, extra, comments);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));

  const PlyData d = mogras::io::read_ply(path);
  EXPECT_EQ(d.format, "binary_little_endian");
  EXPECT_EQ(d.comments, comments);
  const PlyElement& v = *d.find("vertex");
  for (const auto& x : extra) {
    const int k = v.find(x.name);
    ASSERT_GE(k, 0) << x.name;
    EXPECT_EQ(v.properties[k].type, x.type);
    EXPECT_EQ(v.columns[k], std::vector<double>(x.values.begin(), x.values.end())) << x.name;
  }
  const TriMesh back = mogras::io::mesh_from_ply(d, path.string());
  EXPECT_EQ(back.vertices, m.vertices);
  EXPECT_EQ(back.faces, m.faces);
  EXPECT_EQ(back.colors, m.colors);
  EXPECT_EQ(back.normals, m.normals);

  // Without colours and normals nothing is invented.
  const TriMesh plain = random_mesh(50, 40, false, false, 3);
  mogras::io::write_ply(path, plain);
  const TriMesh p2 = mogras::io::read_mesh(path);
  EXPECT_EQ(p2.vertices, plain.vertices);
  EXPECT_EQ(p2.faces, plain.faces);
  EXPECT_TRUE(p2.colors.empty());
  EXPECT_TRUE(p2.normals.empty());
}

TEST(PlyWrite, FailureLeavesDestinationUntouched) {
  const auto dir = mogras::test::scratch_dir();
  const TriMesh good = random_mesh(20, 10, false, false, 4);
  // Missing directory: nothing created.
  const auto nodir = dir / "missing" / "x.ply";
  EXPECT_THROW(mogras::io::write_ply(nodir, good), mogras::Error);
  EXPECT_FALSE(std::filesystem::exists(nodir));

  const auto path = dir / "keep.ply";
  mogras::io::write_ply(path, good);
  const auto before = std::filesystem::file_size(path);
  // Invalid mesh (index out of range) is refused before anything is written.
  TriMesh bad = good;
  bad.faces[3][1] = 20;
  EXPECT_THROW(mogras::io::write_ply(path, bad), mogras::Error);
  // Extra property with the wrong size or an unrepresentable value.
  const std::vector<double> short_vals(5, 1.0);
  const mogras::io::PlyVertexProperty wrong_size[] = {{"label", PlyType::uint16, short_vals}};
  EXPECT_THROW(mogras::io::write_ply(path, good, wrong_size), mogras::Error);
  std::vector<double> vals(20, 7.0);
  vals[9] = 70000;
  const mogras::io::PlyVertexProperty overflow[] = {{"label", PlyType::uint16, vals}};
  EXPECT_THROW(mogras::io::write_ply(path, good, overflow), mogras::Error);
  // The temporary file cannot be created (a directory is in the way): the write fails.
  std::filesystem::create_directory(path.string() + ".tmp");
  EXPECT_THROW(mogras::io::write_ply(path, random_mesh(99, 9, true, false, 5)), mogras::Error);
  std::filesystem::remove(path.string() + ".tmp");
  EXPECT_EQ(std::filesystem::file_size(path), before);
  EXPECT_EQ(mogras::io::read_mesh(path).vertices, good.vertices);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
}

// ---------------------------------------------------------------------------------------------
// Bad input: every case names the file and the place.

const std::string kXYZ = "property float x\nproperty float y\nproperty float z\n";

class PlyBadInput : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = mogras::test::scratch_dir(); }
  std::filesystem::path file(const std::string& name, const std::string& bytes) {
    auto p = dir_ / name;
    mogras::test::write_bytes(p, bytes);
    return p;
  }
  std::filesystem::path dir_;
};

TEST_F(PlyBadInput, MissingFileAndDirectory) {
  const auto p = dir_ / "nope.ply";
  expect_input_error([&] { mogras::io::read_ply(p); }, {"nope.ply", "not found"});
  expect_input_error([&] { mogras::io::read_ply_header(p); }, {"nope.ply", "not found"});
  expect_input_error([&] { mogras::io::read_ply(dir_); }, {"directory"});
}

TEST_F(PlyBadInput, HeaderErrors) {
  auto p = file("magic.ply", "plx\nformat ascii 1.0\nend_header\n");
  expect_input_error([&] { mogras::io::read_ply(p); }, {"magic.ply", "header line 1", "magic"});
  expect_input_error([&] { mogras::io::read_ply_header(p); }, {"magic.ply", "magic"});
  p = file("empty.ply", "");
  expect_input_error([&] { mogras::io::read_ply(p); }, {"empty.ply", "magic"});
  p = file("fmt.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n");
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"fmt.ply", "header line 2", "binary_middle_endian"});
  p = file("type.ply",
           "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n");
  expect_input_error([&] { mogras::io::read_ply(p); }, {"type.ply", "header line 4", "float128"});
  p = file("ltype.ply",
           "ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\n"
           "end_header\n1 0\n");
  expect_input_error([&] { mogras::io::read_ply(p); }, {"ltype.ply", "header line 4", "count"});
  p = file("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + kXYZ + "1 2 3\n");
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"noend.ply", "header line 7", "no end_header"});
  expect_input_error([&] { mogras::io::read_ply_header(p); }, {"noend.ply", "no end_header"});
  p = file("cut.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + kXYZ);
  expect_input_error([&] { mogras::io::read_ply(p); }, {"cut.ply", "no end_header"});
  expect_input_error([&] { mogras::io::read_ply_header(p); }, {"cut.ply", "no end_header"});
  p = file("kw.ply", "ply\nformat ascii 1.0\nelemnt vertex 1\nend_header\n");
  expect_input_error([&] { mogras::io::read_ply(p); }, {"kw.ply", "header line 3", "elemnt"});
  p = file("prop.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n");
  expect_input_error([&] { mogras::io::read_ply(p); }, {"prop.ply", "header line 3"});
  p = file("count.ply", "ply\nformat ascii 1.0\nelement vertex -4\nend_header\n");
  expect_input_error([&] { mogras::io::read_ply(p); }, {"count.ply", "header line 3", "-4"});
}

TEST_F(PlyBadInput, LargeHeadersAndDuplicateNames) {
  // Found with the fuzz targets (tests/fuzz/): the duplicate checks searched every earlier
  // name, so a 2 MB header of 100,000 properties or elements took minutes; and an ASCII element
  // reserved two bytes' worth of rows per column, so 20,000 properties reserved 80 GB.
  std::string props, elements, values;
  for (int i = 0; i < 100000; ++i) {
    props += "property uchar p" + std::to_string(i) + "\n";
    elements += "element e" + std::to_string(i) + " 0\n";
    values += "1 ";
  }
  auto p = file("props.ply", "ply\nformat ascii 1.0\nelement vertex 1000000\n" + kXYZ + props +
                                 "end_header\n0 0 0 " + values + "\n");
  const auto start = std::chrono::steady_clock::now();
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"props.ply", "element 'vertex' row 1", "unexpected end of file"});
  p = file("elements.ply", "ply\nformat ascii 1.0\n" + elements + "end_header\n");
  EXPECT_EQ(mogras::io::read_ply(p).elements.size(), 100000u);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20.0);
  p = file("dupe.ply",
           "ply\nformat ascii 1.0\nelement vertex 1\n" + kXYZ + "property float y\nend_header\n");
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"dupe.ply", "header line 7", "duplicate property 'y' in element 'vertex'"});
  p = file("dupe_elem.ply",
           "ply\nformat ascii 1.0\nelement a 0\nelement b 0\nproperty float y\nelement a 0\n"
           "end_header\n");
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"dupe_elem.ply", "header line 6", "duplicate element 'a'"});
  // The same property name in two elements is allowed.
  p = file("same_name.ply",
           "ply\nformat ascii 1.0\nelement a 1\nproperty float y\nelement b 1\nproperty float y\n"
           "end_header\n1\n2\n");
  EXPECT_EQ(mogras::io::read_ply(p).elements[1].columns[0][0], 2.0);
}

TEST_F(PlyBadInput, TruncatedBinaryNamesElementAndRow) {
  TElem v{"vertex", {{"x"}, {"y"}, {"z"}}, {}};
  for (int i = 0; i < 10; ++i) v.rows.push_back({{1.0 * i}, {2}, {3}});
  TElem f{
      "face", {{"vertex_indices", PlyType::int32, true}}, {{{0, 1, 2}}, {{1, 2, 3}}, {{3, 4, 5}}}};
  for (TFormat fmt : {TFormat::le, TFormat::be}) {
    std::string all = mogras::test::make_ply({v, f}, fmt);
    // Cut in the middle of vertex row 6.
    const std::size_t header = all.find("end_header\n") + 11;
    auto p = file("tv.ply", all.substr(0, header + 6 * 12 + 5));
    expect_input_error([&] { mogras::io::read_ply(p); },
                       {"tv.ply", "element 'vertex' row 6", "truncated"});
    // Cut inside face row 2 (each face row 13 bytes).
    p = file("tf.ply", all.substr(0, header + 10 * 12 + 2 * 13 + 7));
    expect_input_error([&] { mogras::io::read_ply(p); },
                       {"tf.ply", "element 'face' row 2", "vertex_indices"});
    // Cut right after face row 1's count byte... and a header claiming absurd counts.
    p = file("tf2.ply", all.substr(0, header + 10 * 12 + 13 + 1));
    expect_input_error([&] { mogras::io::read_ply(p); }, {"tf2.ply", "element 'face' row 1"});
  }
  auto p =
      file("huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000000\n" +
                           kXYZ + "end_header\n" + std::string(30, '\0'));
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"huge.ply", "element 'vertex' row 2", "1000000000000000"});
  p = file("hugef.ply",
           "ply\nformat binary_little_endian 1.0\nelement face 1000000000000000\nproperty list "
           "uchar int vertex_indices\nend_header\n" +
               std::string(1, '\0') + std::string(1, '\0') + std::string(1, '\1'));
  expect_input_error([&] { mogras::io::read_ply(p); }, {"hugef.ply", "element 'face' row 2"});
}

TEST_F(PlyBadInput, ListCountsNegativeOrAbsurd) {
  const std::string h = "element face 3\nproperty list char int vertex_indices\nend_header\n";
  std::string body;
  // Row 0: 3 items; row 1: count -1.
  body += '\3' + std::string(12, '\0');
  body += '\xff' + std::string(12, '\0');
  body += '\3' + std::string(12, '\0');
  auto p = file("neg.ply", "ply\nformat binary_little_endian 1.0\n" + h + body);
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"neg.ply", "element 'face' row 1", "negative"});
  // uint count 0xfffffff0 in row 0.
  p = file("absurd.ply",
           "ply\nformat binary_big_endian 1.0\nelement face 1\nproperty list uint int "
           "vertex_indices\nend_header\n\xff\xff\xff\xf0" +
               std::string(12, '\0'));
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"absurd.ply", "element 'face' row 0", "4294967280", "exceeds"});
  const std::string ah =
      "ply\nformat ascii 1.0\nelement face 2\nproperty list uchar int "
      "vertex_indices\nend_header\n";
  p = file("aneg.ply", ah + "3 0 1 2\n-3 0 1 2\n");
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"aneg.ply", "line 7", "element 'face' row 1", "negative"});
  p = file("aabs.ply", ah + "3 0 1 2\n200 0 1 2\n");
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"aabs.ply", "line 7", "row 1", "200", "only 3"});
  p = file("abig.ply", ah + "3 0 1 2\n4000 0 1 2\n");
  expect_input_error([&] { mogras::io::read_ply(p); }, {"abig.ply", "line 7", "out of range"});
}

TEST_F(PlyBadInput, AsciiTokensNameTheLine) {
  const std::string h = "ply\nformat ascii 1.0\ncomment c\nelement vertex 3\n" + kXYZ +
                        "property uchar red\nend_header\n";  // data starts on line 10
  auto p = file("nan_token.ply", h + "0 0 0 1\n0.5 abc 1 2\n1 1 1 3\n");
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"nan_token.ply", "line 11", "row 1", "property 'y'", "'abc'"});
  p = file("few.ply", h + "0 0 0 1\n0.5 1\n1 1 1 3\n");
  expect_input_error([&] { mogras::io::read_ply(p); }, {"few.ply", "line 11", "property 'z'"});
  p = file("many.ply", h + "0 0 0 1\n0.5 1 1 1 9\n1 1 1 3\n");
  expect_input_error([&] { mogras::io::read_ply(p); }, {"many.ply", "line 11", "'9'"});
  p = file("frac.ply", h + "0 0 0 1\n0.5 1 1 1.5\n1 1 1 3\n");
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"frac.ply", "line 11", "property 'red'", "integer"});
  p = file("range.ply", h + "0 0 0 1\n0.5 1 1 300\n1 1 1 3\n");
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"range.ply", "line 11", "out of range", "uchar"});
  p = file("short.ply", h + "0 0 0 1\n0.5 1 1 3\n");
  expect_input_error([&] { mogras::io::read_ply(p); },
                     {"short.ply", "element 'vertex' row 2", "end of file"});
  p = file("trail.ply", h + "0 0 0 1\n0.5 1 1 3\n1 1 1 3\n7 7\n");
  expect_input_error([&] { mogras::io::read_ply(p); }, {"trail.ply", "line 13", "after the last"});
}

TEST_F(PlyBadInput, MeshFromPlyNamesVertexOrFace) {
  TElem v{"vertex", {{"x"}, {"y"}, {"z"}}, {{{0}, {0}, {0}}, {{1}, {0}, {0}}, {{0}, {1}, {0}}}};
  TElem f{"face", {{"vertex_indices", PlyType::int32, true}}, {{{0, 1, 2}}, {{0, 7, 2}}}};
  for (TFormat fmt : kFormats) {
    auto p = file("range.ply", mogras::test::make_ply({v, f}, fmt));
    const auto d = mogras::io::read_ply(p);
    expect_input_error([&] { mogras::io::mesh_from_ply(d, p.string()); },
                       {"range.ply", "face 1", "7", "out of range"});
  }
  TElem fneg = f;
  fneg.rows[1][0] = {0, -1, 2};
  auto p = file("negidx.ply", mogras::test::make_ply({v, fneg}, TFormat::le));
  expect_input_error([&] { mogras::io::read_mesh(p); }, {"negidx.ply", "face 1", "out of range"});

  TElem fdeg = f;
  fdeg.rows[1][0] = {0, 1};
  p = file("deg.ply", mogras::test::make_ply({v, fdeg}, TFormat::be));
  expect_input_error([&] { mogras::io::read_mesh(p); }, {"deg.ply", "face 1", "at least 3"});

  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    TElem vn = v;
    vn.rows[2][1] = {bad};
    for (TFormat fmt : kFormats) {
      p = file("nan.ply", mogras::test::make_ply({vn, f}, fmt));
      expect_input_error([&] { mogras::io::read_mesh(p); }, {"nan.ply", "vertex 2", "finite"});
    }
  }
  // A double coordinate that overflows float.
  TElem vd{"vertex", {{"x", PlyType::float64}, {"y"}, {"z"}}, {{{1e300}, {0}, {0}}}};
  p = file("overflow.ply", mogras::test::make_ply({vd}, TFormat::le));
  expect_input_error([&] { mogras::io::read_mesh(p); }, {"overflow.ply", "vertex 0", "finite"});

  TElem noz{"vertex", {{"x"}, {"y"}, {"nz"}}, {{{0}, {0}, {0}}}};
  p = file("noz.ply", mogras::test::make_ply({noz}, TFormat::ascii));
  expect_input_error([&] { mogras::io::read_mesh(p); }, {"noz.ply", "vertex", "z"});
  TElem nov{"point", {{"x"}, {"y"}, {"z"}}, {{{0}, {0}, {0}}}};
  p = file("nov.ply", mogras::test::make_ply({nov}, TFormat::ascii));
  expect_input_error([&] { mogras::io::read_mesh(p); }, {"nov.ply", "vertex"});
  TElem nof{"face", {{"corners", PlyType::int32, true}}, {{{0, 1, 2}}}};
  p = file("nof.ply", mogras::test::make_ply({v, nof}, TFormat::ascii));
  expect_input_error([&] { mogras::io::read_mesh(p); }, {"nof.ply", "face", "vertex_indices"});
  TElem halfcol{"vertex", {{"x"}, {"y"}, {"z"}, {"red", PlyType::uint8}}, {{{0}, {0}, {0}, {9}}}};
  p = file("halfcol.ply", mogras::test::make_ply({halfcol}, TFormat::le));
  expect_input_error([&] { mogras::io::read_mesh(p); }, {"halfcol.ply", "green"});
}

TEST(PlyRead, VertexIndexSpellingIntegerCoordinatesFloatColours) {
  TElem v{"vertex",
          {{"x", PlyType::int16},
           {"y", PlyType::uint8},
           {"z", PlyType::float64},
           {"red", PlyType::float32},
           {"green", PlyType::float32},
           {"blue", PlyType::float32},
           {"alpha", PlyType::uint8}},
          {{{-3}, {4}, {0.5}, {1.0}, {0.0}, {0.5}, {17}},
           {{1}, {0}, {0}, {0}, {1}, {0}, {0}},
           {{2}, {9}, {1}, {0}, {0}, {1}, {255}}}};
  TElem f{"face", {{"vertex_index", PlyType::uint32, true, PlyType::int16}}, {{{2, 1, 0}}}};
  const auto p = mogras::test::scratch_dir() / "spell.ply";
  mogras::test::write_bytes(p, mogras::test::make_ply({v, f}, TFormat::be));
  const TriMesh m = mogras::io::read_mesh(p);
  EXPECT_EQ(m.vertices[0], mogras::Vec3f(-3, 4, 0.5f));
  EXPECT_EQ(m.faces, (std::vector<mogras::Face>{{2, 1, 0}}));
  EXPECT_EQ(m.colors[0], (std::array<std::uint8_t, 4>{255, 0, 128, 17}));
  EXPECT_EQ(m.colors[1], (std::array<std::uint8_t, 4>{0, 255, 0, 0}));
  // A vertex-only file is a mesh without faces.
  const auto q = mogras::test::scratch_dir() / "points.ply";
  mogras::test::write_bytes(q, mogras::test::make_ply({v}, TFormat::ascii));
  EXPECT_EQ(mogras::io::read_mesh(q).num_faces(), 0u);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// read_ply_mesh (direct binary path) against the reference mesh_from_ply(read_ply(...)).

namespace {

struct Outcome {
  bool ok = false;
  std::string error;
  TriMesh mesh;
  std::vector<std::vector<double>> columns;
};

Outcome reference(const std::filesystem::path& p, const std::vector<std::string>& names) {
  Outcome o;
  try {
    const PlyData d = mogras::io::read_ply(p);
    o.mesh = mogras::io::mesh_from_ply(d, p.string());
    for (const auto& n : names) {
      const auto& v = *d.find("vertex");
      const int k = v.find(n);
      if (k < 0) throw InputError(p.string(), "element 'vertex'", "no property '" + n + "'");
      o.columns.push_back(v.columns[k]);
    }
    o.ok = true;
  } catch (const InputError& e) {
    o.error = e.what();
  }
  return o;
}

Outcome direct(const std::filesystem::path& p, const std::vector<std::string>& names) {
  Outcome o;
  try {
    auto r = mogras::io::read_ply_mesh(p, names);
    o.mesh = std::move(r.mesh);
    o.columns = std::move(r.vertex_columns);
    o.ok = true;
  } catch (const InputError& e) {
    o.error = e.what();
  }
  return o;
}

void expect_same_outcome(const std::filesystem::path& p,
                         const std::vector<std::string>& names = {}) {
  SCOPED_TRACE(p.filename().string());
  const Outcome a = reference(p, names), b = direct(p, names);
  ASSERT_EQ(a.ok, b.ok) << a.error << " | " << b.error;
  EXPECT_EQ(a.error, b.error);
  if (!a.ok) return;
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.faces, b.mesh.faces);
  EXPECT_EQ(a.mesh.colors, b.mesh.colors);
  EXPECT_EQ(a.mesh.normals, b.mesh.normals);
  EXPECT_EQ(a.columns, b.columns);
}

std::vector<TElem> scannet_layout(std::size_t nv, PlyType count_type, PlyType index_type,
                                  bool label) {
  TElem v{"vertex",
          {{"x"},
           {"y"},
           {"z"},
           {"red", PlyType::uint8},
           {"green", PlyType::uint8},
           {"blue", PlyType::uint8},
           {"alpha", PlyType::uint8}},
          {}};
  if (label) v.props.push_back({"label", PlyType::uint16});
  mogras::Rng rng(7);
  for (std::size_t i = 0; i < nv; ++i) {
    v.rows.push_back({{rng.uniform(-5, 5)},
                      {rng.uniform(-5, 5)},
                      {rng.uniform(0, 3)},
                      {double(i % 256)},
                      {double(i * 7 % 256)},
                      {double(i * 13 % 256)},
                      {255}});
    if (label) v.rows.back().push_back({double(i % 41)});
  }
  TElem f{"face", {{"vertex_indices", index_type, true, count_type}}, {}};
  for (std::size_t i = 0; i + 2 < nv; i += 2)
    f.rows.push_back({{double(i), double(i + 1), double(i + 2)}});
  f.rows.push_back({{0, 1, 2, 3, 4}});  // a pentagon
  return {v, f};
}

}  // namespace

TEST(PlyMeshDirect, AgreesWithReferenceOnEveryLayout) {
  const auto dir = mogras::test::scratch_dir();
  int n = 0;
  auto check = [&](const std::vector<TElem>& layout, const std::vector<std::string>& names = {}) {
    for (TFormat f : kFormats) {
      const auto p = dir / ("layout" + std::to_string(n++) + ".ply");
      mogras::test::write_bytes(p, mogras::test::make_ply(layout, f));
      expect_same_outcome(p, names);
      if (::testing::Test::HasFailure()) return;
    }
  };
  // ScanNet layouts (fast face paths: count uint8/int8, index int32/uint32), several blocks.
  check(scannet_layout(9000, PlyType::uint8, PlyType::int32, true), {"label", "alpha"});
  check(scannet_layout(300, PlyType::int8, PlyType::uint32, false));
  check(scannet_layout(300, PlyType::uint8, PlyType::uint32, false));
  check(scannet_layout(300, PlyType::int8, PlyType::int32, false), {"red"});
  // Generic face path: uint16 count, float indices.
  check(scannet_layout(300, PlyType::uint16, PlyType::float32, false));
  // Unusual order, edge element, face with a scalar after the list, normals, int coordinates.
  check(unusual_layout(), {"quality"});
  // Face element before the vertex element, and a vertex element with a list: fall back.
  auto swapped = unusual_layout();
  std::swap(swapped[0], swapped[2]);
  check(swapped);
  auto vlist = unusual_layout();
  vlist[0].props.push_back({"tags", PlyType::uint8, true});
  for (auto& r : vlist[0].rows) r.push_back({1, 2});
  check(vlist);
  // Float colours without alpha, vertex_index spelling, no face element, empty faces.
  TElem fc{"vertex",
           {{"x"}, {"y"}, {"z"}, {"red", PlyType::float64}, {"green"}, {"blue"}},
           {{{0}, {0}, {0}, {0.5}, {1}, {0}},
            {{1}, {0}, {0}, {0}, {0.25}, {1}},
            {{0}, {1}, {0}, {1}, {1}, {1}}}};
  check({fc, TElem{"face", {{"vertex_index", PlyType::int32, true}}, {{{0, 1, 2}}}}});
  check({fc});
  check({fc, TElem{"face", {{"vertex_indices", PlyType::int32, true}}, {}}});
}

TEST(PlyMeshDirect, SameErrorsAsReference) {
  const auto dir = mogras::test::scratch_dir();
  int n = 0;
  auto check = [&](const std::string& bytes, const std::vector<std::string>& names = {}) {
    const auto p = dir / ("bad" + std::to_string(n++) + ".ply");
    mogras::test::write_bytes(p, bytes);
    const Outcome d = direct(p, names);
    EXPECT_FALSE(d.ok) << p;
    EXPECT_NE(d.error.find(p.string()), std::string::npos) << d.error;
    expect_same_outcome(p, names);
  };
  for (TFormat f : {TFormat::le, TFormat::be}) {
    for (auto [ct, it] :
         {std::pair{PlyType::uint8, PlyType::int32}, std::pair{PlyType::int8, PlyType::int32},
          std::pair{PlyType::uint16, PlyType::int32}}) {
      auto layout = scannet_layout(50, ct, it, true);
      const std::string good = mogras::test::make_ply(layout, f);
      const std::size_t header = good.find("end_header\n") + 11;
      check(good.substr(0, header + 50 * 18 - 3));  // truncated vertices
      check(good.substr(0, good.size() - 7));       // truncated faces
      check(good, {"labels"});                      // missing requested property
      auto bad = layout;
      bad[1].rows[5][0] = {0, 1, 50};  // index out of range
      check(mogras::test::make_ply(bad, f));
      bad = layout;
      bad[1].rows[6][0] = {0, 1};  // too few indices
      check(mogras::test::make_ply(bad, f));
      bad = layout;
      bad[0].rows[17][1] = {std::numeric_limits<double>::quiet_NaN()};
      check(mogras::test::make_ply(bad, f));
      if (ct != PlyType::uint8) {
        bad = layout;
        bad[1].rows[3][0] = {0, 1, -7};  // signed indices only matter for int32
        check(mogras::test::make_ply(bad, f));
      }
    }
  }
  // Negative and absurd list counts in the fast and the generic path.
  const std::string h = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" + kXYZ;
  const std::string v(36, '\0');
  check(h + "element face 2\nproperty list char int vertex_indices\nend_header\n" + v + '\3' +
        std::string(12, '\0') + '\xfe' + std::string(12, '\0'));
  check(h + "element face 1\nproperty list int int vertex_indices\nend_header\n" + v +
        "\xff\xff\xff\xff" + std::string(12, '\0'));
  check(h + "element face 1\nproperty list uint int vertex_indices\nend_header\n" + v +
        "\xf0\xff\xff\xff" + std::string(12, '\0'));
}

TEST(PlyRobustness, CorruptedFilesThrowInputErrorOrAgree) {
  // Random byte edits and truncations of small valid files in every format: the readers
  // either succeed (and then the direct path agrees with the reference) or throw InputError;
  // nothing else escapes, nothing crashes or hangs.
  const auto dir = mogras::test::scratch_dir();
  mogras::Rng rng(99);
  const auto layout = unusual_layout();
  const auto scannet = scannet_layout(40, PlyType::uint8, PlyType::int32, true);
  int errors = 0, successes = 0;
  for (TFormat f : kFormats) {
    for (const auto* l : {&layout, &scannet}) {
      const std::string good = mogras::test::make_ply(*l, f);
      for (int trial = 0; trial < 150; ++trial) {
        std::string bad = good;
        const int edits = static_cast<int>(rng.uniform_int(1, 4));
        for (int e = 0; e < edits; ++e) {
          const auto at = static_cast<std::size_t>(rng.uniform_int(0, bad.size() - 1));
          const char pool[] = {'\0', '\xff', '\x80', '9', '-', ' ', '\n', 'e', '.', '\x03'};
          bad[at] = rng.bernoulli(0.5) ? pool[rng.uniform_int(0, 9)]
                                       : static_cast<char>(rng.uniform_int(0, 255));
        }
        if (rng.bernoulli(0.3))
          bad.resize(static_cast<std::size_t>(rng.uniform_int(0, bad.size())));
        const auto p = dir / "fuzz.ply";
        mogras::test::write_bytes(p, bad);
        const Outcome a = reference(p, {});
        const Outcome b = direct(p, {});
        EXPECT_EQ(a.ok, b.ok) << a.error << " | " << b.error;
        if (a.ok && b.ok) {
          ++successes;
          EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
          EXPECT_EQ(a.mesh.faces, b.mesh.faces);
          EXPECT_EQ(a.mesh.colors, b.mesh.colors);
        } else {
          ++errors;
          EXPECT_NE(a.error.find("fuzz.ply"), std::string::npos) << a.error;
        }
        try {
          (void)mogras::io::read_ply_header(p);
        } catch (const InputError&) {
        }
      }
    }
  }
  EXPECT_GT(errors, 100);
  EXPECT_GT(successes, 10);
}
