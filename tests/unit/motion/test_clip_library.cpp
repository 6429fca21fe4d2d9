// The clip library: procedural walks, AMASS files, BABEL segments and BVH files in one
// id-sorted list; deterministic for a seed; failures recorded while the rest loads; duration
// limits (long clips keep their end); deterministic picking.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "mogras/body/skin.hpp"
#include "mogras/core/error.hpp"
#include "mogras/motion/clip_library.hpp"

#include "builtin_body.hpp"
#include "test_paths.hpp"

using namespace mogras;
using namespace mogras::motion;

namespace {

const body::BodyModel& model() {
  return test_support::builtin_body().model;
}
std::string amass(const std::string& name) {
  return (test::source_dir() / "tests" / "data" / "amass" / name).string();
}
std::string babel(const std::string& name) {
  return (test::source_dir() / "tests" / "data" / "babel" / name).string();
}

ClipLibraryOptions mixed_options() {
  ClipLibraryOptions o;
  o.seed = 7;
  o.procedural_count = 4;
  o.amass_files = {amass("babel_long_poses.npz"), amass("tiny_smplh_poses.npz"),
                   amass("broken_nan_stageii.npz"), amass("not_there_poses.npz")};
  o.babel_files = {babel("babel_extra.json")};
  o.amass_root = (test::source_dir() / "tests" / "data" / "amass").string();
  return o;
}

std::vector<std::string> ids(const ClipLibrary& lib) {
  std::vector<std::string> v;
  for (const auto& c : lib.clips) v.push_back(c.id);
  return v;
}

bool same_frames(const Clip& a, const Clip& b) {
  if (a.num_frames() != b.num_frames()) return false;
  for (int f = 0; f < a.num_frames(); ++f) {
    const auto& x = a.frames[static_cast<std::size_t>(f)];
    const auto& y = b.frames[static_cast<std::size_t>(f)];
    if (x.transl != y.transl || x.global_orient != y.global_orient || x.body != y.body)
      return false;
  }
  return true;
}

}  // namespace

static void check_mix_of_sources() {
  const ClipLibrary lib = build_clip_library(model(), mixed_options());
  const std::vector<std::string> want = {
      "amass/babel_long_poses", "babel/2001/0",    "babel/2002/0",    "babel/2002/1",
      "procedural/0000",        "procedural/0001", "procedural/0002", "procedural/0003"};
  EXPECT_EQ(ids(lib), want);
  for (const auto& f : lib.failures)
    std::printf("failure: %s: %s\n", f.file.c_str(), f.reason.c_str());
  ASSERT_EQ(lib.failures.size(), 3u);  // too short, non-finite, missing
  EXPECT_NE(lib.failures[0].reason.find("non-finite"), std::string::npos);
  EXPECT_NE(lib.failures[1].reason.find("not_there_poses.npz"), std::string::npos);
  EXPECT_NE(lib.failures[2].reason.find("shorter than min_duration"), std::string::npos);
  EXPECT_NE(lib.failures[2].file.find("tiny_smplh_poses.npz"), std::string::npos);

  // The 9 s AMASS clip keeps its last 4 s (trans x = t, 1 m/s).
  const Clip& a = lib.clips[static_cast<std::size_t>(lib.find("amass/babel_long_poses"))];
  EXPECT_EQ(a.num_frames(), 121);
  EXPECT_NEAR(a.frames.front().transl.x(), 5.0, 1e-6);
  EXPECT_NEAR(a.frames.back().transl.x(), 9.0, 1e-6);
  EXPECT_EQ(a.betas.size(), 4u);  // 16 in the file, the built-in body has 4
  for (const Clip& c : lib.clips) {
    EXPECT_DOUBLE_EQ(c.fps, 30.0) << c.id;
    EXPECT_GE(c.duration(), 1.0 - 1e-9) << c.id;
    EXPECT_LE(c.duration(), 4.0 + 1e-9) << c.id;
    EXPECT_NO_THROW(validate(c));
  }
  EXPECT_EQ(lib.find("procedural/0004"), -1);
}

