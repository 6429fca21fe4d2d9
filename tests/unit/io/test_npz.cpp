// .npy / .npz reading and writing. Fixtures in tests/data/npz/ were written by numpy
// (tests/data/npz/make_fixtures.py); the values checked here are the formulas that script used.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/io/npy.hpp"
#include "mogras/io/npz.hpp"
#include "test_paths.hpp"

namespace {

using mogras::Error;
using mogras::InputError;
using mogras::io::NpyArray;
using mogras::io::NpyKind;
using mogras::io::NpzReader;
using mogras::test::expect_input_error;

std::filesystem::path fixture(const std::string& name) {
  return mogras::test::source_dir() / "tests" / "data" / "npz" / name;
}

std::vector<std::uint8_t> file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put_bytes(const std::filesystem::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

std::vector<double> arange(std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<double>(i);
  return v;
}

// A .npy byte image with the given header text (v1.0) followed by `data`.
std::vector<std::uint8_t> npy_image(const std::string& header,
                                    const std::vector<std::uint8_t>& data, int major = 1) {
  std::vector<std::uint8_t> b = {0x93, 'N', 'U', 'M', 'P', 'Y', static_cast<std::uint8_t>(major),
                                 0};
  const std::size_t n = header.size();
  b.push_back(static_cast<std::uint8_t>(n & 0xFF));
  b.push_back(static_cast<std::uint8_t>(n >> 8));
  if (major >= 2) b.insert(b.end(), {0, 0});
  b.insert(b.end(), header.begin(), header.end());
  b.insert(b.end(), data.begin(), data.end());
  return b;
}

std::vector<std::uint8_t> le_doubles(std::initializer_list<double> v) {
  std::vector<std::uint8_t> b;
  for (double d : v) {
    std::uint8_t t[8];
    std::memcpy(t, &d, 8);
    b.insert(b.end(), t, t + 8);
  }
  return b;
}

// ---- single .npy files -------------------------------------------------------------------

TEST(Npy, HeaderVersions123) {
  for (const char* name : {"v1.npy", "v2.npy", "v3.npy"}) {
    const NpyArray a = mogras::io::read_npy(fixture(name));
    EXPECT_EQ(a.descr(), "<f8") << name;
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{2, 3})) << name;
    const auto v = a.as_double();
    for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(v[i], 0.5 * static_cast<double>(i)) << name;
  }
}

TEST(Npy, FortranOrderBigEndianFileIsRowMajorNative) {
  // np.asfortranarray(np.arange(6).reshape(3, 2).astype('>i2'))
  const NpyArray a = mogras::io::read_npy(fixture("fortran_be.npy"));
  EXPECT_TRUE(a.was_fortran_order);
  EXPECT_EQ(a.kind, NpyKind::signed_int);
  EXPECT_EQ(a.itemsize, 2u);
  ASSERT_EQ(a.shape, (std::vector<std::int64_t>{3, 2}));
  EXPECT_EQ(a.as_int64(), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5}));
}

TEST(Npy, HeaderLiteralSyntaxVariants) {
  const auto data = le_doubles({1.5, -2.0, 4.25});
  // Double quotes, other key order, extra spaces, no trailing comma, Python 2 long suffix.
  for (const std::string h :
       {"{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }\n",
        "{\"shape\" : ( 3 , ) ,\"fortran_order\":False,\"descr\":\"<f8\"}",
        "{'descr':'<f8','fortran_order':True,'shape':(3L,)}   \n",
        "  {  'descr' : '=f8' , 'fortran_order' : False , 'shape' : (3 ,) }"}) {
    const NpyArray a = mogras::io::parse_npy(npy_image(h, data), "x", "k");
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{3})) << h;
    EXPECT_EQ(a.as_double(), (std::vector<double>{1.5, -2.0, 4.25})) << h;
  }
  // 0-d and empty shapes.
  const NpyArray s = mogras::io::parse_npy(
      npy_image("{'descr': '<f8', 'fortran_order': False, 'shape': (), }", le_doubles({7.0})), "x",
      "k");
  EXPECT_TRUE(s.shape.empty());
  EXPECT_EQ(s.size(), 1u);
  EXPECT_EQ(s.scalar_double(), 7.0);
  const NpyArray e = mogras::io::parse_npy(
      npy_image("{'descr': '<i4', 'fortran_order': False, 'shape': (0, 5), }", {}), "x", "k");
  EXPECT_EQ(e.size(), 0u);
  EXPECT_EQ(e.shape_string(), "(0, 5)");
}

