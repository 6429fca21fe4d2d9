#pragma once
// Axis-angle rotations as SMPL-X uses them: a vector theta whose direction is the rotation
// axis and whose length is the angle (radians, right-hand rule). Every function is exact
// (series expansions below 1e-4 rad), with no epsilon added to the angle.
#include "mogras/core/types.hpp"

namespace mogras::body {

/// [v]x: the matrix with skew(v) * w = v x w.
Mat3d skew(const Vec3d& v);

/// Rodrigues' formula: R = exp([theta]x).
Mat3d rodrigues(const Vec3d& theta);

/// The left Jacobian of SO(3): d/dt exp([theta + t e_i]x) = [J_l(theta) e_i]x exp([theta]x).
/// Column i is the angular velocity (in the frame R acts in) produced by d theta_i.
Mat3d left_jacobian(const Vec3d& theta);

/// Exact derivative of Rodrigues' formula: dR/dtheta_i for i = 0, 1, 2.
std::array<Mat3d, 3> rodrigues_derivative(const Vec3d& theta);

/// Logarithm: the axis-angle vector of a rotation matrix, angle in [0, pi]. Robust at 0 and
/// near pi (the axis is then read from the symmetric part). R must be a rotation (checked
/// to 1e-6; throws mogras::Error otherwise).
Vec3d axis_angle(const Mat3d& R);

/// Axis-angle of the composition exp([a]) * exp([b]).
Vec3d compose(const Vec3d& a, const Vec3d& b);

}  // namespace mogras::body
