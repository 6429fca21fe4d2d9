#include "mogras/body/joint_limits.hpp"

#include <cmath>
#include <limits>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"

namespace mogras::body {

namespace {

// Degrees: lower x, y, z, upper x, y, z. Left side and central joints; docs/body.md gives the
// anatomical motion behind each bound.
struct Row {
  int joint;
  double lo[3], hi[3];
};

constexpr double kSpineX0 = -25.0 / 3, kSpineX1 = 80.0 / 3, kSpineZ = 35.0 / 3;

constexpr Row kLeftAndCentre[] = {
    {kLeftHip, {-120, -45, -30}, {30, 45, 45}},
    {kLeftKnee, {-10, -15, -5}, {135, 15, 5}},
    {kLeftAnkle, {-20, -20, -35}, {50, 20, 15}},
    {kLeftFoot, {-70, -5, -5}, {45, 5, 5}},
    {kSpine1, {kSpineX0, -15, -kSpineZ}, {kSpineX1, 15, kSpineZ}},
    {kSpine2, {kSpineX0, -15, -kSpineZ}, {kSpineX1, 15, kSpineZ}},
    {kSpine3, {kSpineX0, -15, -kSpineZ}, {kSpineX1, 15, kSpineZ}},
    {kNeck, {-22.5, -30, -22.5}, {22.5, 30, 22.5}},
    {kHead, {-22.5, -30, -22.5}, {22.5, 30, 22.5}},
    {kLeftCollar, {-10, -25, -10}, {10, 15, 30}},
    {kLeftShoulder, {-90, -135, -100}, {70, 45, 90}},
    {kLeftElbow, {-80, -150, -10}, {80, 10, 10}},
    {kLeftWrist, {-20, -20, -80}, {20, 30, 70}},
    {kJaw, {-5, -10, -10}, {30, 10, 10}},
    {kLeftEye, {-35, -45, -10}, {45, 45, 10}},
};

// Fingers (index, middle, pinky, ring): MCP, PIP, DIP. Thumb: CMC, MCP, IP.
constexpr Row kFinger[3] = {
    {0, {-10, -20, -90}, {10, 20, 45}},
    {1, {-5, -5, -100}, {5, 5, 0}},
    {2, {-5, -5, -90}, {5, 5, 10}},
};
constexpr Row kThumb[3] = {
    {0, {-30, -45, -45}, {45, 45, 30}},
    {1, {-10, -10, -40}, {35, 10, 10}},
    {2, {-15, -10, -65}, {55, 10, 15}},
};

std::array<JointLimit, kNumJoints> build() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::array<JointLimit, kNumJoints> t;
  for (auto& l : t) l = {Vec3d::Constant(std::nan("")), Vec3d::Constant(std::nan(""))};
  t[kPelvis] = {Vec3d::Constant(-inf), Vec3d::Constant(inf)};
  const auto set = [&](int j, const double* lo, const double* hi) {
    t[std::size_t(j)] = {Vec3d(radians(lo[0]), radians(lo[1]), radians(lo[2])),
                         Vec3d(radians(hi[0]), radians(hi[1]), radians(hi[2]))};
  };
  for (const Row& r : kLeftAndCentre) set(r.joint, r.lo, r.hi);
  for (int f = 0; f < 5; ++f)
    for (int k = 0; k < 3; ++k) {
      const Row& r = f == static_cast<int>(Finger::thumb) ? kThumb[k] : kFinger[k];
      set(finger_joint(Side::left, static_cast<Finger>(f), k), r.lo, r.hi);
    }
  // Mirror: x -> -x maps an axis-angle (a, b, c) to (a, -b, -c).
  for (int j = 0; j < kNumJoints; ++j) {
    const int m = mirror_joint(j);
    if (m == j || !joint_name(j).starts_with("right_")) continue;
    const JointLimit& l = t[std::size_t(m)];
    t[std::size_t(j)] = {Vec3d(l.lower.x(), -l.upper.y(), -l.upper.z()),
                         Vec3d(l.upper.x(), -l.lower.y(), -l.lower.z())};
  }
  for (int j = 0; j < kNumJoints; ++j)
    MOGRAS_CHECK(!t[std::size_t(j)].lower.hasNaN() && !t[std::size_t(j)].upper.hasNaN(),
                 "joint limit table misses " << joint_name(j));
  return t;
}

}  // namespace

const std::array<JointLimit, kNumJoints>& smplx_joint_limits() {
  static const std::array<JointLimit, kNumJoints> table = build();
  return table;
}

bool within_limits(const FullPose& pose, double tolerance) {
  MOGRAS_CHECK(pose.rotations.size() == kNumJoints,
               "joint limits are for SMPL-X poses (55 rotations), got " << pose.rotations.size());
  const auto& t = smplx_joint_limits();
  for (std::size_t j = 0; j < kNumJoints; ++j) {
    const Vec3d& r = pose.rotations[j];
    if ((r.array() < t[j].lower.array() - tolerance).any() ||
        (r.array() > t[j].upper.array() + tolerance).any())
      return false;
  }
  return true;
}

Vec3d clamp_to_limits(int joint, const Vec3d& theta) {
  MOGRAS_CHECK(joint >= 0 && joint < kNumJoints, "joint index " << joint << " out of range");
  const JointLimit& l = smplx_joint_limits()[std::size_t(joint)];
  return theta.cwiseMax(l.lower).cwiseMin(l.upper);
}

FullPose clamp_to_limits(const FullPose& pose) {
  MOGRAS_CHECK(pose.rotations.size() == kNumJoints,
               "joint limits are for SMPL-X poses (55 rotations), got " << pose.rotations.size());
  FullPose out = pose;
  for (int j = 0; j < kNumJoints; ++j)
    out.rotations[std::size_t(j)] = clamp_to_limits(j, pose.rotations[std::size_t(j)]);
  return out;
}

}  // namespace mogras::body
