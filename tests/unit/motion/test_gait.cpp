// Procedural walks on the built-in body, checked through the forward model: planted soles do
// not slide and touch the floor, the pelvis keeps the requested speed and turning rate, the
// legs reach their footprints exactly, arms swing against the legs, the output is
// deterministic, and bad options are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "mogras/body/lbs.hpp"
#include "mogras/body/skin.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/motion/gait.hpp"

#include "builtin_body.hpp"

using namespace mogras;
using namespace mogras::motion;

namespace {

const test_support::BuiltinBody& fixture() {
  return test_support::builtin_body();
}

/// Sole vertices per frame and side.
struct Soles {
  std::vector<std::array<body::RowMatX3d, 2>> v;
};
Soles soles(const Clip& clip) {
  const auto& fx = fixture();
  Soles s;
  for (int f = 0; f < clip.num_frames(); ++f) {
    const body::BodyPose pose = frame_pose(clip, f);
    s.v.push_back({body::pose_vertices(fx.model, pose, fx.groups.soles[0]),
                   body::pose_vertices(fx.model, pose, fx.groups.soles[1])});
  }
  return s;
}

struct SkateStats {
  double max_speed = 0;       ///< m/s, horizontal, of sole vertices below the contact height
  double max_speed_foot = 0;  ///< the same for sole vertices skinned >= 95 % to ankle + foot
  double max_lowest = -1e9, min_lowest = 1e9;  ///< lowest sole vertex per frame
  long contact_pairs = 0;
};
SkateStats skating(const Clip& clip, double contact_height) {
  const Soles s = soles(clip);
  SkateStats st;
  for (std::size_t f = 0; f < s.v.size(); ++f) {
    double lowest = 1e9;
    for (int side = 0; side < 2; ++side) {
      const auto& a = s.v[f][static_cast<std::size_t>(side)];
      lowest = std::min(lowest, a.col(2).minCoeff());
      if (f + 1 == s.v.size()) continue;
      const auto& b = s.v[f + 1][static_cast<std::size_t>(side)];
      for (Eigen::Index i = 0; i < a.rows(); ++i) {
        if (a(i, 2) > contact_height || b(i, 2) > contact_height) continue;
        const double speed = (b.row(i).head<2>() - a.row(i).head<2>()).norm() * clip.fps;
        st.max_speed = std::max(st.max_speed, speed);
        const std::uint32_t v =
            fixture().groups.soles[static_cast<std::size_t>(side)][static_cast<std::size_t>(i)];
        const int ankle = side == 0 ? body::kLeftAnkle : body::kRightAnkle;
        const int foot = side == 0 ? body::kLeftFoot : body::kRightFoot;
        if (fixture().model.weights(v, ankle) + fixture().model.weights(v, foot) >= 0.95)
          st.max_speed_foot = std::max(st.max_speed_foot, speed);
        ++st.contact_pairs;
      }
    }
    st.max_lowest = std::max(st.max_lowest, lowest);
    st.min_lowest = std::min(st.min_lowest, lowest);
  }
  return st;
}

std::vector<Vec3d> pelvis_path(const Clip& clip) {
  std::vector<Vec3d> p;
  for (int f = 0; f < clip.num_frames(); ++f)
    p.push_back(body::pose_joints(fixture().model, frame_pose(clip, f))[0]);
  return p;
}

double path_length_xy(const std::vector<Vec3d>& p) {
  double len = 0;
  for (std::size_t i = 1; i < p.size(); ++i) len += (p[i] - p[i - 1]).head<2>().norm();
  return len;
}

}  // namespace

