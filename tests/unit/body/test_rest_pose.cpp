#include <gtest/gtest.h>

#include <cmath>

#include "mogras/body/rest_pose.hpp"
#include "mogras/core/error.hpp"

using namespace mogras;
using namespace mogras::body;
namespace a = mogras::body::anthropometry;

namespace {
double span(const RestPose& r) {
  return r.fingertips[0][int(Finger::middle)].x() - r.fingertips[1][int(Finger::middle)].x();
}
double dist(const RestPose& r, int i, int j) {
  return (r.joints[std::size_t(i)] - r.joints[std::size_t(j)]).norm();
}
}  // namespace

TEST(RestPose, StatureSpanAndSegmentFractions) {
  for (double H : {1.5, 1.70, 1.95}) {
    RestShape s;
    s.stature = H;
    const RestPose r = rest_pose(s);
    EXPECT_NEAR(r.head_top.y() - r.floor_y, H, 1e-12);
    EXPECT_NEAR(span(r), H, 1e-12);  // arm span = stature by default
    // Drillis & Contini leg segments and heights.
    EXPECT_NEAR(dist(r, kLeftHip, kLeftKnee), (a::kHipHeight - a::kKneeHeight) * H, 1e-12);
    EXPECT_NEAR(dist(r, kLeftKnee, kLeftAnkle), (a::kKneeHeight - a::kAnkleHeight) * H, 1e-12);
    EXPECT_NEAR(r.joints[kLeftHip].y() - r.floor_y, a::kHipHeight * H, 1e-12);
    EXPECT_NEAR(r.joints[kLeftEye].y() - r.floor_y, a::kEyeHeight * H, 1e-12);
    EXPECT_NEAR((r.toe_tips[0] - r.heels[0]).norm(), a::kFootLength * H, 1e-12);
    // Arm segments keep the table's ratios (upper arm : forearm : hand).
    const double ua = dist(r, kLeftShoulder, kLeftElbow), fa = dist(r, kLeftElbow, kLeftWrist);
    const double hand = r.fingertips[0][int(Finger::middle)].x() - r.joints[kLeftWrist].x();
    EXPECT_NEAR(ua / fa, a::kUpperArm / a::kForearm, 1e-12);
    EXPECT_NEAR(hand / fa, a::kHand / a::kForearm, 1e-12);
    EXPECT_GT(ua, 0.15 * H);
    EXPECT_LT(ua, 0.19 * H);
  }
}

TEST(RestPose, CanonicalFrameAndSymmetry) {
  const RestPose r = rest_pose(RestShape{});
  EXPECT_LT(r.joints[kPelvis].norm(), 1e-15);  // pelvis at the origin by default
  // Left side at +X; arms along +-X at one height (T-pose), palms down, thumbs forward.
  EXPECT_GT(r.joints[kLeftHip].x(), 0);
  EXPECT_GT(r.joints[kLeftWrist].x(), r.joints[kLeftElbow].x());
  EXPECT_GT(r.joints[kLeftElbow].x(), r.joints[kLeftShoulder].x());
  EXPECT_DOUBLE_EQ(r.joints[kLeftWrist].y(), r.joints[kLeftShoulder].y());
  EXPECT_GT(r.joints[finger_joint(Side::left, Finger::thumb, 2)].z(), 0.0);
  EXPECT_GT(r.joints[finger_joint(Side::left, Finger::index, 0)].z(),
            r.joints[finger_joint(Side::left, Finger::pinky, 0)].z());
  // Facing +Z: toes, eyes and jaw are in front.
  EXPECT_GT(r.joints[kLeftFoot].z(), r.joints[kLeftAnkle].z());
  EXPECT_GT(r.joints[kLeftEye].z(), r.joints[kHead].z());
  // Every child of the trunk and legs lies on the expected side of its parent.
  EXPECT_LT(r.joints[kLeftKnee].y(), r.joints[kLeftHip].y());
  EXPECT_GT(r.joints[kNeck].y(), r.joints[kSpine3].y());
  EXPECT_GT(r.joints[kHead].y(), r.joints[kNeck].y());
  // Mirror symmetry x -> -x.
  for (int j = 0; j < kNumJoints; ++j) {
    const Vec3d& p = r.joints[std::size_t(j)];
    const Vec3d& q = r.joints[std::size_t(mirror_joint(j))];
    EXPECT_NEAR(p.x(), -q.x(), 1e-15) << joint_name(j);
    EXPECT_NEAR(p.y(), q.y(), 1e-15);
    EXPECT_NEAR(p.z(), q.z(), 1e-15);
  }
  // Finger lengths: middle longest, pinky shortest.
  const auto len = [&](Finger f) {
    return (r.fingertips[0][int(f)] - r.joints[std::size_t(finger_joint(Side::left, f, 0))]).norm();
  };
  EXPECT_GT(len(Finger::middle), len(Finger::ring));
  EXPECT_GT(len(Finger::ring), len(Finger::index));
  EXPECT_GT(len(Finger::index), len(Finger::pinky));
}

TEST(RestPose, ShapeParametersDoWhatTheySay) {
  const RestPose base = rest_pose(RestShape{});
  RestShape longer;
  longer.limb_ratio = 1.1;
  const RestPose l = rest_pose(longer);
  EXPECT_NEAR(l.head_top.y() - l.floor_y, 1.70, 1e-12);  // stature kept
  const double leg0 = base.joints[kLeftHip].y() - base.joints[kLeftAnkle].y();
  const double leg1 = l.joints[kLeftHip].y() - l.joints[kLeftAnkle].y();
  EXPECT_NEAR(leg1 / leg0, 1.1, 1e-12);
  RestShape wide;
  wide.arm_span_ratio = 1.05;
  EXPECT_NEAR(span(rest_pose(wide)), 1.05 * 1.70, 1e-12);
  RestShape heavy;
  heavy.girth = 1.5;  // the skeleton does not depend on girth
  const RestPose h = rest_pose(heavy);
  for (int j = 0; j < kNumJoints; ++j)
    EXPECT_EQ(h.joints[std::size_t(j)], base.joints[std::size_t(j)]);
  RestPoseOptions o;
  o.pelvis = Vec3d(0.1, -0.35, 0.02);
  const RestPose moved = rest_pose(RestShape{}, o);
  EXPECT_LT((moved.joints[kPelvis] - o.pelvis).norm(), 1e-15);
  EXPECT_NEAR(moved.head_top.y() - moved.floor_y, 1.70, 1e-12);

  // Betas round trip; out-of-range shapes and extra betas are refused.
  RestShape s{1.82, 1.2, 0.97, 1.03};
  const auto b = betas_from_shape(s);
  const RestShape back = shape_from_betas(b);
  EXPECT_NEAR(back.stature, s.stature, 1e-12);
  EXPECT_NEAR(back.girth, s.girth, 1e-12);
  EXPECT_NEAR(back.limb_ratio, s.limb_ratio, 1e-12);
  EXPECT_NEAR(back.arm_span_ratio, s.arm_span_ratio, 1e-12);
  EXPECT_EQ(shape_from_betas({}).stature, 1.70);
  const std::vector<double> extra{0, 0, 0, 0, 0.5};
  EXPECT_THROW(shape_from_betas(extra), Error);
  RestShape bad;
  bad.stature = 3.0;
  EXPECT_THROW(rest_pose(bad), Error);
  bad = RestShape{};
  bad.limb_ratio = std::nan("");
  EXPECT_THROW(rest_pose(bad), Error);
}
