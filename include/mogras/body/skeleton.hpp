#pragma once
// The SMPL-X kinematic tree: 55 joints with SMPL-X's names, order and parents (the order of
// the full pose vector: global_orient, 21 body joints, jaw, left eye, right eye, 15 left-hand
// joints, 15 right-hand joints). Parents are those of SMPL-X's kintree_table; every parent
// index is smaller than its child's, so a forward pass in index order is a valid traversal.
// See docs/body.md, "Skeleton".
#include <array>
#include <optional>
#include <string_view>

namespace mogras::body {

inline constexpr int kNumJoints = 55;
inline constexpr int kNumBodyJoints = 21;  ///< body_pose joints (1..21), excluding the pelvis
inline constexpr int kNumHandJoints = 15;  ///< per hand

/// Joint indices that other code names directly.
enum Joint : int {
  kPelvis = 0,
  kLeftHip = 1,
  kRightHip = 2,
  kSpine1 = 3,
  kLeftKnee = 4,
  kRightKnee = 5,
  kSpine2 = 6,
  kLeftAnkle = 7,
  kRightAnkle = 8,
  kSpine3 = 9,
  kLeftFoot = 10,
  kRightFoot = 11,
  kNeck = 12,
  kLeftCollar = 13,
  kRightCollar = 14,
  kHead = 15,
  kLeftShoulder = 16,
  kRightShoulder = 17,
  kLeftElbow = 18,
  kRightElbow = 19,
  kLeftWrist = 20,
  kRightWrist = 21,
  kJaw = 22,
  kLeftEye = 23,
  kRightEye = 24,
  kLeftHandFirst = 25,   ///< left_index1
  kRightHandFirst = 40,  ///< right_index1
};

/// Half-open index range [begin, end).
struct JointRange {
  int begin = 0, end = 0;
  int size() const { return end - begin; }
  bool contains(int j) const { return j >= begin && j < end; }
};

inline constexpr JointRange kBodyJoints{1, 22};       ///< body_pose (21 joints)
inline constexpr JointRange kLeftHandJoints{25, 40};  ///< left_hand_pose (15 joints)
inline constexpr JointRange kRightHandJoints{40, 55};

/// Fingers in SMPL-X's hand order; finger f's joints k = 0, 1, 2 (MCP, PIP, DIP; for the
/// thumb CMC, MCP, IP) are at hand_first + 3 f + k.
enum class Finger : int { index = 0, middle = 1, pinky = 2, ring = 3, thumb = 4 };
enum class Side : int { left = 0, right = 1 };

/// Joint names as in SMPL-X (e.g. "left_eye_smplhf", "right_thumb3").
const std::array<std::string_view, kNumJoints>& joint_names();
std::string_view joint_name(int joint);
/// Index of a joint name, or nullopt.
std::optional<int> find_joint(std::string_view name);
/// Index of a joint name; throws mogras::Error naming the unknown name.
int joint_index(std::string_view name);

/// parent[j] (kintree_table row 0); -1 for the pelvis.
const std::array<int, kNumJoints>& joint_parents();

/// The joint of finger f, segment k (0..2) of a hand.
int finger_joint(Side side, Finger f, int k);
/// The wrist of a side.
inline int wrist_joint(Side side) {
  return side == Side::left ? kLeftWrist : kRightWrist;
}
/// The mirror image (left <-> right) of a joint; central joints map to themselves.
int mirror_joint(int joint);
/// True if `ancestor` is `joint` or one of its ancestors.
bool is_ancestor_or_self(int ancestor, int joint);

}  // namespace mogras::body
