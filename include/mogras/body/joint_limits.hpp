#pragma once
// Anatomical joint limits as box bounds on each joint's axis-angle components in its parent
// frame (SMPL-X convention: +X to the body's left, +Y up, +Z forward at rest). Ranges of
// motion from the AAOS (Greene & Heckman 1994, "The Clinical Measurement of Joint Motion");
// spine and neck totals are split evenly over spine1-3 and neck/head. Box bounds on axis-angle
// components are exact for single-axis motions and an approximation for combined ones. The
// table, the sign of every anatomical motion and the sources are in docs/body.md. The pelvis
// (global orientation) is unbounded. Right-side limits are the mirror image of the left:
// same X range, Y and Z ranges negated.
#include <array>

#include "mogras/body/lbs.hpp"
#include "mogras/body/skeleton.hpp"

namespace mogras::body {

struct JointLimit {
  Vec3d lower, upper;  ///< radians, per axis-angle component
};

const std::array<JointLimit, kNumJoints>& smplx_joint_limits();

/// True if every rotation component is within its bounds (widened by tolerance radians).
bool within_limits(const FullPose& pose, double tolerance = 0.0);
/// Per-component clamp into the bounds.
Vec3d clamp_to_limits(int joint, const Vec3d& theta);
FullPose clamp_to_limits(const FullPose& pose);

}  // namespace mogras::body
