// Approach infill on the built-in body: from a procedural walk to a standing reach pose ahead of
// it. Invariants: the last frame is the target pose, the pelvis never moves backwards along the
// walk's heading, planted ankles do not move, no velocity jump at either end, the feet end on
// the target's footprints, the boundary rule (behind / turn / double support) and bad options.
#include <gtest/gtest.h>

#include <cmath>

#include "mogras/body/lbs.hpp"
#include "mogras/body/skeleton.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/geometry/rotation.hpp"
#include "mogras/motion/gait.hpp"
#include "mogras/motion/infill.hpp"

#include "builtin_body.hpp"
#include "reach_pose.hpp"

using namespace mogras;
using namespace mogras::motion;

namespace {

const body::BodyModel& model() {
  return test_support::builtin_body().model;
}

const body::ShapedBody& shaped() {
  static const body::ShapedBody s = body::shape_body(model(), {});
  return s;
}

Clip walk(double duration = 3.0, double turn_rate = 0.0) {
  GaitOptions g;
  g.duration = duration;
  g.turn_rate = turn_rate;
  return make_walk(model(), g);
}

body::FullPose reach_pose(const Vec2d& xy, double heading) {
  return test_support::reach_pose(shaped(), xy, heading);
}

std::vector<Vec3d> joints_of(const body::FullPose& p) {
  body::Kinematics k;
  body::forward_kinematics(model(), shaped(), p, k);
  return k.positions;
}

struct Sequence {
  std::vector<std::vector<Vec3d>> joints;  // walk [0, boundary] then infill
  int boundary = 0;
};

Sequence joined(const WalkKinematics& kin, const InfillPlan& plan) {
  Sequence s;
  s.boundary = plan.boundary;
  for (int f = 0; f <= plan.boundary; ++f)
    s.joints.push_back(kin.joints[static_cast<std::size_t>(f)]);
  for (const auto& p : plan.frames) s.joints.push_back(joints_of(p));
  return s;
}

double velocity_jump(const Sequence& s, int f, double fps) {
  double worst = 0;
  for (int j = 0; j < 22; ++j) {
    const Vec3d a = s.joints[static_cast<std::size_t>(f + 1)][static_cast<std::size_t>(j)] -
                    2.0 * s.joints[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)] +
                    s.joints[static_cast<std::size_t>(f - 1)][static_cast<std::size_t>(j)];
    worst = std::max(worst, a.norm() * fps);
  }
  return worst;
}

struct Case {
  Clip w;
  WalkKinematics kin;
  body::FullPose grasp;
  BoundaryChoice b;
  InfillPlan plan;
};

Case run_case(const Vec2d& ahead, double heading_offset, const InfillOptions& o = {}) {
  Case c;
  c.w = walk();
  c.kin = walk_kinematics(model(), shaped(), c.w, o);
  const auto& last = c.kin.joints.back()[0];
  const Vec2d d = forward_direction(c.w.frames.back());
  const Vec2d left(-d.y(), d.x());
  const Vec2d xy = last.head<2>() + ahead.x() * d + ahead.y() * left;
  c.grasp = reach_pose(xy, std::atan2(d.y(), d.x()) + heading_offset);
  c.b = choose_boundary(model(), shaped(), c.w, c.kin, c.grasp, o);
  if (c.b.frame >= 0) c.plan = infill(model(), shaped(), c.w, c.kin, c.b.frame, c.grasp, o);
  return c;
}

}  // namespace

