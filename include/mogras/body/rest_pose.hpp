#pragma once
// Rest (T-pose) joint positions of an adult built from anthropometric segment lengths as
// fractions of stature H (Drillis & Contini 1966, as tabulated in Winter, Biomechanics and
// Motor Control of Human Movement, fig. 4.1; finger phalanges after Buryanov & Kotiuk 2010),
// in SMPL-X's canonical frame: +Y up, facing +Z, the body's left side at +X, arms along +-X
// with the palms down, legs straight down. Joint frames are the world axes at rest. The
// choices the table does not fix (joint centres inside the trunk, the hand layout, how the
// arm span is met) are documented in docs/body.md.
#include <array>
#include <span>
#include <vector>

#include "mogras/body/skeleton.hpp"
#include "mogras/core/types.hpp"

namespace mogras::body {

/// Shape of the built-in body.
struct RestShape {
  double stature = 1.70;        ///< m, floor to the top of the head (range 1.2 .. 2.3)
  double girth = 1.0;           ///< circumference scale of the skin (0.6 .. 2.0); joints ignore it
  double limb_ratio = 1.0;      ///< leg length (ankle to hip) / the table's (0.85 .. 1.15)
  double arm_span_ratio = 1.0;  ///< fingertip-to-fingertip span in T-pose / stature (0.9 .. 1.1)
};

/// Throws mogras::Error naming the first parameter outside its range.
void validate(const RestShape& shape);

/// The built-in body's betas: stature = 1.70 + 0.075 b0, girth = 1 + 0.12 b1,
/// limb_ratio = 1 + 0.03 b2, arm_span_ratio = 1 + 0.02 b3 (roughly one adult standard
/// deviation per unit). Missing betas are 0; betas beyond the fourth must be 0 (checked).
inline constexpr int kNumRestShapeBetas = 4;
RestShape shape_from_betas(std::span<const double> betas);
std::array<double, kNumRestShapeBetas> betas_from_shape(const RestShape& shape);

struct RestPoseOptions {
  Vec3d pelvis = Vec3d::Zero();  ///< where the rest pelvis joint is placed
};

struct RestPose {
  std::array<Vec3d, kNumJoints> joints;
  std::array<std::array<Vec3d, 5>, 2> fingertips;  ///< [Side][Finger], pulp of the distal tip
  std::array<Vec3d, 2> heels, toe_tips;            ///< [Side], on the floor
  Vec3d head_top;                                  ///< vertex of the head
  double floor_y = 0.0;                            ///< height of the soles
};

RestPose rest_pose(const RestShape& shape, const RestPoseOptions& options = {});

/// The anthropometric fractions of stature used (Drillis & Contini 1966).
namespace anthropometry {
inline constexpr double kHipHeight = 0.530;  ///< greater trochanter
inline constexpr double kKneeHeight = 0.285;
inline constexpr double kAnkleHeight = 0.039;
inline constexpr double kShoulderHeight = 0.818;  ///< acromion
inline constexpr double kChinHeight = 0.870;
inline constexpr double kEyeHeight = 0.936;
inline constexpr double kUpperArm = 0.186;
inline constexpr double kForearm = 0.146;
inline constexpr double kHand = 0.108;
inline constexpr double kFootLength = 0.152;
inline constexpr double kHipWidth = 0.191;
inline constexpr double kShoulderWidth = 0.259;
}  // namespace anthropometry

}  // namespace mogras::body
