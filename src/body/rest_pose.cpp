#include "mogras/body/rest_pose.hpp"

#include <cmath>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"

namespace mogras::body {

namespace {

namespace a = anthropometry;

// Joint centres the table does not give, as fractions of stature above the floor (trunk
// heights are stretched with the trunk when limb_ratio changes the leg length).
constexpr double kPelvisHeight = 0.570;  // 0.04 H above the hip joint centres
constexpr double kSpine1Height = 0.620;
constexpr double kSpine2Height = 0.690;
constexpr double kSpine3Height = 0.730;
constexpr double kCollarHeight = 0.795;
constexpr double kGlenohumeralHeight = 0.800;  // ~0.02 H below the acromion
constexpr double kNeckHeight = 0.845;          // between acromion and chin
constexpr double kHeadHeight = 0.890;          // skull base, between chin and eyes
constexpr double kJawHeight = 0.875;
constexpr double kJawForward = 0.020;
constexpr double kEyeForward = 0.045;
constexpr double kEyeHalfSpacing = 0.019;  // interpupillary distance 0.038 H
constexpr double kHipHalfSpacing = 0.045;  // ~0.47 of half the bitrochanteric width
constexpr double kCollarHalfSpacing = 0.045;
constexpr double kGlenohumeralHalfSpacing = 0.105;  // inside the acromion (0.1295 H)
constexpr double kFootJointHeight = 0.012;          // metatarsophalangeal joints
constexpr double kFootJointForward = 0.075;
constexpr double kHeelBack = 0.040;  // heel and toe tip: foot length 0.152 H
constexpr double kToeForward = a::kFootLength - kHeelBack;

// Hand layout in units of hand length (wrist to middle fingertip), palm down: x along the
// arm, y up, z forward (thumb side). Phalanx lengths in mm for a 189 mm hand (Buryanov &
// Kotiuk 2010): proximal, middle, distal; thumb: metacarpal, proximal, distal.
constexpr double kRefHand = 189.0;
constexpr double kPhalanges[5][3] = {
    {39.8, 22.4, 15.8},  // index
    {44.6, 26.3, 17.4},  // middle
    {32.7, 18.1, 15.6},  // pinky
    {41.4, 25.7, 17.3},  // ring
    {46.2, 30.9, 22.8},  // thumb
};
constexpr double kMiddleMcp = 1.0 - (44.6 + 26.3 + 17.4) / kRefHand;  // tip at 1.0
// MCP joint (finger1) offsets from the wrist (x, z) for index, middle, pinky, ring.
constexpr double kMcp[4][2] = {
    {kMiddleMcp - 0.010, 0.115},
    {kMiddleMcp, 0.015},
    {kMiddleMcp - 0.060, -0.175},
    {kMiddleMcp - 0.020, -0.085},
};
constexpr double kThumbCmc[3] = {0.120, -0.030, 0.100};  // x, y, z
constexpr double kThumbAngle = radians(40.0);            // from the arm axis towards +z

void check_range(double v, double lo, double hi, const char* name) {
  MOGRAS_CHECK(std::isfinite(v) && v >= lo && v <= hi,
               "body shape: " << name << " = " << v << " is outside [" << lo << ", " << hi << "]");
}

}  // namespace

void validate(const RestShape& s) {
  check_range(s.stature, 1.2, 2.3, "stature");
  check_range(s.girth, 0.6, 2.0, "girth");
  check_range(s.limb_ratio, 0.85, 1.15, "limb_ratio");
  check_range(s.arm_span_ratio, 0.9, 1.1, "arm_span_ratio");
}

RestShape shape_from_betas(std::span<const double> betas) {
  for (std::size_t i = kNumRestShapeBetas; i < betas.size(); ++i)
    MOGRAS_CHECK(betas[i] == 0.0, "the built-in body has " << kNumRestShapeBetas
                                                           << " shape betas; beta " << i << " = "
                                                           << betas[i]);
  const auto b = [&](std::size_t i) { return i < betas.size() ? betas[i] : 0.0; };
  RestShape s;
  s.stature = 1.70 + 0.075 * b(0);
  s.girth = 1.0 + 0.12 * b(1);
  s.limb_ratio = 1.0 + 0.03 * b(2);
  s.arm_span_ratio = 1.0 + 0.02 * b(3);
  return s;
}

std::array<double, kNumRestShapeBetas> betas_from_shape(const RestShape& s) {
  return {(s.stature - 1.70) / 0.075, (s.girth - 1.0) / 0.12, (s.limb_ratio - 1.0) / 0.03,
          (s.arm_span_ratio - 1.0) / 0.02};
}

RestPose rest_pose(const RestShape& shape, const RestPoseOptions& options) {
  validate(shape);
  const double H = shape.stature;
  RestPose r;
  auto& J = r.joints;

  // Legs: ankle height fixed, ankle-to-hip length scaled by limb_ratio.
  const double ankle_y = a::kAnkleHeight * H;
  const double knee_y = ankle_y + (a::kKneeHeight - a::kAnkleHeight) * H * shape.limb_ratio;
  const double hip_y = ankle_y + (a::kHipHeight - a::kAnkleHeight) * H * shape.limb_ratio;
  // Trunk, neck and head fill the rest of the stature.
  const double trunk = (H - hip_y) / ((1.0 - a::kHipHeight) * H);
  const auto up = [&](double f) { return hip_y + (f - a::kHipHeight) * H * trunk; };

  J[kPelvis] = {0, up(kPelvisHeight), 0};
  J[kSpine1] = {0, up(kSpine1Height), 0};
  J[kSpine2] = {0, up(kSpine2Height), 0};
  J[kSpine3] = {0, up(kSpine3Height), 0};
  J[kNeck] = {0, up(kNeckHeight), 0};
  J[kHead] = {0, up(kHeadHeight), 0};
  J[kJaw] = {0, up(kJawHeight), kJawForward * H};
  r.head_top = {0, H, 0};

  const double shoulder_x = kGlenohumeralHalfSpacing * H;
  const double chain = 0.5 * shape.arm_span_ratio * H - shoulder_x;
  const double arm_scale = chain / ((a::kUpperArm + a::kForearm + a::kHand) * H);
  const double upper_arm = a::kUpperArm * H * arm_scale;
  const double forearm = a::kForearm * H * arm_scale;
  const double hand = a::kHand * H * arm_scale;
  const double arm_y = up(kGlenohumeralHeight);

  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;  // left at +X
    const bool left = side == 0;
    const auto pick = [&](int l, int rgt) { return left ? l : rgt; };
    J[pick(kLeftHip, kRightHip)] = {sx * kHipHalfSpacing * H, hip_y, 0};
    J[pick(kLeftKnee, kRightKnee)] = {sx * kHipHalfSpacing * H, knee_y, 0};
    J[pick(kLeftAnkle, kRightAnkle)] = {sx * kHipHalfSpacing * H, ankle_y, 0};
    J[pick(kLeftFoot, kRightFoot)] = {sx * kHipHalfSpacing * H, kFootJointHeight * H,
                                      kFootJointForward * H};
    r.heels[side] = {sx * kHipHalfSpacing * H, 0, -kHeelBack * H};
    r.toe_tips[side] = {sx * kHipHalfSpacing * H, 0, kToeForward * H};
    J[pick(kLeftEye, kRightEye)] = {sx * kEyeHalfSpacing * H, up(a::kEyeHeight), kEyeForward * H};
    J[pick(kLeftCollar, kRightCollar)] = {sx * kCollarHalfSpacing * H, up(kCollarHeight), 0};
    J[pick(kLeftShoulder, kRightShoulder)] = {sx * shoulder_x, arm_y, 0};
    J[pick(kLeftElbow, kRightElbow)] = {sx * (shoulder_x + upper_arm), arm_y, 0};
    const Vec3d wrist(sx * (shoulder_x + upper_arm + forearm), arm_y, 0);
    J[pick(kLeftWrist, kRightWrist)] = wrist;

    const Side s = left ? Side::left : Side::right;
    const auto in_hand = [&](double x, double y, double z) {
      return Vec3d(wrist + hand * Vec3d(sx * x, y, z));
    };
    for (int f = 0; f < 4; ++f) {
      double x = kMcp[f][0];
      const double z = kMcp[f][1];
      for (int k = 0; k < 3; ++k) {
        J[finger_joint(s, static_cast<Finger>(f), k)] = in_hand(x, 0, z);
        x += kPhalanges[f][k] / kRefHand;
      }
      r.fingertips[side][f] = in_hand(x, 0, z);
    }
    const Vec3d dir(std::cos(kThumbAngle), 0, std::sin(kThumbAngle));
    Vec3d t(kThumbCmc[0], kThumbCmc[1], kThumbCmc[2]);
    for (int k = 0; k < 3; ++k) {
      J[finger_joint(s, Finger::thumb, k)] = in_hand(t.x(), t.y(), t.z());
      t += dir * (kPhalanges[4][k] / kRefHand);
    }
    r.fingertips[side][4] = in_hand(t.x(), t.y(), t.z());
  }

  // Move the pelvis to where it was asked for.
  const Vec3d shift = options.pelvis - J[kPelvis];
  for (auto& p : J) p += shift;
  for (auto& side : r.fingertips)
    for (auto& p : side) p += shift;
  for (int s = 0; s < 2; ++s) {
    r.heels[s] += shift;
    r.toe_tips[s] += shift;
  }
  r.head_top += shift;
  r.floor_y = shift.y();
  return r;
}

}  // namespace mogras::body
