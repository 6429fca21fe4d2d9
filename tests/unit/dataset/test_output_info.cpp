// The consistency checks of `mogras info` on plain arrays: CSR offsets, index ranges, column
// lengths, TOML key counting and the min / median / max summary.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "mogras/dataset/output_info.hpp"
#include "mogras/dataset/scene_rebuild.hpp"
#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/file.hpp"

namespace mogras::dataset {
namespace {

using V = std::vector<std::int64_t>;

bool has(const std::optional<std::string>& p, const std::string& part) {
  return p && p->find(part) != std::string::npos;
}

TEST(OutputInfoCsr, ConsistentOffsetsPass) {
  // Dropped rows (-1, 0) anywhere, empty rows (offset = running end, 0).
  EXPECT_FALSE(check_csr(V{0, -1, 3, 3, -1, 7}, V{3, 0, 0, 4, 0, 2}, 9, "t"));
  EXPECT_FALSE(check_csr(V{}, V{}, 0, "t"));
  EXPECT_FALSE(check_csr(V{-1, -1}, V{0, 0}, 0, "t"));
}

TEST(OutputInfoCsr, EachDefectIsFound) {
  // Does not end at the target's row count (too few / too many target rows).
  EXPECT_TRUE(has(check_csr(V{0, 3}, V{3, 4}, 8, "t"), "end at 7 but the target has 8"));
  EXPECT_TRUE(has(check_csr(V{0, 3}, V{3, 4}, 6, "t"), "rows up to 7 but the target has 6"));
  // Not monotone (overlap), and a gap.
  EXPECT_TRUE(has(check_csr(V{0, 2}, V{3, 4}, 7, "t"),
                  "row 1: offset 2 where the previous rows "
                  "end at 3 (not monotone)"));
  EXPECT_TRUE(has(check_csr(V{0, 4}, V{3, 4}, 8, "t"), "(a gap)"));
  // A dropped row that claims rows, a negative count, unequal lengths.
  EXPECT_TRUE(has(check_csr(V{0, -1}, V{3, 2}, 3, "t"), "row 1: offset -1 with 2 rows"));
  EXPECT_TRUE(has(check_csr(V{0}, V{-1}, 0, "t"), "negative count"));
  EXPECT_TRUE(has(check_csr(V{0, 1}, V{1}, 1, "t"), "2 offsets but 1 counts"));
  // The message names the columns.
  EXPECT_TRUE(has(check_csr(V{1}, V{1}, 2, "/sequences/first_frame"), "/sequences/first_frame"));
}

TEST(OutputInfoIndex, RangeAndNoneMarker) {
  EXPECT_FALSE(check_index(V{0, 4, 2}, 0, 5, "t"));
  EXPECT_FALSE(check_index(V{-1, 4}, -1, 5, "t"));
  const auto p = check_index(V{0, 5, -1, 7}, 0, 5, "t");
  EXPECT_TRUE(has(p, "3 values outside [0, 5), first row 1 = 5")) << p.value_or("");
  EXPECT_TRUE(has(check_index(V{-2}, -1, 5, "t"), "first row 0 = -2"));
  EXPECT_TRUE(has(check_index(V{0}, 0, 0, "t"), "outside [0, 0)"));  // empty target table
}

TEST(OutputInfoColumns, TheOddColumnIsNamed) {
  EXPECT_FALSE(check_column_lengths("scenes", {{"a", 6}, {"b", 6}, {"c", 6}}));
  EXPECT_FALSE(check_column_lengths("scenes", {}));
  const auto p = check_column_lengths("sequences", {{"a", 6}, {"kept", 5}, {"c", 6}});
  EXPECT_TRUE(has(p, "/sequences: columns of unequal length (6 rows in most): kept has 5"))
      << p.value_or("");
  EXPECT_FALSE(has(p, "a has"));
}

TEST(OutputInfoConfig, CountsKeyLinesOnly) {
  EXPECT_EQ(count_toml_keys(""), 0);
  EXPECT_EQ(count_toml_keys("# a = 1\n[run]\nseed = 3\n  output = \"x=y.h5\"\n\n[scenes]\n"
                            "count = 6\nids = [\n  \"a\",\n]\n"),
            4);
}

TEST(OutputInfoSummary, MinMedianMax) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto s = summarise("m", "m", {5, 1, nan, 3});
  EXPECT_EQ(s.count, 3);
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.median, 3);
  EXPECT_EQ(s.max, 5);
  s = summarise("m", "m", {4, 1, 2, 10});
  EXPECT_EQ(s.median, 3);  // mean of the two middle values
  s = summarise("m", "", {nan});
  EXPECT_EQ(s.count, 0);
  EXPECT_EQ(s.max, 0);
}

