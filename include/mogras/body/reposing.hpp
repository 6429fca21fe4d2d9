#pragma once
// Rigid re-posing (docs/body.md, "Rigid re-posing"): global_orient rotates the body about the rest
// pelvis joint j0, not about the origin, so moving a posed body by a rigid motion x -> R x + t
// changes
//   transl'        = R (transl + j0) - j0 + t
//   global_orient' = axis_angle(R * Rodrigues(global_orient))
// and leaves every other parameter unchanged. j0 is the shaped rest pelvis (it depends on
// the betas, not on the pose).
#include <span>

#include "mogras/body/lbs.hpp"

namespace mogras::body {

/// The rest pelvis position J_0 = J_regressor[0, :] * v_shaped for these betas.
Vec3d rest_pelvis(const BodyModel& model, std::span<const double> betas,
                  std::span<const double> expression = {});

/// Applies x -> R x + t to (transl, global_orient) in place. R must be a rotation.
void move_rigidly(const Vec3d& rest_pelvis, const Mat3d& R, const Vec3d& t, Vec3d& transl,
                  Vec3d& global_orient);

/// The moved pose (betas, expression and joint rotations copied).
BodyPose moved_rigidly(const BodyModel& model, const BodyPose& pose, const Mat3d& R,
                       const Vec3d& t);
FullPose moved_rigidly(const Vec3d& rest_pelvis, const FullPose& pose, const Mat3d& R,
                       const Vec3d& t);

}  // namespace mogras::body