TEST(Npy, MalformedHeadersAreInputErrors) {
  const auto d3 = le_doubles({1, 2, 3});
  struct Case {
    std::string header;
    std::vector<std::uint8_t> data;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {"{'descr': '<f8', 'fortran_order': False}", d3, "'shape'"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (3)}", d3, "tuple"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (-3,)}", d3, "non-negative"},
      {"{'descr': '<f8', 'fortran_order': 0, 'shape': (3,)}", d3, "True or False"},
      {"{'descr': '<c16', 'fortran_order': False, 'shape': (3,)}", d3, "unsupported dtype"},
      {"{'descr': '<f2', 'fortran_order': False, 'shape': (3,)}", d3, "unsupported dtype"},
      {"{'descr': '|O', 'fortran_order': False, 'shape': (3,)}", d3,
       "unsupported array encoding (object/pickled array): k"},
      {"{'descr': [('a', '<f8')], 'fortran_order': False, 'shape': (3,)}", d3, "structured"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (4,)}", d3, "truncated data"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (2,)}", d3, "trailing data"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (3,), 'x': 1}", d3, "unexpected key"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (3,)", d3, "malformed"},
      {"{'descr': '<f8, 'fortran_order': False, 'shape': (3,)}", d3, "malformed"},
      {"{'descr': '|b1', 'fortran_order': False, 'shape': (2,)}", {1, 2}, "expected 0 or 1"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999, 99999999999, "
       "99999999999)}",
       d3, "too large"},
  };
  for (const auto& c : cases)
    expect_input_error([&] { mogras::io::parse_npy(npy_image(c.header, c.data), "f.npz", "k"); },
                       {"f.npz", "'k'", c.needle});
  // Bad magic, unsupported version, a pickle instead of an array, a truncated header.
  std::vector<std::uint8_t> bad = npy_image("{}", {});
  bad[1] = 'X';
  expect_input_error([&] { mogras::io::parse_npy(bad, "f", "k"); }, {"magic"});
  expect_input_error(
      [&] {
        mogras::io::parse_npy(
            npy_image("{'descr': '<f8', 'fortran_order': False, 'shape': (3,)}", d3, 4), "f", "k");
      },
      {"version 4.0"});
  expect_input_error(
      [&] {
        mogras::io::parse_npy(std::vector<std::uint8_t>{0x80, 2, 0x5d}, "f", "k");
      },
      {"unsupported array encoding (object/pickled array): k"});
  auto cut = npy_image("{'descr': '<f8', 'fortran_order': False, 'shape': (3,)}", d3);
  cut.resize(30);
  expect_input_error([&] { mogras::io::parse_npy(cut, "f", "k"); }, {"truncated .npy header"});
  // Found with the fuzz targets (tests/fuzz/fuzz_npz.cpp): a shape of thousands of unit extents
  // made the Fortran-order conversion cost elements x dimensions (a 2 MB archive ran for hours);
  // NumPy's own limits refuse it: at most 64 dimensions, headers of at most 10000 bytes.
  std::string dims = "(3";
  for (int i = 0; i < 64; ++i) dims += ", 1";
  expect_input_error(
      [&] {
        mogras::io::parse_npy(
            npy_image("{'descr': '<f8', 'fortran_order': True, 'shape': " + dims + ")}", d3), "f",
            "k");
      },
      {"65 dimensions"});
  const std::string padded =
      "{'descr': '<f8', 'fortran_order': False, 'shape': (3,)}" + std::string(10000, ' ');
  expect_input_error([&] { mogras::io::parse_npy(npy_image(padded, d3), "f", "k"); },
                     {"implausible .npy header of 10055 bytes"});
}

TEST(Npy, ZeroSizedMatrixWithAHugeExtent) {
  // as_matrix looped over 2^62 empty rows (found with tests/fuzz/fuzz_npz.cpp).
  const std::string h =
      "{'descr': '<f8', 'fortran_order': False, 'shape': (4611686018427387904, 0)}";
  const NpyArray a = mogras::io::parse_npy(npy_image(h, {}), "f", "k");
  const Eigen::MatrixXd m = a.as_matrix();
  EXPECT_EQ(m.rows(), 4611686018427387904);
  EXPECT_EQ(m.cols(), 0);
}