static void check_PlantedSolesDoNotSlideAndTouchTheFloor() {
  for (double turn : {0.0, 0.5}) {
    GaitOptions o;
    o.speed = 1.3;
    o.step_length = 0.7;
    o.turn_rate = turn;
    o.duration = 3.0;
    GaitInfo info;
    const Clip clip = make_walk(fixture().model, o, &info);
    ASSERT_EQ(clip.num_frames(), 91);
    const SkateStats st = skating(clip, 0.01);
    std::printf(
        "turn %.2f rad/s: max horizontal speed of sole vertices below 1 cm: %.4f m/s "
        "(all), %.4f m/s (skinned >= 95 %% to the foot) over %ld vertex-frames; lowest "
        "sole %.4f .. %.4f m\n",
        turn, st.max_speed, st.max_speed_foot, st.contact_pairs, st.min_lowest, st.max_lowest);
    EXPECT_GT(st.contact_pairs, 10000);
    // The foot itself is fixed (below), the built-in body's soles carry no knee weight
    // (SkinWeightOptions::sole_rigid_low) and no weight of the other leg
    // (SkinWeightOptions::max_tree_distance): a planted sole does not move at all (before the
    // rigid soles up to 8.6 cm/s, following the shin; before the tree rule 2.4 cm/s, following
    // the other foot's swing).
    EXPECT_LT(st.max_speed_foot, 1e-6);
    EXPECT_LT(st.max_speed, 1e-6);
    EXPECT_GT(st.min_lowest, -0.003);  // never below -1 cm; in fact within a few mm
    EXPECT_LT(st.max_lowest, 0.003);
    EXPECT_LT(info.max_planted_ik_error, 1e-9);
  }
}

static void check_PlantedAnklesAreAtTheirFootprintsInTheForwardModel() {
  GaitOptions o;
  o.turn_rate = -0.4;
  o.phase = 0.3;
  GaitInfo info;
  const Clip clip = make_walk(fixture().model, o, &info);
  ASSERT_EQ(info.planted.size(), static_cast<std::size_t>(clip.num_frames()));
  int planted = 0;
  double max_knee = 0;  // flexion of a planted leg
  std::vector<Vec3d> prev;
  for (int f = 0; f < clip.num_frames(); ++f) {
    const auto J = body::pose_joints(fixture().model, frame_pose(clip, f));
    const std::size_t fi = static_cast<std::size_t>(f);
    EXPECT_TRUE(info.planted[fi][0] || info.planted[fi][1]) << "frame " << f << " in flight";
    for (int s = 0; s < 2; ++s) {
      const int ankle = s == 0 ? body::kLeftAnkle : body::kRightAnkle;
      const int knee = s == 0 ? body::kLeftKnee : body::kRightKnee;
      const int hip = s == 0 ? body::kLeftHip : body::kRightHip;
      if (info.planted[fi][static_cast<std::size_t>(s)]) {
        ++planted;
        max_knee =
            std::max(max_knee, clip.frames[fi].body[static_cast<std::size_t>(knee - 1)].norm());
        EXPECT_LT((J[ankle] - info.ankle_target[fi][static_cast<std::size_t>(s)]).norm(), 1e-9);
      }
      // The knee bends forward: ahead of the hip-ankle line along the body's facing.
      const Vec2d fwd = forward_direction(clip.frames[fi]);
      const Vec3d u = (J[ankle] - J[hip]).normalized();
      const Vec3d off = (J[knee] - J[hip]) - (J[knee] - J[hip]).dot(u) * u;
      EXPECT_GT(off.head<2>().dot(fwd), 0.0) << "frame " << f << " side " << s;
      // Planted: the foot joint (toes) stays where it was (the whole foot is rigid and fixed).
      const int foot = s == 0 ? body::kLeftFoot : body::kRightFoot;
      if (f > 0 && info.planted[fi][static_cast<std::size_t>(s)] &&
          info.planted[fi - 1][static_cast<std::size_t>(s)]) {
        EXPECT_LT((J[foot] - prev[static_cast<std::size_t>(foot)]).norm(), 1e-9);
      }
    }
    prev = J;
  }
  EXPECT_GT(planted, clip.num_frames());  // double support
  std::printf("largest knee flexion of a planted leg: %.1f deg\n", degrees(max_knee));
  EXPECT_LT(max_knee, 0.9);
}

