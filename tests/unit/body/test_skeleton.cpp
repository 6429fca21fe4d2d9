#include <gtest/gtest.h>

#include <set>
#include <string>

#include "mogras/body/skeleton.hpp"
#include "mogras/core/error.hpp"

using namespace mogras;
using namespace mogras::body;

TEST(Skeleton, NamesAndIndicesAsSmplx) {
  EXPECT_EQ(joint_name(0), "pelvis");
  EXPECT_EQ(joint_name(21), "right_wrist");
  EXPECT_EQ(joint_name(22), "jaw");
  EXPECT_EQ(joint_name(23), "left_eye_smplhf");
  EXPECT_EQ(joint_name(24), "right_eye_smplhf");
  EXPECT_EQ(joint_name(25), "left_index1");
  EXPECT_EQ(joint_name(28), "left_middle1");
  EXPECT_EQ(joint_name(31), "left_pinky1");
  EXPECT_EQ(joint_name(34), "left_ring1");
  EXPECT_EQ(joint_name(37), "left_thumb1");
  EXPECT_EQ(joint_name(39), "left_thumb3");
  EXPECT_EQ(joint_name(40), "right_index1");
  EXPECT_EQ(joint_name(54), "right_thumb3");
  std::set<std::string_view> unique(joint_names().begin(), joint_names().end());
  EXPECT_EQ(unique.size(), std::size_t(kNumJoints));
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(joint_index(joint_name(j)), j);
  EXPECT_FALSE(find_joint("left_pinkie1").has_value());
  EXPECT_THROW(joint_index("no_such_joint"), Error);
  EXPECT_THROW(joint_name(55), Error);
}

TEST(Skeleton, ParentsAsSmplxKintree) {
  const auto& p = joint_parents();
  const auto parent = [&](std::string_view c) { return joint_name(p[joint_index(c)]); };
  EXPECT_EQ(p[0], -1);
  EXPECT_EQ(parent("left_hip"), "pelvis");
  EXPECT_EQ(parent("right_hip"), "pelvis");
  EXPECT_EQ(parent("spine1"), "pelvis");
  EXPECT_EQ(parent("left_knee"), "left_hip");
  EXPECT_EQ(parent("spine2"), "spine1");
  EXPECT_EQ(parent("left_ankle"), "left_knee");
  EXPECT_EQ(parent("spine3"), "spine2");
  EXPECT_EQ(parent("right_foot"), "right_ankle");
  EXPECT_EQ(parent("neck"), "spine3");
  EXPECT_EQ(parent("left_collar"), "spine3");
  EXPECT_EQ(parent("right_collar"), "spine3");
  EXPECT_EQ(parent("head"), "neck");
  EXPECT_EQ(parent("left_shoulder"), "left_collar");
  EXPECT_EQ(parent("right_elbow"), "right_shoulder");
  EXPECT_EQ(parent("right_wrist"), "right_elbow");
  EXPECT_EQ(parent("jaw"), "head");
  EXPECT_EQ(parent("left_eye_smplhf"), "head");
  EXPECT_EQ(parent("right_eye_smplhf"), "head");
  EXPECT_EQ(parent("left_index1"), "left_wrist");
  EXPECT_EQ(parent("left_index2"), "left_index1");
  EXPECT_EQ(parent("left_thumb3"), "left_thumb2");
  EXPECT_EQ(parent("right_pinky1"), "right_wrist");
  EXPECT_EQ(parent("right_ring3"), "right_ring2");
  // The exact SMPL-X kintree_table row 0 for the 22 body joints.
  const int body[22] = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19};
  for (int j = 0; j < 22; ++j) EXPECT_EQ(p[j], body[j]) << j;
}

TEST(Skeleton, TopologicalOrderAndRanges) {
  const auto& p = joint_parents();
  for (int j = 1; j < kNumJoints; ++j) {
    EXPECT_GE(p[j], 0);
    EXPECT_LT(p[j], j) << joint_name(j);
  }
  EXPECT_EQ(kBodyJoints.size(), kNumBodyJoints);
  EXPECT_EQ(kLeftHandJoints.size(), kNumHandJoints);
  EXPECT_EQ(kRightHandJoints.end, kNumJoints);
  for (int j = kLeftHandJoints.begin; j < kLeftHandJoints.end; ++j) {
    EXPECT_TRUE(is_ancestor_or_self(kLeftWrist, j));
    EXPECT_FALSE(is_ancestor_or_self(kRightWrist, j));
    EXPECT_TRUE(joint_name(j).starts_with("left_"));
  }
  for (int j = kRightHandJoints.begin; j < kRightHandJoints.end; ++j)
    EXPECT_TRUE(is_ancestor_or_self(kRightWrist, j));
  EXPECT_EQ(finger_joint(Side::right, Finger::thumb, 2), joint_index("right_thumb3"));
  EXPECT_EQ(finger_joint(Side::left, Finger::ring, 0), joint_index("left_ring1"));
  for (int j = 0; j < kNumJoints; ++j) {
    const int m = mirror_joint(j);
    EXPECT_EQ(mirror_joint(m), j);
    // Mirroring commutes with the parent relation.
    if (j > 0) {
      EXPECT_EQ(p[m], mirror_joint(p[j])) << joint_name(j);
    }
  }
  EXPECT_EQ(mirror_joint(kLeftEye), kRightEye);
  EXPECT_EQ(mirror_joint(kSpine2), kSpine2);
}
