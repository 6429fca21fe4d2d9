#include "mogras/body/skeleton.hpp"

#include <string>

#include "mogras/core/error.hpp"

namespace mogras::body {

namespace {

constexpr std::array<std::string_view, kNumJoints> kNames{"pelvis",
                                                          "left_hip",
                                                          "right_hip",
                                                          "spine1",
                                                          "left_knee",
                                                          "right_knee",
                                                          "spine2",
                                                          "left_ankle",
                                                          "right_ankle",
                                                          "spine3",
                                                          "left_foot",
                                                          "right_foot",
                                                          "neck",
                                                          "left_collar",
                                                          "right_collar",
                                                          "head",
                                                          "left_shoulder",
                                                          "right_shoulder",
                                                          "left_elbow",
                                                          "right_elbow",
                                                          "left_wrist",
                                                          "right_wrist",
                                                          "jaw",
                                                          "left_eye_smplhf",
                                                          "right_eye_smplhf",
                                                          "left_index1",
                                                          "left_index2",
                                                          "left_index3",
                                                          "left_middle1",
                                                          "left_middle2",
                                                          "left_middle3",
                                                          "left_pinky1",
                                                          "left_pinky2",
                                                          "left_pinky3",
                                                          "left_ring1",
                                                          "left_ring2",
                                                          "left_ring3",
                                                          "left_thumb1",
                                                          "left_thumb2",
                                                          "left_thumb3",
                                                          "right_index1",
                                                          "right_index2",
                                                          "right_index3",
                                                          "right_middle1",
                                                          "right_middle2",
                                                          "right_middle3",
                                                          "right_pinky1",
                                                          "right_pinky2",
                                                          "right_pinky3",
                                                          "right_ring1",
                                                          "right_ring2",
                                                          "right_ring3",
                                                          "right_thumb1",
                                                          "right_thumb2",
                                                          "right_thumb3"};

// SMPL-X kintree_table row 0.
constexpr std::array<int, kNumJoints> kParents = [] {
  std::array<int, kNumJoints> p{-1, 0, 0,  0,  1,  2,  3,  4,  5,  6,  7,  8, 9,
                                9,  9, 12, 13, 14, 16, 17, 18, 19, 15, 15, 15};
  for (int hand = 0; hand < 2; ++hand) {
    const int first = hand == 0 ? kLeftHandFirst : kRightHandFirst;
    const int wrist = hand == 0 ? kLeftWrist : kRightWrist;
    for (int f = 0; f < 5; ++f)
      for (int k = 0; k < 3; ++k) {
        const int j = first + 3 * f + k;
        p[static_cast<std::size_t>(j)] = k == 0 ? wrist : j - 1;
      }
  }
  return p;
}();

}  // namespace

const std::array<std::string_view, kNumJoints>& joint_names() {
  return kNames;
}

std::string_view joint_name(int joint) {
  MOGRAS_CHECK(joint >= 0 && joint < kNumJoints, "joint index " << joint << " out of range");
  return kNames[static_cast<std::size_t>(joint)];
}

std::optional<int> find_joint(std::string_view name) {
  for (int j = 0; j < kNumJoints; ++j)
    if (kNames[static_cast<std::size_t>(j)] == name) return j;
  return std::nullopt;
}

int joint_index(std::string_view name) {
  const auto j = find_joint(name);
  MOGRAS_CHECK(j.has_value(), "unknown SMPL-X joint name '" << std::string(name) << "'");
  return *j;
}

const std::array<int, kNumJoints>& joint_parents() {
  return kParents;
}

int finger_joint(Side side, Finger f, int k) {
  MOGRAS_CHECK(k >= 0 && k < 3, "finger segment " << k << " out of range 0..2");
  return (side == Side::left ? kLeftHandFirst : kRightHandFirst) + 3 * static_cast<int>(f) + k;
}

int mirror_joint(int joint) {
  const std::string_view n = joint_name(joint);
  std::string m;
  if (n.starts_with("left_"))
    m = "right_" + std::string(n.substr(5));
  else if (n.starts_with("right_"))
    m = "left_" + std::string(n.substr(6));
  else
    return joint;
  return joint_index(m);
}

bool is_ancestor_or_self(int ancestor, int joint) {
  for (int j = joint; j >= 0; j = kParents[static_cast<std::size_t>(j)])
    if (j == ancestor) return true;
  return false;
}

}  // namespace mogras::body
