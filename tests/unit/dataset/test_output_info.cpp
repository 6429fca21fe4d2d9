// The consistency checks of `mogras info` on plain arrays: CSR offsets, index ranges, column
// lengths, TOML key counting and the min / median / max summary.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mogras/dataset/output_info.hpp"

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

}  // namespace
}  // namespace mogras::dataset