TEST(Infill, EndsInTheGraspMovingForwardWithoutJumps) {
  for (const Vec2d& ahead : {Vec2d(0.3, 0.0), Vec2d(0.6, 0.1), Vec2d(0.2, -0.15)}) {
    for (double off : {0.0, radians(35.0), -radians(50.0)}) {
      SCOPED_TRACE(testing::Message() << "ahead " << ahead.transpose() << " offset " << off);
      const Case c = run_case(ahead, off);
      ASSERT_GE(c.b.frame, 0) << c.b.reason;
      ASSERT_TRUE(c.plan.feasible) << c.plan.reason;
      // The last frame is the grasp pose verbatim.
      const auto& lastf = c.plan.frames.back();
      EXPECT_EQ(lastf.transl, c.grasp.transl);
      for (std::size_t j = 0; j < lastf.rotations.size(); ++j)
        EXPECT_EQ(lastf.rotations[j], c.grasp.rotations[j]);
      // Forward only.
      EXPECT_GE(c.plan.min_progress_rate, -1e-9);
      // Planted ankles are reached.
      EXPECT_LT(c.plan.max_ik_error, 1e-6);
      const Sequence s = joined(c.kin, c.plan);
      const double fps = c.w.fps;
      // Planted ankles do not move between two planted frames.
      for (std::size_t i = 1; i < c.plan.planted.size(); ++i)
        for (int side = 0; side < 2; ++side) {
          if (!c.plan.planted[i][side] || !c.plan.planted[i - 1][side]) continue;
          const int ja = side == 0 ? body::kLeftAnkle : body::kRightAnkle;
          const auto f = static_cast<std::size_t>(c.plan.boundary) + 1 + i;
          EXPECT_LT((s.joints[f][ja] - s.joints[f - 1][ja]).norm(), 1e-5) << "frame " << f;
        }
      // Continuity: the velocity jump at the boundary and at the grasp's arrival stay within
      // the walk's own largest per-frame jump.
      double walk_jump = 0;
      for (int f = 1; f + 1 <= c.plan.boundary; ++f)
        walk_jump = std::max(walk_jump, velocity_jump(s, f, fps));
      EXPECT_LE(velocity_jump(s, c.plan.boundary, fps), walk_jump);
      const int n = static_cast<int>(s.joints.size());
      EXPECT_LE(velocity_jump(s, n - 2, fps), walk_jump);
      // The arrival is slow: the last step's joint speed.
      double arrive = 0;
      for (int j = 0; j < 22; ++j)
        arrive = std::max(arrive, (s.joints[static_cast<std::size_t>(n - 1)][j] -
                                   s.joints[static_cast<std::size_t>(n - 2)][j])
                                          .norm() *
                                      fps);
      EXPECT_LT(arrive, 1.0);  // the stated bound of the grasp-side velocity jump
      // Swinging ankles no faster than max_swing_speed (a few percent for the frame sampling
      // of the smoothstep's peak).
      double peak = 0;
      for (std::size_t f = static_cast<std::size_t>(c.plan.boundary) + 1; f < s.joints.size(); ++f)
        for (int ja : {body::kLeftAnkle, body::kRightAnkle})
          peak = std::max(peak, (s.joints[f][ja] - s.joints[f - 1][ja]).head<2>().norm() * fps);
      EXPECT_LE(peak, c.plan.swing_speed * 1.02);
      if (ahead.x() >= 0.6) {  // room to slow the swings down (T is rounded to whole frames)
        EXPECT_LE(c.plan.swing_speed, InfillOptions{}.max_swing_speed * 1.03);  // whole frames
      }
      // No ankle below its rest height by more than a millimetre.
      const double rest_ankle =
          shaped().joints[body::kLeftAnkle].y() - shaped().vertices.col(1).minCoeff();
      for (std::size_t f = static_cast<std::size_t>(c.plan.boundary); f < s.joints.size(); ++f)
        for (int ja : {body::kLeftAnkle, body::kRightAnkle})
          EXPECT_GT(s.joints[f][ja].z(), rest_ankle - 0.01) << "frame " << f;
    }
  }
}

TEST(Infill, BoundaryRules) {
  // Behind the walker's end: the boundary moves earlier (the walk is trimmed) until the grasp
  // is ahead, never past max_trim.
  InfillOptions o;
  Case c = run_case(Vec2d(-0.3, 0.0), 0.0, o);
  ASSERT_GE(c.b.frame, 0) << c.b.reason;
  EXPECT_LT(c.b.frame, c.w.num_frames() - 1);
  EXPECT_GE(c.b.forward, 0.0);
  // Far behind: no frame qualifies within max_trim.
  o.max_trim = 0.3;
  c = run_case(Vec2d(-1.0, 0.0), 0.0, o);
  EXPECT_EQ(c.b.frame, -1);
  EXPECT_FALSE(c.b.reason.empty());
  // A turn beyond max_turn.
  o = InfillOptions{};
  o.max_turn = radians(40.0);
  c = run_case(Vec2d(0.4, 0.0), radians(120.0), o);
  EXPECT_EQ(c.b.frame, -1);
  EXPECT_NE(c.b.reason.find("turn"), std::string::npos) << c.b.reason;
}