static void check_PelvisSpeedAndStepLengthMatchTheOptions() {
  for (double speed : {0.8, 1.2, 1.6}) {
    GaitOptions o;
    o.speed = speed;
    o.step_length = 0.45 + 0.15 * speed;
    o.duration = 4.0;
    GaitInfo info;
    const Clip clip = make_walk(fixture().model, o, &info);
    const auto p = pelvis_path(clip);
    const double mean_speed = path_length_xy(p) / clip.duration();
    std::printf("speed %.2f: pelvis path %.4f m/s, cadence %.1f steps/min\n", speed, mean_speed,
                info.cadence);
    EXPECT_NEAR(mean_speed / speed, 1.0, 0.05);
    EXPECT_NEAR(info.cadence, 60.0 * speed / o.step_length, 1e-9);
    // Successive footprints of one foot are a stride (2 L) apart.
    std::vector<Vec3d> plants;
    for (std::size_t f = 1; f < info.planted.size(); ++f)
      if (info.planted[f][0] && !info.planted[f - 1][0]) plants.push_back(info.ankle_target[f][0]);
    ASSERT_GE(plants.size(), 2u);
    for (std::size_t i = 1; i < plants.size(); ++i)
      EXPECT_NEAR((plants[i] - plants[i - 1]).norm(), 2 * o.step_length, 1e-9);
  }
  // Cadence given: step length follows.
  GaitOptions o;
  o.step_length = 0;
  o.cadence = 110;
  o.speed = 1.1;
  GaitInfo info;
  make_walk(fixture().model, o, &info);
  EXPECT_NEAR(info.step_length, 60.0 * 1.1 / 110, 1e-12);
}

static void check_PathTurnsAtTheRequestedRate() {
  for (double rate : {-0.6, 0.0, 0.3, 0.8}) {
    GaitOptions o;
    o.turn_rate = rate;
    o.duration = 4.0;
    o.heading = 0.4;
    GaitInfo info;
    const Clip clip = make_walk(fixture().model, o, &info);
    const auto p = pelvis_path(clip);
    // Chords over one stride at the start and at the end (the sway is periodic).
    const int s = static_cast<int>(std::lround(info.stride_time * clip.fps));
    const Vec3d a = p[static_cast<std::size_t>(s)] - p[0];
    const Vec3d b = p.back() - p[p.size() - 1 - static_cast<std::size_t>(s)];
    const double turned = std::atan2(a.x() * b.y() - a.y() * b.x(), a.x() * b.x() + a.y() * b.y());
    const double expected = rate * (clip.duration() - s / clip.fps);
    std::printf("turn rate %.2f: turned %.4f rad, expected %.4f\n", rate, turned, expected);
    EXPECT_NEAR(turned, expected, 0.02 + 0.02 * std::abs(expected));
    // Initial direction follows `heading`; the start is near the origin.
    EXPECT_NEAR(std::atan2(a.y(), a.x()), 0.4 + rate * 0.5 * s / clip.fps, 0.03);
    EXPECT_LT(p[0].head<2>().norm(), 0.05);
    // Facing follows the path (within the pelvis yaw oscillation).
    const Vec2d fwd = forward_direction(clip.frames.back());
    const double expect_heading = 0.4 + rate * clip.duration();
    const double diff = std::remainder(std::atan2(fwd.y(), fwd.x()) - expect_heading, 2 * kPi);
    EXPECT_LT(std::abs(diff), o.pelvis_yaw + 1e-6);
  }
}

static void check_ArmsSwingOppositeToTheLegs() {
  GaitOptions o;
  o.duration = 3.0;
  const Clip clip = make_walk(fixture().model, o);
  double corr_same = 0, corr_opposite = 0;
  for (int f = 0; f < clip.num_frames(); ++f) {
    const auto J = body::pose_joints(fixture().model, frame_pose(clip, f));
    const Vec2d fwd = forward_direction(clip.frames[static_cast<std::size_t>(f)]);
    auto ahead = [&](int j) { return (J[j] - J[0]).head<2>().dot(fwd); };
    corr_same += ahead(body::kLeftWrist) * ahead(body::kLeftAnkle);
    corr_opposite += ahead(body::kLeftWrist) * ahead(body::kRightAnkle);
    // Hands hang below the shoulders.
    EXPECT_LT(J[body::kLeftWrist].z(), J[body::kLeftShoulder].z() - 0.3);
  }
  EXPECT_LT(corr_same, 0);
  EXPECT_GT(corr_opposite, 0);
}