static void check_deterministic() {
  ClipLibraryOptions o;
  o.seed = 11;
  o.procedural_count = 5;
  const ClipLibrary a = build_clip_library(model(), o), b = build_clip_library(model(), o);
  ASSERT_EQ(ids(a), ids(b));
  std::set<int> lengths;
  for (std::size_t i = 0; i < a.clips.size(); ++i) {
    EXPECT_TRUE(same_frames(a.clips[i], b.clips[i])) << a.clips[i].id;
    lengths.insert(a.clips[i].num_frames());
    EXPECT_GE(a.clips[i].duration(), 1.5 - 1e-9);
  }
  EXPECT_GT(lengths.size(), 1u);  // durations drawn per walk
  // Walk i does not depend on how many walks there are.
  o.procedural_count = 2;
  const ClipLibrary c = build_clip_library(model(), o);
  EXPECT_TRUE(same_frames(c.clips[1], a.clips[1]));
  // Another seed gives other walks.
  o.seed = 12;
  const ClipLibrary d = build_clip_library(model(), o);
  EXPECT_FALSE(same_frames(d.clips[0], a.clips[0]));
}

static void check_pick() {
  ClipLibraryOptions o;
  o.procedural_count = 3;
  o.duration = {1.0, 1.2};
  const ClipLibrary lib = build_clip_library(model(), o);
  Rng r1({5, 1}), r2({5, 1});
  std::vector<int> counts(3, 0);
  for (int i = 0; i < 300; ++i) {
    const int k = pick_clip_index(lib, r1);
    EXPECT_EQ(&pick_clip(lib, r2), &lib.clips[static_cast<std::size_t>(k)]);
    ++counts[static_cast<std::size_t>(k)];
  }
  for (int c : counts) EXPECT_GT(c, 70);
  EXPECT_THROW(pick_clip(ClipLibrary{}, r1), Error);
}

// One test for everything that needs the built-in body (built once per process).
TEST(ClipLibrary, SourcesDeterminismAndPicking) {
  check_mix_of_sources();
  check_deterministic();
  check_pick();
}

TEST(ClipLibrary, BadOptions) {
  ClipLibraryOptions o;
  EXPECT_NO_THROW(validate(o));
  o.speed = {1.5, 1.0};
  EXPECT_THROW(validate(o), ConfigError);
  o = {};
  o.duration = {0.5, 2.0};  // below min_duration
  EXPECT_THROW(validate(o), ConfigError);
  o = {};
  o.babel_files = {"x.json"};  // no amass_root
  EXPECT_THROW(validate(o), ConfigError);
  o = {};
  o.procedural_count = -1;
  EXPECT_THROW(validate(o), ConfigError);
}

TEST(ClipLibrary, BvhFiles) {
  MOGRAS_REQUIRE_REAL_FILE(walk, "motions/cmu_walk_example.bvh");
  const auto scratch = test::scratch_dir();
  const std::string broken = (scratch / "broken.bvh").string();
  { std::ofstream(broken) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n"; }
  ClipLibraryOptions o;
  o.procedural_count = 0;
  o.bvh_files = {walk.string(), broken};
  const ClipLibrary lib = build_clip_library(model(), o);
  ASSERT_EQ(lib.clips.size(), 1u);
  EXPECT_EQ(lib.clips[0].id, "bvh/cmu_walk_example");
  EXPECT_EQ(lib.clips[0].source, "bvh");
  EXPECT_DOUBLE_EQ(lib.clips[0].fps, 30.0);
  EXPECT_LE(lib.clips[0].duration(), 4.0 + 1e-9);
  ASSERT_EQ(lib.failures.size(), 1u);
  EXPECT_EQ(lib.failures[0].file, broken);
}