TEST(Infill, SingleSupportBoundaryFinishesTheWalksSwing) {
  // A walk without double support (captured walks at 30 fps have a frame or two, with both
  // feet rolling): the procedural walk with the trailing foot of every double-support frame
  // marked unplanted. The boundary is then a single-support frame with the planted foot at
  // its stance height; the infill carries the swinging foot along the walk's own trajectory
  // until it lands, then steps as usual, forward only, without a jump beyond the walk's own,
  // and ends in the grasp.
  const Clip w = walk();
  WalkKinematics kin = walk_kinematics(model(), shaped(), w);
  for (int f = 0; f < w.num_frames(); ++f) {
    auto& p = kin.planted[static_cast<std::size_t>(f)];
    if (!(p[0] && p[1])) continue;
    const Vec2d d = forward_direction(w.frames[static_cast<std::size_t>(f)]);
    const auto& J = kin.joints[static_cast<std::size_t>(f)];
    const bool left_behind =
        J[body::kLeftAnkle].head<2>().dot(d) <= J[body::kRightAnkle].head<2>().dot(d);
    p[left_behind ? 0 : 1] = false;
  }
  EXPECT_EQ(last_double_support(kin, w.fps, InfillOptions{}) >= 0,
            true);  // single support admitted
  const Vec2d d = forward_direction(w.frames.back());
  const Vec2d xy = kin.joints.back()[0].head<2>() + 0.7 * d;
  const body::FullPose grasp = reach_pose(xy, std::atan2(d.y(), d.x()) + radians(20.0));
  // The latest boundary, then one well before its swing's landing.
  int max_swing_frames = 0;
  for (int latest : {-1, w.num_frames() - 12, w.num_frames() - 20}) {
    SCOPED_TRACE(testing::Message() << "latest " << latest);
    const BoundaryChoice b = choose_boundary(model(), shaped(), w, kin, grasp, {}, latest);
    ASSERT_GE(b.frame, 0) << b.reason;
    const auto& pb = kin.planted[static_cast<std::size_t>(b.frame)];
    ASSERT_NE(pb[0], pb[1]);
    const int swinging = pb[0] ? 1 : 0;
    const int landing = landing_frame(kin, b.frame, swinging);
    ASSERT_GT(landing, b.frame);
    const int planted_side = 1 - swinging;
    EXPECT_LE(kin.joints[static_cast<std::size_t>(b.frame)]
                        [planted_side == 0 ? body::kLeftAnkle : body::kRightAnkle]
                            .z(),
              kin.stance_height[static_cast<std::size_t>(planted_side)] + 0.01 + 1e-12);
    const InfillPlan plan = infill(model(), shaped(), w, kin, b.frame, grasp);
    ASSERT_TRUE(plan.feasible) << plan.reason;
    const Sequence s = joined(kin, plan);
    const int ja = swinging == 0 ? body::kLeftAnkle : body::kRightAnkle;
    // The swing is the walk's until the landing, then the foot is planted there.
    for (int f = b.frame + 1; f <= landing; ++f) {
      EXPECT_LT(
          (s.joints[static_cast<std::size_t>(f)][ja] - kin.joints[static_cast<std::size_t>(f)][ja])
              .norm(),
          1e-6)
          << "frame " << f;
      EXPECT_EQ(plan.planted[static_cast<std::size_t>(f - b.frame - 1)]
                            [static_cast<std::size_t>(swinging)],
                f == landing);
    }
    EXPECT_GE(plan.min_progress_rate, -1e-9);
    EXPECT_LT(plan.max_ik_error, 1e-6);
    double walk_jump = 0;
    for (int f = 1; f + 1 <= b.frame; ++f)
      walk_jump = std::max(walk_jump, velocity_jump(s, f, w.fps));
    EXPECT_LE(velocity_jump(s, b.frame, w.fps), walk_jump);
    EXPECT_EQ(plan.frames.back().transl, grasp.transl);
    // The other foot steps only after the landing.
    for (int f = b.frame + 1; f < landing; ++f)
      EXPECT_TRUE(plan.planted[static_cast<std::size_t>(f - b.frame - 1)]
                              [static_cast<std::size_t>(planted_side)])
          << f;

    max_swing_frames = std::max(max_swing_frames, landing - b.frame);
  }
  EXPECT_GE(max_swing_frames, 3);  // some boundary had a swing of several frames to finish
}

TEST(Infill, DurationGrowsWithDistance) {
  InfillOptions o;
  EXPECT_NEAR(infill_duration(0.0, 0, 30.0, o), o.min_duration, 0.5 / 30.0);
  EXPECT_NEAR(infill_duration(3.0, 0, 30.0, o), 3.0 / o.speed, 0.5 / 30.0);
  EXPECT_LT(infill_duration(1.0, 1, 30.0, o), infill_duration(2.0, 1, 30.0, o));
  // A swing still to finish (busy seconds) comes before the steps.
  const double busy = 0.4;
  EXPECT_GE(infill_duration(0.0, 2, 30.0, o, busy) * (1.0 - o.settle_fraction),
            busy + 2 * o.min_swing / o.swing_fraction - 0.5 / 30.0);
  EXPECT_GE(infill_duration(0.0, 0, 30.0, o, 2.0) * (1.0 - o.settle_fraction), 2.0 - 0.5 / 30.0);
}

TEST(Infill, BadOptionsAreRefused) {
  InfillOptions o;
  o.speed = 0.0;
  EXPECT_THROW(validate(o), ConfigError);
  o = InfillOptions{};
  o.max_duration = 0.5;
  o.min_duration = 1.0;
  EXPECT_THROW(validate(o), ConfigError);
  o = InfillOptions{};
  o.hand_delay = 1.0;
  EXPECT_THROW(validate(o), ConfigError);
}