// ---- the dtype zoo (np.savez and np.savez_compressed) ------------------------------------

// from_numpy: the arrays come straight from numpy's file (Fortran-order flags are kept).
void check_dtype_zoo(const std::map<std::string, NpyArray>& z, bool from_numpy = true) {
  auto get = [&](const std::string& k) -> const NpyArray& {
    auto it = z.find(k);
    EXPECT_NE(it, z.end()) << k;
    return it->second;
  };
  ASSERT_EQ(z.size(), 27u);
  {
    const auto& a = get("f64");
    EXPECT_EQ(a.descr(), "<f8");
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{3, 4}));
    const auto v = a.as_double();
    for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(v[i], 0.5 * static_cast<double>(i) - 1.0);
    const Eigen::MatrixXd m = a.as_matrix();
    EXPECT_EQ(m(2, 1), 0.5 * 9 - 1.0);  // row-major element [2][1] = index 9
  }
  {
    const auto& a = get("f32");
    EXPECT_EQ(a.descr(), "<f4");
    const auto v = a.as_float();
    ASSERT_EQ(v.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(v[i], 0.25f * static_cast<float>(i));
  }
  auto ints = [&](const std::string& k, const std::string& descr, std::vector<std::int64_t> want) {
    const auto& a = get(k);
    EXPECT_EQ(a.descr(), descr) << k;
    EXPECT_EQ(a.as_int64(), want) << k;
    const auto d = a.as_double();
    ASSERT_EQ(d.size(), want.size()) << k;
    for (std::size_t i = 0; i < want.size(); ++i)
      EXPECT_EQ(d[i], static_cast<double>(want[i])) << k;
  };
  ints("i8", "|i1", {-120, -90, -60, -30, 0, 30, 60, 90});
  ints("u8", "|u1", {0, 60, 120, 180, 240});
  ints("i16", "<i2", {-30000, -20000, -10000, 0, 10000, 20000});
  ints("u16", "<u2", {0, 20000, 40000, 60000});
  {
    std::vector<std::int64_t> w;
    for (int i = -5; i < 5; ++i) w.push_back(std::int64_t{i} * 200000000);
    ints("i32", "<i4", w);
  }
  ints("u32", "<u4", {4000000000, 4000000001, 4000000002, 4000000003});
  {
    std::vector<std::int64_t> w;
    for (int i = 0; i < 6; ++i) w.push_back((i - 3) * ((std::int64_t{1} << 40) + 7));
    ints("i64", "<i8", w);
  }
  {
    const auto& a = get("u64");  // 0, 2^62, 2^63: the last does not fit in int64
    EXPECT_EQ(a.descr(), "<u8");
    EXPECT_EQ(a.as_double(), (std::vector<double>{0.0, std::ldexp(1.0, 62), std::ldexp(1.0, 63)}));
    expect_input_error([&] { a.as_int64(); }, {"'u64'", "does not fit in int64"});
  }
  {
    const auto& a = get("boolean");
    EXPECT_EQ(a.descr(), "|b1");
    EXPECT_EQ(a.as_int64(), (std::vector<std::int64_t>{1, 0, 1, 1, 0}));
  }
  // Big-endian arrays arrive in native order.
  EXPECT_EQ(get("be_f64").descr(), "<f8");
  EXPECT_EQ(get("be_f64").as_double(), (std::vector<double>{-2.0, -0.5, 1.0, 2.5, 4.0}));
  EXPECT_EQ(get("be_f32").as_float(), (std::vector<float>{0.0f, -0.75f, -1.5f, -2.25f}));
  ints("be_i32", "<i4", {-300000, -200000, -100000, 0, 100000, 200000});
  ints("be_u16", "<u2", {7, 1007, 2007});
  {
    const std::int64_t k = (std::int64_t{1} << 33) + 1;
    ints("be_i64", "<i8", {-2 * k, -k, 0, k});
  }
  // Fortran order converted to row-major: arange values in C order.
  {
    const auto& a = get("fortran_f64");
    EXPECT_EQ(a.was_fortran_order, from_numpy);
    ASSERT_EQ(a.shape, (std::vector<std::int64_t>{2, 3, 4}));
    EXPECT_EQ(a.as_double(), arange(24));
  }
  {
    const auto& a = get("fortran_i32");
    EXPECT_EQ(a.was_fortran_order, from_numpy);
    std::vector<std::int64_t> w(12);
    for (int i = 0; i < 12; ++i) w[static_cast<std::size_t>(i)] = i;
    ints("fortran_i32", "<i4", w);
    EXPECT_EQ(a.as_matrix()(3, 2), 11.0);
  }
  EXPECT_EQ(get("fortran_be").as_double(), arange(6));
  // 0-d scalars.
  EXPECT_TRUE(get("scalar_f64").shape.empty());
  EXPECT_EQ(get("scalar_f64").scalar_double(), 3.25);
  EXPECT_EQ(get("scalar_i64").as_int64(), (std::vector<std::int64_t>{7}));
  // Strings.
  EXPECT_EQ(get("gender_bytes").descr(), "|S6");
  EXPECT_EQ(get("gender_bytes").as_string(), "female");
  EXPECT_EQ(get("gender_unicode").descr(), "<U4");
  EXPECT_EQ(get("gender_unicode").as_string(), "male");
  EXPECT_EQ(get("gender_be").as_string(), "neutral");
  EXPECT_EQ(get("strings_u").as_strings(),
            (std::vector<std::string>{"a", "bcd", "\xc3\xa9\xe2\x82\xac"}));
  EXPECT_EQ(get("strings_s").as_strings(), (std::vector<std::string>{"xy", "z"}));
  expect_input_error([&] { get("strings_u").as_string(); }, {"single string", "(3,)"});
  expect_input_error([&] { get("f64").as_string(); }, {"expected a string"});
  expect_input_error([&] { get("gender_bytes").as_double(); }, {"numeric"});
  expect_input_error([&] { get("f64").scalar_double(); }, {"single value"});
  // Empty.
  EXPECT_EQ(get("empty").shape, (std::vector<std::int64_t>{0, 3}));
  EXPECT_TRUE(get("empty").as_double().empty());
}

