// BABEL walk segments from small JSON fixtures (tests/data/babel) in both layouts, cut out of
// the AMASS fixtures (tests/data/amass): walk-word matching, merging, cutting into pieces,
// duration limits, time -> frame rounding, and failures reported while the rest loads.
#include <gtest/gtest.h>

#include <algorithm>

#include "expect_error.hpp"
#include "mogras/core/error.hpp"
#include "mogras/motion/babel.hpp"
#include "test_paths.hpp"

using namespace mogras;
using namespace mogras::motion;

namespace {
std::filesystem::path babel(const std::string& name) {
  return test::source_dir() / "tests" / "data" / "babel" / name;
}
std::filesystem::path amass_root() {
  return test::source_dir() / "tests" / "data" / "amass";
}
bool has_failure(const std::vector<ClipFailure>& f, const std::string& file_part,
                 const std::string& reason_part) {
  return std::any_of(f.begin(), f.end(), [&](const ClipFailure& x) {
    return x.file.find(file_part) != std::string::npos &&
           x.reason.find(reason_part) != std::string::npos;
  });
}
}  // namespace

TEST(Babel, MainLayoutSegments) {
  const BabelWalks w = parse_babel_walks(babel("babel_main.json"));
  // 1001: frame labels [0.5, 2] and [1.5, 3.2] merge ("Walk" counts, "sidewalk" does not);
  // 1002: no frame labels, the sequence label covers [0, 9] -> [0, 4], [4, 8], [8, 9];
  // 1006 (0.6 s) is too short; 1008 has no walk.
  std::vector<std::tuple<std::string, int, double, double>> got;
  for (const auto& s : w.segments) got.emplace_back(s.babel_sid, s.piece, s.start_t, s.end_t);
  const std::vector<std::tuple<std::string, int, double, double>> want = {
      {"1001", 0, 0.5, 3.2}, {"1002", 0, 0.0, 4.0}, {"1002", 1, 4.0, 8.0}, {"1002", 2, 8.0, 9.0},
      {"1003", 0, 0.0, 2.0}, {"1004", 0, 0.0, 1.5}, {"1007", 0, 4.5, 6.0}};
  EXPECT_EQ(got, want);
  EXPECT_EQ(w.segments[0].feat_p, "TinyMocap/babel_walk_stageii.npz");
  // 1005: act_cat is a string; 1009: not an object.
  ASSERT_EQ(w.failures.size(), 2u);
  EXPECT_TRUE(has_failure(w.failures, "babel_main.json", "sequence 1005: label 0: act_cat"));
  EXPECT_TRUE(has_failure(w.failures, "babel_main.json", "sequence 1009"));
}

TEST(Babel, ExtraLayoutSegments) {
  const BabelWalks w = parse_babel_walks(babel("babel_extra.json"));
  std::vector<std::tuple<std::string, int, double, double>> got;
  for (const auto& s : w.segments) got.emplace_back(s.babel_sid, s.piece, s.start_t, s.end_t);
  // 2001: two annotators' frame labels merge to [0, 2.5] (sequence labels ignored);
  // 2002: no frame labels, "Walking" over [0, 5] -> [0, 4] and [4, 5]; 2003: nothing.
  const std::vector<std::tuple<std::string, int, double, double>> want = {
      {"2001", 0, 0.0, 2.5}, {"2002", 0, 0.0, 4.0}, {"2002", 1, 4.0, 5.0}};
  EXPECT_EQ(got, want);
  EXPECT_TRUE(w.failures.empty());
}

TEST(Babel, WalkWordsAndLimits) {
  const std::string text = R"({
    "a": {"feat_p": "a.npz", "dur": 10, "frame_ann": {"labels": [
      {"act_cat": ["WALK backwards"], "start_t": 0, "end_t": 1.5},
      {"act_cat": ["crosswalk", "walker"], "start_t": 2, "end_t": 4},
      {"act_cat": ["walked"], "start_t": 5, "end_t": 5.5},
      {"act_cat": ["walks"], "start_t": 5.5, "end_t": 12}]}}})";
  BabelOptions o;
  o.min_duration = 1.0;
  o.max_duration = 2.0;
  const BabelWalks w = parse_babel_walks_text(text, "inline.json", o);
  // [0, 1.5]; [5, 5.5] + [5.5, 12] touch -> [5, 10] after clamping to dur -> 2 s pieces.
  std::vector<std::pair<double, double>> got;
  for (const auto& s : w.segments) got.emplace_back(s.start_t, s.end_t);
  const std::vector<std::pair<double, double>> want = {
      {0.0, 1.5}, {5.0, 7.0}, {7.0, 9.0}, {9.0, 10.0}};
  EXPECT_EQ(got, want);
  EXPECT_EQ(w.segments[0].babel_sid, "a");  // no babel_sid: the key
  test::expect_input_error([] { parse_babel_walks(babel("babel_truncated.json")); },
                           {"babel_truncated.json", "invalid JSON"});
  test::expect_input_error([] { parse_babel_walks_text("[1, 2]", "list.json"); },
                           {"list.json", "keyed by sequence id"});
}