static void check_PelvisBobsTwicePerStride() {
  GaitOptions o;
  o.duration = 4.0;
  GaitInfo info;
  const Clip clip = make_walk(fixture().model, o, &info);
  const auto p = pelvis_path(clip);
  double lo = 1e9, hi = -1e9;
  for (const Vec3d& x : p) {
    lo = std::min(lo, x.z());
    hi = std::max(hi, x.z());
  }
  int maxima = 0;  // upward crossings of the middle height
  for (std::size_t i = 1; i < p.size(); ++i)
    if (p[i - 1].z() < 0.5 * (lo + hi) && p[i].z() >= 0.5 * (lo + hi)) ++maxima;
  std::printf("pelvis bob %.4f m peak to peak\n", hi - lo);
  EXPECT_GT(hi - lo, 0.02);
  EXPECT_LT(hi - lo, 0.08);
  const double strides = clip.duration() / info.stride_time;
  EXPECT_NEAR(maxima, 2 * strides, 1.5);
  EXPECT_GT(info.pelvis_height, lo);
  EXPECT_LT(info.pelvis_height, hi);
  // Level pelvis with bob_fraction 0.
  o.bob_fraction = 0;
  const auto q = pelvis_path(make_walk(fixture().model, o));
  for (const Vec3d& x : q) EXPECT_NEAR(x.z(), q[0].z(), 1e-12);
}

static void check_DeterministicAndShapeAware() {
  GaitOptions o;
  o.turn_rate = 0.2;
  const Clip a = make_walk(fixture().model, o), b = make_walk(fixture().model, o);
  ASSERT_EQ(a.num_frames(), b.num_frames());
  for (int f = 0; f < a.num_frames(); ++f) {
    const auto& x = a.frames[static_cast<std::size_t>(f)];
    const auto& y = b.frames[static_cast<std::size_t>(f)];
    EXPECT_EQ(x.transl, y.transl);
    EXPECT_EQ(x.global_orient, y.global_orient);
    for (int j = 0; j < body::kNumBodyJoints; ++j)
      EXPECT_EQ(x.body[static_cast<std::size_t>(j)], y.body[static_cast<std::size_t>(j)]);
  }
  // A taller body: its soles still touch the floor and do not slide.
  o.betas = {1.5, 0.0, 0.5};
  const Clip tall = make_walk(fixture().model, o);
  EXPECT_EQ(tall.betas, o.betas);
  const SkateStats st = skating(tall, 0.01);
  EXPECT_LT(st.max_speed, 1e-6);
  EXPECT_GT(st.min_lowest, -0.003);
  EXPECT_LT(st.max_lowest, 0.003);
  EXPECT_GT(pelvis_path(tall)[0].z(), pelvis_path(a)[0].z() + 0.05);
}

static void check_BadOptionsAreRefused() {
  const auto& m = fixture().model;
  auto expect_config_error = [&](GaitOptions o, const std::string& fragment) {
    try {
      make_walk(m, o);
      ADD_FAILURE() << "no ConfigError for " << fragment;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  GaitOptions o;
  o.cadence = 100;
  expect_config_error(o, "not both");
  o = {};
  o.step_length = 0;
  expect_config_error(o, "both 0");
  o = {};
  o.speed = -1;
  expect_config_error(o, "speed");
  o = {};
  o.duration = 0;
  expect_config_error(o, "duration");
  o = {};
  o.step_length = 1.45;
  expect_config_error(o, "too long for the leg");
  o = {};
  o.phase = 1.0;
  expect_config_error(o, "phase");
  o = {};
  o.turn_rate = std::nan("");
  expect_config_error(o, "turn_rate");
  o = {};
  o.betas.assign(5, 0.1);  // the built-in body has 4
  expect_config_error(o, "betas");
}

// Grouped so the built-in body is built once per process (ctest runs each test alone).
TEST(Gait, FeetAndLegs) {
  check_PlantedSolesDoNotSlideAndTouchTheFloor();
  check_PlantedAnklesAreAtTheirFootprintsInTheForwardModel();
  check_DeterministicAndShapeAware();
}

TEST(Gait, PathPelvisAndArms) {
  check_PelvisSpeedAndStepLengthMatchTheOptions();
  check_PathTurnsAtTheRequestedRate();
  check_PelvisBobsTwicePerStride();
  check_ArmsSwingOppositeToTheLegs();
  check_BadOptionsAreRefused();
}