TEST(Npz, DtypeZooStored) {
  const auto z = mogras::io::read_npz(fixture("dtypes_stored.npz"));
  check_dtype_zoo(z);
  const NpzReader r(fixture("dtypes_stored.npz"));
  for (const auto& m : r.members()) EXPECT_EQ(m.method, 0);
}

TEST(Npz, DtypeZooDeflated) {
  const auto z = mogras::io::read_npz(fixture("dtypes_deflated.npz"));
  check_dtype_zoo(z);
  const NpzReader r(fixture("dtypes_deflated.npz"));
  for (const auto& m : r.members()) EXPECT_EQ(m.method, 8);
}

// ---- SMPL-X and AMASS layouts ------------------------------------------------------------

TEST(Npz, SmplxLikeModel) {
  const NpzReader r(fixture("smplx_tiny.npz"));
  EXPECT_EQ(r.keys(),
            (std::vector<std::string>{"v_template", "f", "J_regressor", "weights", "kintree_table",
                                      "shapedirs", "posedirs", "hands_meanl"}));
  EXPECT_TRUE(r.has("shapedirs"));
  EXPECT_FALSE(r.has("expression"));
  const NpyArray v = r.get("v_template");
  v.expect_shape({8, 3});
  v.expect_shape({-1, 3});
  EXPECT_EQ(v.as_double()[23], 23 * 0.01);
  expect_input_error(
      [&] {
        v.expect_shape({10475, 3});
      },
      {"smplx_tiny.npz", "'v_template'", "expected shape (10475, 3)", "got (8, 3)"});
  const NpyArray f = r.get("f");
  EXPECT_EQ(f.descr(), "<u4");
  f.expect_shape({12, 3});
  const auto fi = f.as_int64();
  for (std::size_t i = 0; i < fi.size(); ++i) EXPECT_EQ(fi[i], static_cast<std::int64_t>(i % 8));
  const auto jr = r.get("J_regressor").as_matrix();
  ASSERT_EQ(jr.rows(), 4);
  ASSERT_EQ(jr.cols(), 8);
  EXPECT_EQ(jr(3, 7), 1.0 / 8);
  const auto w = r.get("weights").as_matrix();
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(w(i, j), (i % 4 == j) ? 1.0 : 0.0);
  EXPECT_EQ(r.get("kintree_table").as_int64(),
            (std::vector<std::int64_t>{4294967295, 0, 1, 2, 0, 1, 2, 3}));
  const NpyArray sd = r.get("shapedirs");
  sd.expect_shape({8, 3, 2});
  const auto sdv = sd.as_double();
  for (std::size_t i = 0; i < sdv.size(); ++i) EXPECT_EQ(sdv[i], static_cast<double>(i) * 1e-3);
  const NpyArray pd = r.get("posedirs");
  pd.expect_shape({8, 3, 27});
  const auto pdv = pd.as_double();
  for (std::size_t i = 0; i < pdv.size(); ++i) EXPECT_EQ(pdv[i], static_cast<double>(i) * -1e-4);
  const auto hm = r.get("hands_meanl").as_float();
  ASSERT_EQ(hm.size(), 45u);
  for (std::size_t i = 0; i < 45; ++i)
    EXPECT_EQ(hm[i], static_cast<float>(i) * 0.1f);  // numpy: float32(i) * 0.1 in float32
  expect_input_error([&] { r.get("expression"); }, {"expression.npy", "v_template, f"});
}