// Found with the fuzz targets (tests/fuzz/fuzz_json.cpp): times beyond any AMASS sequence (a label
// up to 1e300 s made the parser cut pieces until memory ran out), numbers that overflow a double
// (an escaping nlohmann::json::out_of_range), deeply nested values in messages (json::dump
// overflowed the stack) and a babel_sid that is a list.
TEST(Babel, HostileValuesAreFailuresOrInputErrors) {
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  const std::string text = R"({
    "long": {"feat_p": "a.npz", "frame_ann": {"labels": [
      {"act_cat": ["walk"], "start_t": 0, "end_t": 1e300}]}},
    "dur": {"feat_p": "a.npz", "dur": 1e300, "seq_ann": {"labels": [{"act_cat": ["walk"]}]}},
    "deep": {"feat_p": "a.npz", "dur": 3, "frame_ann": {"labels": [{"act_cat": )" +
                           deep + R"(}]}},
    "sid": {"feat_p": "a.npz", "babel_sid": )" +
                           deep + R"(},
    "ok": {"feat_p": "a.npz", "dur": 3600, "seq_ann": {"labels": [{"act_cat": ["walk"]}]}}})";
  const BabelWalks w = parse_babel_walks_text(text, "hostile.json");
  EXPECT_EQ(w.segments.size(), 900u);  // "ok": an hour in 4 s pieces
  ASSERT_EQ(w.failures.size(), 4u);
  EXPECT_TRUE(has_failure(w.failures, "hostile.json",
                          "sequence long: label 0: 'end_t' = 1e+300 s is longer than any AMASS "
                          "sequence (at most 3600 s)"));
  EXPECT_TRUE(has_failure(w.failures, "hostile.json", "sequence dur: 'dur' = 1e+300 s"));
  EXPECT_TRUE(has_failure(w.failures, "hostile.json",
                          "sequence deep: label 0: act_cat entry is not a string: [[[["));
  EXPECT_TRUE(has_failure(w.failures, "hostile.json",
                          "sequence sid: 'babel_sid' is not a number or a string: [[[["));
  test::expect_input_error(
      [] { parse_babel_walks_text(R"({"a": {"feat_p": "x", "dur": 1e400}})", "big.json"); },
      {"big.json", "invalid JSON", "number overflow"});
}

TEST(Babel, LoadCutsClipsAndReportsFailures) {
  const BabelClips c = load_babel_walks(babel("babel_main.json"), amass_root());
  std::vector<std::string> ids;
  for (const auto& x : c.clips) ids.push_back(x.id);
  const std::vector<std::string> want = {"babel/1001/0", "babel/1002/0", "babel/1002/1",
                                         "babel/1002/2"};
  EXPECT_EQ(ids, want);
  ASSERT_EQ(c.clips.size(), 4u);
  // 1001: [0.5, 3.2] s at 30 fps -> frames 15..96 of the resampled clip (file frames 30..192
  // of the 60 fps file, pose_body[f, 0] = 0.01 f, trans x = f / 60).
  const Clip& a = c.clips[0];
  EXPECT_EQ(a.num_frames(), 82);
  EXPECT_DOUBLE_EQ(a.fps, 30.0);
  EXPECT_EQ(a.source, "amass");
  EXPECT_NE(a.file.find("babel_walk_stageii.npz"), std::string::npos);
  EXPECT_DOUBLE_EQ(a.frames[0].body[0].x(), static_cast<double>(static_cast<float>(0.01 * 30)));
  EXPECT_NEAR(a.frames.back().transl.x(), 192.0 / 60.0, 1e-6);
  // 1002 (30 fps file, feat_p as given): [0, 4] -> 0..120, [4, 8] -> 120..240, [8, 9] -> 240..270.
  EXPECT_EQ(c.clips[1].num_frames(), 121);
  EXPECT_DOUBLE_EQ(c.clips[1].duration(), 4.0);
  EXPECT_EQ(c.clips[3].num_frames(), 31);
  EXPECT_NEAR(c.clips[2].frames[0].transl.x(), 4.0, 1e-6);
  EXPECT_NEAR(c.clips[3].frames.back().transl.x(), 9.0, 1e-6);
  // Failures: missing clip, broken clip, a label beyond the clip, and the two malformed entries.
  EXPECT_EQ(c.failures.size(), 5u);
  EXPECT_TRUE(has_failure(c.failures, "missing_poses.npz", "not found"));
  EXPECT_TRUE(has_failure(c.failures, "broken_nan_stageii.npz", "non-finite"));
  EXPECT_TRUE(has_failure(c.failures, "babel_walk_stageii.npz", "sequence 1007"));
  EXPECT_TRUE(has_failure(c.failures, "babel_main.json", "sequence 1005"));
  for (const auto& f : c.failures)
    std::printf("failure: %s: %s\n", f.file.c_str(), f.reason.c_str());

  const BabelClips e = load_babel_walks(babel("babel_extra.json"), amass_root());
  ASSERT_EQ(e.clips.size(), 3u);
  EXPECT_EQ(e.clips[0].id, "babel/2001/0");
  EXPECT_EQ(e.clips[0].num_frames(), 76);  // [0, 2.5] s
  EXPECT_EQ(e.clips[2].num_frames(), 31);  // [4, 5] s
  EXPECT_TRUE(e.failures.empty());
}
