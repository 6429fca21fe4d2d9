// BVH reader, writer and forward kinematics: hand-computed answers for small files (channel
// orders, 0/3/6 channels, position channels on a child, end sites), tolerance of layout
// variants, round trips, the real CMU walk, and clear errors on broken copies.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "expect_error.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/io/bvh.hpp"
#include "test_paths.hpp"

using namespace mogras;
using namespace mogras::io;

namespace {

// Root at (1, 2, 3) turned 90 deg about Z; child A (offset (1, 0, 0)) with X then Y rotation
// (90, 90); its end site (0, 0, 1). Child B (offset (0, 1, 0)) with the same angles in Y X
// order, end site (0, 0, 1). Child C: 6 channels, positions interleaved with a rotation; D:
// no channels.
const char* kSmall = R"(HIERARCHY
ROOT Root
{
  OFFSET 0.5 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT A
  {
    OFFSET 1 0 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    End Site
    {
      OFFSET 0 0 1
    }
  }
  JOINT B
  {
    OFFSET 0 1 0
    CHANNELS 3 Yrotation Xrotation Zrotation
    End Site
    {
      OFFSET 0 0 1
    }
  }
  JOINT C
  {
    OFFSET 0 0 2
    CHANNELS 6 Zrotation Xposition Yposition Zposition Xrotation Yrotation
    JOINT D
    {
      OFFSET 1 0 0
      CHANNELS 0
      End Site
      {
        OFFSET 0 1 0
      }
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0.5 2 3 90 0 0 90 90 0 90 90 0 0 10 20 30 0 0
0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
)";

void expect_near(const Vec3d& a, const Vec3d& b, double tol = 1e-12) {
  EXPECT_LE((a - b).norm(), tol) << "got " << a.transpose() << ", expected " << b.transpose();
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// Line n (1-based) of text removed.
std::string without_line(const std::string& text, int n) {
  std::size_t b = 0;
  for (int i = 1; i < n; ++i) b = text.find('\n', b) + 1;
  const std::size_t e = text.find('\n', b);
  return text.substr(0, b) + text.substr(e + 1);
}

}  // namespace

TEST(Bvh, SmallFileStructure) {
  const Bvh b = parse_bvh(kSmall, "small.bvh");
  ASSERT_EQ(b.joints.size(), 5u);
  EXPECT_EQ(b.joints[0].name, "Root");
  EXPECT_EQ(b.joints[0].parent, -1);
  EXPECT_EQ(b.joints[4].name, "D");
  EXPECT_EQ(b.joints[4].parent, 3);
  EXPECT_EQ(b.joints[3].parent, 0);
  EXPECT_EQ(b.joints[3].first_channel, 12);
  EXPECT_EQ(b.joints[4].channels.size(), 0u);
  EXPECT_EQ(b.joints[1].line, 6);
  EXPECT_EQ(b.num_channels, 18);
  EXPECT_EQ(b.num_frames, 2);
  EXPECT_DOUBLE_EQ(b.frame_time, 0.5);
  ASSERT_EQ(b.end_sites.size(), 3u);
  EXPECT_EQ(b.end_sites[2].parent, 4);
  expect_near(b.end_sites[2].offset, Vec3d(0, 1, 0));
  EXPECT_EQ(b.find_joint("C"), 3);
  EXPECT_EQ(b.find_joint("c"), -1);
}

TEST(Bvh, ForwardKinematicsKnownAnswers) {
  const Bvh b = parse_bvh(kSmall, "small.bvh");
  const BvhPose p = bvh_frame_pose(b, 0);
  // Root: offset + position channels; rotation Rz(90).
  expect_near(p.positions[0], Vec3d(1, 2, 3));
  // A = root + Rz(90) (1, 0, 0).
  expect_near(p.positions[1], Vec3d(1, 3, 3));
  // A's end: Rz(90) Rx(90) Ry(90) (0, 0, 1): Ry takes +Z to +X, Rx keeps it, Rz takes it to +Y.
  expect_near(p.end_sites[0], Vec3d(1, 4, 3));
  // B = root + Rz(90) (0, 1, 0) = root + (-1, 0, 0); B's end: Rz(90) Ry(90) Rx(90) (0, 0, 1):
  // Rx takes +Z to -Y, Ry keeps it, Rz takes -Y to +X.
  expect_near(p.positions[2], Vec3d(0, 2, 3));
  expect_near(p.end_sites[1], Vec3d(1, 2, 3));
  // C: t = offset (0, 0, 2) + positions (10, 20, 30) in the root frame: Rz(90) (10, 20, 32)
  // = (-20, 10, 32); C's own rotation is 0, so D = C + Rz(90) (1, 0, 0) = C + (0, 1, 0) and
  // D's end = D + Rz(90) (0, 1, 0) = D + (-1, 0, 0).
  expect_near(p.positions[3], Vec3d(1 - 20, 2 + 10, 3 + 32));
  expect_near(p.positions[4], Vec3d(-19, 13, 35));
  expect_near(p.end_sites[2], Vec3d(-20, 13, 35));
  // World rotation of A: Rz(90) Rx(90) Ry(90) as a product of matrices.
  const double h = std::numbers::pi / 2;
  const Mat3d expected =
      (Eigen::AngleAxisd(h, Vec3d::UnitZ()) * Eigen::AngleAxisd(h, Vec3d::UnitX()) *
       Eigen::AngleAxisd(h, Vec3d::UnitY()))
          .toRotationMatrix();
  EXPECT_LT((p.rotations[1] - expected).norm(), 1e-12);

  // The rest pose (and frame 1, all zero) is the summed offsets.
  const BvhPose r = bvh_rest_pose(b);
  expect_near(r.positions[0], Vec3d(0.5, 0, 0));
  expect_near(r.positions[3], Vec3d(0.5, 0, 2));
  expect_near(r.end_sites[2], Vec3d(1.5, 1, 2));
  const BvhPose f1 = bvh_frame_pose(b, 1);
  for (std::size_t j = 0; j < b.joints.size(); ++j) expect_near(f1.positions[j], r.positions[j]);
  EXPECT_THROW(bvh_frame_pose(b, 2), Error);
}

TEST(Bvh, GeneralRotationMatchesChannelProduct) {
  // A single joint with 3 rotation channels in every order gives R_first R_second R_third.
  const char* orders[6][3] = {{"X", "Y", "Z"}, {"X", "Z", "Y"}, {"Y", "X", "Z"},
                              {"Y", "Z", "X"}, {"Z", "X", "Y"}, {"Z", "Y", "X"}};
  const double a[3] = {30, -50, 70};
  for (auto& o : orders) {
    std::string text = "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 3";
    for (auto* c : o) text += std::string(" ") + c + "rotation";
    text += "\nEnd Site\n{\nOFFSET 1 2 3\n}\n}\nMOTION\nFrames: 1\nFrame Time: 1\n30 -50 70\n";
    const Bvh b = parse_bvh(text, "order.bvh");
    Mat3d R = Mat3d::Identity();
    for (int i = 0; i < 3; ++i) {
      const Vec3d axis = Vec3d::Unit(o[i][0] - 'X');
      R = R * Eigen::AngleAxisd(a[i] * std::numbers::pi / 180, axis).toRotationMatrix();
    }
    const BvhPose p = bvh_frame_pose(b, 0);
    expect_near(p.end_sites[0], R * Vec3d(1, 2, 3), 1e-12);
  }
}

TEST(Bvh, EulerDecompositionRoundTrip) {
  Rng rng({7, 1});
  const BvhChannel X = BvhChannel::kXrotation, Y = BvhChannel::kYrotation,
                   Z = BvhChannel::kZrotation;
  const std::array<BvhChannel, 3> orders[6] = {{X, Y, Z}, {X, Z, Y}, {Y, X, Z},
                                               {Y, Z, X}, {Z, X, Y}, {Z, Y, X}};
  for (const auto& o : orders) {
    for (int t = 0; t < 50; ++t) {
      const double a[3] = {rng.uniform(-180, 180), rng.uniform(-89, 89), rng.uniform(-180, 180)};
      const Mat3d R = bvh_rotation(o, a);
      const auto e = bvh_euler_degrees(R, o);
      EXPECT_LT((bvh_rotation(o, e) - R).norm(), 1e-12);
      EXPECT_NEAR(e[1], a[1], 1e-9);
    }
    // Gimbal lock: the middle angle at +-90.
    for (double mid : {90.0, -90.0}) {
      const double a[3] = {20, mid, 35};
      const Mat3d R = bvh_rotation(o, a);
      EXPECT_LT((bvh_rotation(o, bvh_euler_degrees(R, o)) - R).norm(), 1e-9);
    }
  }
}

TEST(Bvh, LayoutVariantsParseTheSame) {
  const Bvh ref = parse_bvh(kSmall, "small.bvh");
  std::string v = replace_all(kSmall, "\n", "\r\n");
  v = replace_all(v, "  ", "\t \t");
  v = replace_all(v, "OFFSET", "\r\n\r\n OFFSET ");
  v = replace_all(v, "Frames: 2", "Frames:2");
  v = replace_all(v, "JOINT C\r\n  {", "JOINT C {");
  v = replace_all(v, "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0",
                  "\r\n+0 -0 0. .0 0e3 0 0 0 0 0 0 0 0 0 0 0 0 0 \t ");
  v = "\xEF\xBB\xBF" + v + "\r\n\r\n";
  const Bvh b = parse_bvh(v, "variant.bvh");
  ASSERT_EQ(b.joints.size(), ref.joints.size());
  for (std::size_t j = 0; j < b.joints.size(); ++j) {
    EXPECT_EQ(b.joints[j].name, ref.joints[j].name);
    EXPECT_EQ(b.joints[j].channels, ref.joints[j].channels);
    expect_near(b.joints[j].offset, ref.joints[j].offset, 0);
  }
  EXPECT_EQ(b.values, ref.values);
  EXPECT_EQ(b.end_sites.size(), ref.end_sites.size());
}

TEST(Bvh, WriterRoundTripIsExact) {
  Bvh b = parse_bvh(kSmall, "small.bvh");
  Rng rng({7, 2});
  for (double& x : b.values) x = rng.uniform(-200, 200);
  b.joints[2].name = "Name With Spaces";
  const auto dir = mogras::test::scratch_dir();
  write_bvh(dir / "out.bvh", b);
  const Bvh c = read_bvh(dir / "out.bvh");
  ASSERT_EQ(c.joints.size(), b.joints.size());
  for (std::size_t j = 0; j < b.joints.size(); ++j) {
    EXPECT_EQ(c.joints[j].name, b.joints[j].name);
    EXPECT_EQ(c.joints[j].parent, b.joints[j].parent);
    EXPECT_EQ(c.joints[j].channels, b.joints[j].channels);
    EXPECT_EQ(c.joints[j].offset, b.joints[j].offset);
  }
  ASSERT_EQ(c.end_sites.size(), b.end_sites.size());
  for (std::size_t e = 0; e < b.end_sites.size(); ++e) {
    EXPECT_EQ(c.end_sites[e].parent, b.end_sites[e].parent);
    EXPECT_EQ(c.end_sites[e].offset, b.end_sites[e].offset);
  }
  EXPECT_EQ(c.values, b.values);
  EXPECT_EQ(c.frame_time, b.frame_time);
  EXPECT_EQ(format_bvh(c), format_bvh(b));
}

TEST(Bvh, RealCmuWalk) {
  MOGRAS_REQUIRE_REAL_FILE(path, "motions/cmu_walk_example.bvh");
  const Bvh b = read_bvh(path);
  EXPECT_EQ(b.joints.size(), 31u);
  EXPECT_EQ(b.end_sites.size(), 7u);
  EXPECT_EQ(b.num_frames, 278);
  EXPECT_EQ(b.num_channels, 96);
  EXPECT_NEAR(1.0 / b.frame_time, 120.0, 1e-3);
  EXPECT_EQ(b.joints[0].name, "Hips");
  ASSERT_EQ(b.joints[0].channels.size(), 6u);
  EXPECT_EQ(b.joints[0].channels[3], BvhChannel::kZrotation);
  EXPECT_EQ(b.joints[0].channels[5], BvhChannel::kXrotation);
  const int hips = 0, lupleg = b.find_joint("LeftUpLeg"), lleg = b.find_joint("LeftLeg"),
            lfoot = b.find_joint("LeftFoot"), head = b.find_joint("Head"),
            larm = b.find_joint("LeftArm"), lhand = b.find_joint("LeftHand"),
            rarm = b.find_joint("RightArm"), rhand = b.find_joint("RightHand");
  ASSERT_GT(std::min({lupleg, lleg, lfoot, head, larm, lhand, rarm, rhand}), 0);

  // Frame 0 is a T-pose, Y up: legs straight down, arms horizontal along +-X.
  const BvhPose p0 = bvh_frame_pose(b, 0);
  EXPECT_LT(std::abs(p0.positions[lfoot].x() - p0.positions[lupleg].x()), 0.5);
  EXPECT_LT(p0.positions[lfoot].y(), p0.positions[lupleg].y() - 12);
  EXPECT_LT(std::abs(p0.positions[lhand].y() - p0.positions[larm].y()), 1.5);  // within ~10 deg
  EXPECT_GT(p0.positions[lhand].x() - p0.positions[larm].x(), 7.5);
  EXPECT_GT(p0.positions[rarm].x() - p0.positions[rhand].x(), 7.5);

  // Every frame: bone lengths are the offsets' lengths; the head is above the hips.
  BvhPose p;
  double max_bone_error = 0;
  for (int f = 0; f < b.num_frames; ++f) {
    bvh_forward_kinematics(b, b.frame(f), p);
    for (std::size_t j = 1; j < b.joints.size(); ++j) {
      const auto par = static_cast<std::size_t>(b.joints[j].parent);
      max_bone_error = std::max(
          max_bone_error,
          std::abs((p.positions[j] - p.positions[par]).norm() - b.joints[j].offset.norm()));
    }
    EXPECT_GT(p.positions[head].y(), p.positions[hips].y() + 5) << "frame " << f;
  }
  EXPECT_LT(max_bone_error, 1e-9);
  // The writer round-trips the real file exactly.
  const Bvh c = parse_bvh(format_bvh(b), "rewritten.bvh");
  EXPECT_EQ(c.values, b.values);
  ASSERT_EQ(c.joints.size(), b.joints.size());
  for (std::size_t j = 0; j < b.joints.size(); ++j) {
    EXPECT_EQ(c.joints[j].offset, b.joints[j].offset);
    EXPECT_EQ(c.joints[j].channels, b.joints[j].channels);
  }
  // A walk of about 65 units along +Z, little sideways drift.
  const Vec3d d = p.positions[hips] - p0.positions[hips];
  EXPECT_NEAR(d.z(), 65, 3);
  EXPECT_LT(std::abs(d.x()), 5);
}

TEST(Bvh, BrokenFilesGiveClearErrors) {
  using mogras::test::expect_input_error;
  const std::string s = kSmall;
  // Missing CHANNELS (line 9 of kSmall is A's CHANNELS): reported where End Site stands.
  expect_input_error([&] { parse_bvh(without_line(s, 9), "b.bvh"); },
                     {"b.bvh", "line 9", "expected CHANNELS in joint 'A'", "'End'"});
  expect_input_error([&] { parse_bvh(replace_all(s, "3 Yrotation X", "3 Wrotation X"), "b.bvh"); },
                     {"line 18", "expected a channel name", "'Wrotation'"});
  expect_input_error(
      [&] {
        parse_bvh(replace_all(s, "CHANNELS 3 Xrotation Yrotation Zrotation",
                              "CHANNELS 4 Xrotation Yrotation Zrotation"),
                  "b.bvh");
      },
      {"line 10", "4 channels declared", "'End'"});
  expect_input_error([&] { parse_bvh(replace_all(s, "CHANNELS 0", "CHANNELS -1"), "b.bvh"); },
                     {"line 31", "channel count of joint 'D'"});
  expect_input_error(
      [&] {
        parse_bvh(
            replace_all(s, "Xposition Yposition Zposition X", "Xposition Xposition Zposition X"),
            "b.bvh");
      },
      {"line 27", "Xposition appears twice in the channels of joint 'C'"});
  // Wrong value counts, non-numeric values, frame count mismatches.
  expect_input_error(
      [&] { parse_bvh(replace_all(s, "0 10 20 30 0 0\n", "0 10 20 30 0\n"), "b.bvh"); },
      {"frame 0 (line 42)", "expected 18 values", "found 17"});
  expect_input_error([&] { parse_bvh(replace_all(s, "10 20 30", "10 twenty 30"), "b.bvh"); },
                     {"frame 0 (line 42)", "value 15", "'twenty'"});
  expect_input_error([&] { parse_bvh(replace_all(s, "10 20 30", "10 nan 30"), "b.bvh"); },
                     {"frame 0", "'nan'"});
  expect_input_error([&] { parse_bvh(replace_all(s, "Frames: 2", "Frames: 3"), "b.bvh"); },
                     {"Frames count mismatch", "'Frames: 3'", "2 frame lines"});
  expect_input_error([&] { parse_bvh(replace_all(s, "Frames: 2", "Frames: 1"), "b.bvh"); },
                     {"line 43", "Frames count mismatch", "frame 1 starts here"});
  expect_input_error([&] { parse_bvh(replace_all(s, "Frames: 2", "Frames: two"), "b.bvh"); },
                     {"line 40", "frame count", "'two'"});
  expect_input_error(
      [&] { parse_bvh(replace_all(s, "Frame Time: 0.5", "Frame Time: 0"), "b.bvh"); },
      {"line 41", "positive frame time"});
  expect_input_error(
      [&] { parse_bvh(replace_all(s, "Frame Time: 0.5", "FrameTime: 0.5"), "b.bvh"); },
      {"line 41", "'FrameTime:'"});
  // Braces and sections.
  expect_input_error([&] { parse_bvh(without_line(s, 38), "b.bvh"); },
                     {"line 2", "unbalanced braces", "joint 'Root'", "before MOTION"});
  expect_input_error([&] { parse_bvh(replace_all(s, "MOTION", "}\nMOTION"), "b.bvh"); },
                     {"line 39", "unexpected '}'"});
  expect_input_error([&] { parse_bvh(s.substr(0, s.find("MOTION")), "b.bvh"); },
                     {"missing MOTION"});
  expect_input_error([&] { parse_bvh(s.substr(0, s.find("  JOINT B")), "b.bvh"); },
                     {"line 2", "unbalanced braces", "before the end of the file"});
  expect_input_error([&] { parse_bvh(replace_all(s, "HIERARCHY", "HIERARCHIE"), "b.bvh"); },
                     {"line 1", "expected HIERARCHY"});
  expect_input_error(
      [&] {
        parse_bvh(replace_all(s, "OFFSET 1 0 0\n    CHANNELS 3 X", "OFFSET 1 0\n    CHANNELS 3 X"),
                  "b.bvh");
      },
      {"line 9", "OFFSET z of joint 'A'", "'CHANNELS'"});
  expect_input_error(
      [&] {
        parse_bvh(
            replace_all(
                s, "End Site\n    {\n      OFFSET 0 0 1\n    }\n  }\n  JOINT B",
                "End Site\n    {\n      OFFSET 0 0 1\n      CHANNELS 0\n    }\n  }\n  JOINT B"),
            "b.bvh");
      },
      {"End Site has no CHANNELS"});
  expect_input_error([&] { parse_bvh("", "empty.bvh"); }, {"empty.bvh", "line 1", "empty"});
  // The file name comes from read_bvh.
  const auto dir = mogras::test::scratch_dir();
  { std::ofstream(dir / "broken.bvh") << replace_all(s, "Frames: 2", "Frames: 5"); }
  mogras::test::expect_input_error([&] { read_bvh(dir / "broken.bvh"); }, dir / "broken.bvh",
                                   "Frames count mismatch");
}

TEST(Bvh, BrokenCopiesOfTheRealFile) {
  MOGRAS_REQUIRE_REAL_FILE(path, "motions/cmu_walk_example.bvh");
  using mogras::test::expect_input_error;
  const std::string s = read_text(path);
  // Line 9 is LHipJoint's CHANNELS.
  expect_input_error([&] { parse_bvh(without_line(s, 9), "cmu.bvh"); },
                     {"cmu.bvh", "line 9", "expected CHANNELS in joint 'LHipJoint'"});
  // Frame 3 is on line 191: drop its last value.
  std::string t = s;
  std::size_t b = 0;
  for (int i = 1; i < 191; ++i) b = t.find('\n', b) + 1;
  std::size_t e = t.find('\n', b);
  std::string line = t.substr(b, e - b);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  line = line.substr(0, line.rfind(' '));
  t = t.substr(0, b) + line + t.substr(e);
  expect_input_error([&] { parse_bvh(t, "cmu.bvh"); },
                     {"frame 3 (line 191)", "expected 96 values", "found 95"});
  expect_input_error([&] { parse_bvh(replace_all(s, "Frames: 278", "Frames: 277"), "cmu.bvh"); },
                     {"line 465", "Frames count mismatch"});
}

namespace {
/// A chain of `n` joints, each the only child of the one before, with one frame of motion.
std::string nested_chain(int n) {
  std::string t = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n";
  for (int i = 1; i < n; ++i)
    t += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 0 1\nCHANNELS 0\n";
  for (int i = 0; i < n; ++i) t += "}\n";
  t += "MOTION\nFrames: 1\nFrame Time: 0.0333333\n0 0 0\n";
  return t;
}
}  // namespace

TEST(Bvh, FramesWithoutChannelsAreBoundedByTheFile) {
  // Found by tests/fuzz/fuzz_bvh.cpp: a skeleton without channels has empty frame lines, so
  // 'Frames: 100000000' went unchecked (and the clip library retargeted 10^8 frames). Each
  // empty frame still takes a line; a frame count the file cannot hold is refused.
  const std::string skeleton =
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: ";
  EXPECT_EQ(parse_bvh(skeleton + "2\nFrame Time: 0.5\n\n", "two.bvh").num_frames, 2);
  EXPECT_EQ(parse_bvh(skeleton + "1\nFrame Time: 0.5", "one.bvh").num_frames, 1);
  mogras::test::expect_input_error(
      [&] { parse_bvh(skeleton + "100000000\nFrame Time: 0.5\n", "huge.bvh"); },
      {"huge.bvh", "line 8", "'Frames: 100000000' but the skeleton has no channels"});
}

TEST(Bvh, JointNamesSurviveTheWriter) {
  // Found by tests/fuzz/fuzz_bvh.cpp: "ROOT A{{" named the joint "A{", written as "ROOT A{" and
  // read back as "A" with its brace. Refused; the writer refuses names no line can carry.
  mogras::test::expect_input_error(
      [] {
        parse_bvh(
            "HIERARCHY\nROOT A{{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 0\n"
            "Frame Time: 1\n",
            "brace.bvh");
      },
      {"brace.bvh", "line 2", "joint name 'A{' ends with '{'"});
  Bvh b = parse_bvh(kSmall, "small.bvh");
  EXPECT_EQ(parse_bvh(format_bvh(b), "again.bvh").joints[2].name, "B");
  for (const char* name : {"", "B{", " B", "B\t", "a\nb"}) {
    b.joints[2].name = name;
    EXPECT_THROW(format_bvh(b), mogras::Error) << name;
  }
}

TEST(Bvh, DeepNestingIsAnErrorNotACrash) {
  // 20,000 nested joints used to overflow the stack of the recursive hierarchy parser
  // (SIGSEGV on every rank); now a located InputError, and no recursion at all.
  // The hierarchy is parsed with an explicit stack: 256 levels (the plausibility bound) parse,
  // every joint the child of the one before; 257 do not.
  const Bvh ok = parse_bvh(nested_chain(256), "deep256.bvh");
  ASSERT_EQ(ok.joints.size(), 256u);
  for (std::size_t i = 0; i < ok.joints.size(); ++i)
    EXPECT_EQ(ok.joints[i].parent, static_cast<int>(i) - 1);
  mogras::test::expect_input_error([&] { parse_bvh(nested_chain(257), "deep257.bvh"); },
                                   {"deep257.bvh", "nested more than 256 levels"});
  mogras::test::expect_input_error([&] { parse_bvh(nested_chain(20000), "deep.bvh"); },
                                   {"deep.bvh", "line 1026", "nested more than 256 levels"});
}