TEST(Npz, AmassLikeClip) {
  const auto gender = mogras::io::read_npz_member(fixture("amass_tiny_poses.npz"), "gender");
  EXPECT_EQ(gender.as_string(), "female");
  const NpzReader r(fixture("amass_tiny_poses.npz"));
  EXPECT_EQ(r.get("mocap_framerate").scalar_double(), 120.0);
  const NpyArray poses = r.get("poses");
  poses.expect_shape({4, 156});
  const auto pv = poses.as_double();
  for (std::size_t i = 0; i < pv.size(); ++i) EXPECT_EQ(pv[i], static_cast<double>(i) * 1e-3);
  const auto t = r.get("trans").as_matrix();
  EXPECT_EQ(t(3, 2), 11 * 0.1);
  EXPECT_EQ(r.get("betas").size(), 16u);
  EXPECT_EQ(r.get("dmpls").as_double(), std::vector<double>(32, 0.0));
}

TEST(Npz, Zip64CentralDirectory) {
  const auto z = mogras::io::read_npz(fixture("zip64.npz"));
  ASSERT_EQ(z.size(), 2u);
  EXPECT_EQ(z.at("a").as_double(), (std::vector<double>{0, 2, 4, 6, 8}));
  EXPECT_EQ(z.at("b").as_int64(), (std::vector<std::int64_t>{1, 2, 3, 4}));
}

TEST(Npz, StreamedArchiveWithDataDescriptors) {
  // Written by Python's zipfile to an unseekable stream: local headers hold zero sizes.
  const auto z = mogras::io::read_npz(fixture("streamed.npz"));
  EXPECT_EQ(z.at("gender").as_string(), "female");
  EXPECT_EQ(z.at("mocap_framerate").scalar_double(), 120.0);
  const auto pv = z.at("poses").as_double();
  ASSERT_EQ(pv.size(), 4u * 156u);
  for (std::size_t i = 0; i < pv.size(); ++i) EXPECT_EQ(pv[i], static_cast<double>(i) * 1e-3);
}

// ---- refused and broken archives ---------------------------------------------------------

TEST(Npz, PickledObjectArrayIsRefusedOthersStillReadable) {
  const NpzReader r(fixture("object.npz"));
  EXPECT_EQ(r.keys(), (std::vector<std::string>{"ok", "obj"}));
  EXPECT_EQ(r.get("ok").as_int64(), (std::vector<std::int64_t>{0, 1, 2}));
  expect_input_error([&] { r.get("obj"); },
                     {"object.npz", "unsupported array encoding (object/pickled array): obj"});
  expect_input_error([&] { mogras::io::read_npz(fixture("object.npz")); },
                     {"unsupported array encoding (object/pickled array): obj"});
}