TEST(OutputInfoErrors, NotAnOutputIsNamed) {
  try {
    (void)read_output_info("/nonexistent/dir/x.h5");
    FAIL() << "no exception";
  } catch (const NotOutputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.h5: no such file"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)read_output_info("/tmp"), NotOutputError);
}

// open_output_file, shared by info, export, evaluate, render and report: what is not an
// output is refused with a message naming the file, and a FIFO is refused without opening it
// (HDF5 would block on it).
TEST(OutputFile, WhatIsNotAnOutputIsRefusedByName) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("mogras_output_file_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto message = [](const fs::path& p,
                          std::initializer_list<const char*> attributes) -> std::string {
    try {
      (void)open_output_file(p, attributes);
    } catch (const NotOutputError& e) {
      return e.what();
    }
    return "opened";
  };
  const auto dflt = [&](const fs::path& p) {
    return message(p, {"schema_version", "mogras_version", "config"});
  };
  EXPECT_EQ(dflt(dir / "none.h5"), (dir / "none.h5").string() + ": no such file");
  EXPECT_NE(dflt(dir).find(dir.string() + ": is a directory"), std::string::npos);
  ASSERT_EQ(mkfifo((dir / "fifo.h5").c_str(), 0600), 0);
  EXPECT_NE(dflt(dir / "fifo.h5").find("fifo.h5: is not a regular file"), std::string::npos);
  std::ofstream(dir / "text.h5") << "not HDF5\n";
  EXPECT_NE(dflt(dir / "text.h5").find("text.h5: not an HDF5 file"), std::string::npos);
  {
    auto f = io::h5::File::create_serial(dir / "other.h5");
    io::h5::write_attribute(f.root(), "schema_version", "2");
  }
  EXPECT_NE(dflt(dir / "other.h5")
                .find("other.h5: an HDF5 file but not a mogras output (no root attribute "
                      "mogras_version)"),
            std::string::npos);
  // With only the attributes it has, the same file opens.
  EXPECT_EQ(message(dir / "other.h5", {"schema_version"}), "opened");
  fs::remove_all(dir);
}

// The /scenes table export and evaluate read whole: no short column only with a row per id in
// every column (three for the grids), a short one named; and a row as rebuild_scene checks it.
TEST(SceneTable, ConsistencyAndStoredRows) {
  SceneTable t;
  t.id = {"a", "b"};
  t.index = {3, 7};
  t.split = {0, 2};
  t.num_vertices = {10, 20};
  t.num_faces = {11, 21};
  t.occupied_voxels = {12, 22};
  t.voxel_size = {0.02, 0.04};
  t.voxel_dims = {1, 2, 3, 4, 5, 6};
  t.voxel_origin = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  ASSERT_EQ(t.short_column(), "");
  const StoredScene b = t.stored(1);
  EXPECT_EQ(b.id, "b");
  EXPECT_EQ(b.num_vertices, 20);
  EXPECT_EQ(b.num_faces, 21);
  EXPECT_EQ(b.occupied_voxels, 22);
  EXPECT_EQ(b.voxel_size, 0.04);
  EXPECT_EQ(b.voxel_dims, (std::array<std::int64_t, 3>{4, 5, 6}));
  EXPECT_EQ(b.voxel_origin, (std::array<double, 3>{0.4, 0.5, 0.6}));
  EXPECT_THROW((void)t.stored(2), std::out_of_range);
  // Each column one row short (or one value short for the grids) is named.
  const auto short_by_one = [&](auto member) {
    SceneTable u = t;
    (u.*member).pop_back();
    return u.short_column();
  };
  EXPECT_EQ(short_by_one(&SceneTable::index), "/scenes/index has 1 values for 2 scenes");
  EXPECT_EQ(short_by_one(&SceneTable::split), "/scenes/split has 1 values for 2 scenes");
  EXPECT_EQ(short_by_one(&SceneTable::num_vertices),
            "/scenes/num_vertices has 1 values for 2 scenes");
  EXPECT_EQ(short_by_one(&SceneTable::num_faces), "/scenes/num_faces has 1 values for 2 scenes");
  EXPECT_EQ(short_by_one(&SceneTable::occupied_voxels),
            "/scenes/occupied_voxels has 1 values for 2 scenes");
  EXPECT_EQ(short_by_one(&SceneTable::voxel_dims), "/scenes/voxel_dims has 5 values for 2 scenes");
  EXPECT_EQ(short_by_one(&SceneTable::voxel_size), "/scenes/voxel_size has 1 values for 2 scenes");
  EXPECT_EQ(short_by_one(&SceneTable::voxel_origin),
            "/scenes/voxel_origin has 5 values for 2 scenes");
}

}  // namespace
}  // namespace mogras::dataset