TEST(Npz, BrokenArchivesAreInputErrors) {
  expect_input_error([&] { mogras::io::read_npz(fixture("truncated.npz")); },
                     {"truncated.npz", "truncated"});
  expect_input_error([&] { NpzReader(fixture("encrypted.npz")); },
                     {"encrypted.npz", "member v_template.npy", "encrypted"});
  expect_input_error([&] { NpzReader(fixture("bzip2.npz")); },
                     {"bzip2.npz", "member x.npy", "unsupported compression method 12"});
  expect_input_error([&] { NpzReader(fixture("not_npy.npz")); },
                     {"not_npy.npz", "member readme.txt", "not a .npy"});
  expect_input_error([&] { NpzReader(fixture("v1.npy")); }, {"no end of central directory"});
  expect_input_error([&] { NpzReader(fixture("missing.npz")); }, {"missing.npz", "not found"});
  // Bad CRC in the first member only.
  const NpzReader r(fixture("bad_crc.npz"));
  expect_input_error([&] { r.get("v_template"); },
                     {"bad_crc.npz", "member v_template.npy", "CRC-32 mismatch"});
  EXPECT_EQ(r.get("f").size(), 36u);
}

TEST(Npz, EveryTruncationIsAnInputError) {
  const auto dir = mogras::test::scratch_dir();
  std::map<std::string, NpyArray> arrays;
  const std::vector<double> v = arange(40);
  arrays["a"] = mogras::io::make_npy(std::span<const double>(v), {8, 5});
  arrays["b"] = mogras::io::make_npy_string("male");
  for (bool compress : {false, true}) {
    const auto full_path = dir / "full.npz";
    mogras::io::write_npz(full_path, arrays, compress);
    const auto full = file_bytes(full_path);
    // Every cut in the directory and end records, every 7th byte before them.
    const std::size_t dir_start = full.size() - 120;
    for (std::size_t n = 0; n < full.size(); n += (n < dir_start ? 7 : 1)) {
      const auto cut = dir / "cut.npz";
      put_bytes(cut, std::vector<std::uint8_t>(full.begin(), full.begin() + n));
      EXPECT_THROW(mogras::io::read_npz(cut), InputError) << "cut at " << n;
    }
    // Any flipped byte in the member data is caught (CRC, inflate or .npy checks).
    const NpzReader r(full_path);
    const auto& m = r.members()[0];
    const std::size_t data_off = static_cast<std::size_t>(m.local_header_offset) + 30 + 5;
    for (std::size_t k = 0; k < m.compressed_size; k += 3) {
      auto bad = full;
      bad[data_off + k] ^= 0x10;
      const auto p = dir / "flip.npz";
      put_bytes(p, bad);
      EXPECT_THROW(NpzReader(p).get("a"), InputError) << "flip at " << k;
    }
  }
}

TEST(Npz, RandomCorruptionNeverEscapesAsAnotherError) {
  // Random byte changes anywhere in numpy's archives: the result is either a successful read
  // or an InputError, never a crash, a hang or another exception type.
  const auto dir = mogras::test::scratch_dir();
  for (const char* name : {"smplx_tiny.npz", "dtypes_deflated.npz", "zip64.npz"}) {
    const auto full = file_bytes(fixture(name));
    mogras::Rng rng({2024, mogras::hash_string(name)});
    int errors = 0;
    for (int t = 0; t < 150; ++t) {
      auto bad = full;
      const int flips = static_cast<int>(rng.uniform_int(1, 4));
      for (int k = 0; k < flips; ++k) {
        // Half of the changes hit the last 300 bytes (directory and end records).
        const std::int64_t lo =
            rng.bernoulli(0.5) ? std::max<std::int64_t>(0, std::int64_t(full.size()) - 300) : 0;
        const auto pos =
            static_cast<std::size_t>(rng.uniform_int(lo, std::int64_t(full.size()) - 1));
        bad[pos] = static_cast<std::uint8_t>(rng.next_u64());
      }
      const auto p = dir / "bad.npz";
      put_bytes(p, bad);
      try {
        mogras::io::read_npz(p);
      } catch (const InputError&) {
        ++errors;
      } catch (const std::exception& e) {
        ADD_FAILURE() << name << " trial " << t << ": " << e.what();
      }
    }
    EXPECT_GT(errors, 50) << name;  // most corruptions must be detected
  }
}

TEST(Npy, RandomHeaderCorruptionIsInputError) {
  const auto good =
      npy_image("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }", le_doubles({1, 2, 3}));
  mogras::Rng rng(77);
  for (int t = 0; t < 2000; ++t) {
    auto bad = good;
    const auto pos = static_cast<std::size_t>(rng.uniform_int(0, 10 + 56 - 1));  // magic+header
    bad[pos] = static_cast<std::uint8_t>(rng.next_u64());
    try {
      const NpyArray a = mogras::io::parse_npy(bad, "f", "k");
      EXPECT_EQ(a.raw.size(), a.size() * a.itemsize);
    } catch (const InputError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "trial " << t << ": " << e.what();
    }
  }
}

// ---- writing -----------------------------------------------------------------------------

std::map<std::string, NpyArray> sample_arrays() {
  std::map<std::string, NpyArray> m;
  std::vector<double> d(30);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = std::sin(static_cast<double>(i)) * 10;
  m["doubles"] = mogras::io::make_npy(std::span<const double>(d), {10, 3});
  const std::vector<float> f = {1.5f, -2.25f, 1e-7f, 3e8f};
  m["floats"] = mogras::io::make_npy(std::span<const float>(f), {2, 2});
  const std::vector<std::int64_t> i64 = {std::numeric_limits<std::int64_t>::min(), -1, 0,
                                         std::numeric_limits<std::int64_t>::max()};
  m["i64"] = mogras::io::make_npy(std::span<const std::int64_t>(i64), {4});
  const std::vector<std::int32_t> i32 = {-7, 8, 9, 10, 11, 12};
  m["i32"] = mogras::io::make_npy(std::span<const std::int32_t>(i32), {3, 2, 1});
  const std::vector<std::uint32_t> u32 = {0, 4294967295u, 10475};
  m["u32"] = mogras::io::make_npy(std::span<const std::uint32_t>(u32), {3});
  const std::vector<std::uint8_t> u8 = {0, 255};
  m["u8"] = mogras::io::make_npy(std::span<const std::uint8_t>(u8), {2});
  m["mask"] = mogras::io::make_npy_bool({true, false, true}, {3});
  m["rate"] = mogras::io::make_npy_scalar(120.0);
  m["count"] = mogras::io::make_npy_scalar(std::int64_t{-5});
  m["gender"] = mogras::io::make_npy_string("neutral");
  m["gender_b"] = mogras::io::make_npy_string("female", true);
  m["utf8"] = mogras::io::make_npy_string("\xc3\xa9t\xc3\xa9 \xe2\x82\xac");
  m["empty"] = mogras::io::make_npy(std::span<const double>(), {0, 3});
  // A large compressible member.
  std::vector<double> big(20000, 0.25);
  m["zeros"] = mogras::io::make_npy(std::span<const double>(big), {20000});
  return m;
}

void expect_same_arrays(const std::map<std::string, NpyArray>& got,
                        const std::map<std::string, NpyArray>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (const auto& [k, w] : want) {
    const auto it = got.find(k);
    ASSERT_NE(it, got.end()) << k;
    EXPECT_EQ(it->second.descr(), w.descr()) << k;
    EXPECT_EQ(it->second.shape, w.shape) << k;
    EXPECT_EQ(it->second.raw, w.raw) << k;
    EXPECT_EQ(it->second.key, k);
  }
}

TEST(NpzWrite, RoundTripStoredDeflatedAndZip64) {
  const auto dir = mogras::test::scratch_dir();
  const auto arrays = sample_arrays();
  std::uintmax_t sizes[2] = {0, 0};
  for (bool compress : {false, true}) {
    for (bool zip64 : {false, true}) {
      const auto p = dir / "out.npz";
      mogras::io::detail::write_npz_impl(p, arrays, compress, zip64);
      EXPECT_FALSE(std::filesystem::exists(dir / "out.npz.tmp"));
      const auto back = mogras::io::read_npz(p);
      expect_same_arrays(back, arrays);
      const NpzReader r(p);
      for (const auto& m : r.members()) EXPECT_EQ(m.method, compress ? 8 : 0);
      if (!zip64) sizes[compress] = std::filesystem::file_size(p);
    }
  }
  EXPECT_LT(sizes[1] * 10, sizes[0]);  // 20000 equal doubles deflate well
  const auto back = mogras::io::read_npz(dir / "out.npz");
  EXPECT_EQ(back.at("gender").as_string(), "neutral");
  EXPECT_EQ(back.at("gender_b").as_string(), "female");
  EXPECT_EQ(back.at("utf8").as_string(), "\xc3\xa9t\xc3\xa9 \xe2\x82\xac");
  EXPECT_EQ(back.at("utf8").descr(), "<U5");  // e-acute t e-acute space euro
  EXPECT_EQ(back.at("rate").scalar_double(), 120.0);
  EXPECT_EQ(back.at("mask").as_int64(), (std::vector<std::int64_t>{1, 0, 1}));
  EXPECT_EQ(back.at("u32").as_int64(), (std::vector<std::int64_t>{0, 4294967295, 10475}));
}

TEST(NpzWrite, RewritesFixturesIdentically) {
  // Reading numpy's archive and writing it again preserves every array (both encodings).
  const auto dir = mogras::test::scratch_dir();
  const auto zoo = mogras::io::read_npz(fixture("dtypes_stored.npz"));
  for (bool compress : {false, true}) {
    mogras::io::write_npz(dir / "zoo.npz", zoo, compress);
    check_dtype_zoo(mogras::io::read_npz(dir / "zoo.npz"), false);
  }
}

TEST(NpyWrite, RoundTripAndOverwrite) {
  const auto dir = mogras::test::scratch_dir();
  const auto arrays = sample_arrays();
  for (const auto& [k, a] : arrays) {
    const auto p = dir / (k + ".npy");
    mogras::io::write_npy(p, a);
    const auto bytes = file_bytes(p);
    // The data starts at a multiple of 64 bytes, as numpy writes it.
    ASSERT_GE(bytes.size(), 64u);
    EXPECT_EQ((bytes.size() - a.raw.size()) % 64, 0u) << k;
    const NpyArray b = mogras::io::read_npy(p);
    EXPECT_EQ(b.descr(), a.descr()) << k;
    EXPECT_EQ(b.shape, a.shape) << k;
    EXPECT_EQ(b.raw, a.raw) << k;
  }
  // Overwriting replaces the file.
  const auto p = dir / "doubles.npy";
  mogras::io::write_npy(p, mogras::io::make_npy_scalar(2.0));
  EXPECT_EQ(mogras::io::read_npy(p).scalar_double(), 2.0);
}

TEST(NpyWrite, InvalidInputsAreErrors) {
  const std::vector<double> v = {1, 2, 3};
  EXPECT_THROW(mogras::io::make_npy(std::span<const double>(v), {2, 2}), Error);
  EXPECT_THROW(mogras::io::make_npy(std::span<const double>(v), {-3}), Error);
  EXPECT_THROW(mogras::io::make_npy_string("\xff"), Error);
  NpyArray a = mogras::io::make_npy(std::span<const double>(v), {3});
  a.raw.pop_back();
  EXPECT_THROW(mogras::io::encode_npy(a), Error);
  const auto dir = mogras::test::scratch_dir();
  std::map<std::string, NpyArray> m;
  m[""] = mogras::io::make_npy_scalar(1.0);
  EXPECT_THROW(mogras::io::write_npz(dir / "x.npz", m, false), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.npz"));
  EXPECT_THROW(mogras::io::write_npz(dir / "no" / "such" / "x.npz", {}, false), Error);
}

TEST(Npy, FloatToIntegerConversionIsChecked) {
  const std::vector<double> ok = {-3, 0, 4e15};
  EXPECT_EQ(mogras::io::make_npy(std::span<const double>(ok), {3}).as_int64(),
            (std::vector<std::int64_t>{-3, 0, 4000000000000000}));
  const std::vector<double> frac = {1, 2.5};
  expect_input_error([&] { mogras::io::make_npy(std::span<const double>(frac), {2}).as_int64(); },
                     {"integer values", "element 1"});
  const std::vector<double> nan = {std::nan("")};
  EXPECT_THROW(mogras::io::make_npy(std::span<const double>(nan), {1}).as_int64(), InputError);
}

}  // namespace
