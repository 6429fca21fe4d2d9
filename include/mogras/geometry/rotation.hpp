#pragma once
// Rotations and rigid motions, spelled once for the whole code base.
// SO(3): axis-angle vectors theta (direction = axis, length = angle in radians, right-hand
// rule), as SMPL-X uses them: skew, Rodrigues' formula and its exact derivative, the left
// Jacobian, the logarithm (axis_angle), composition; rotations about the coordinate axes;
// the minimal rotation taking a unit normal to +Z.
// SE(3): twists (w, v) with their exponential (applied to a point) and logarithm.
// Every function is exact (series expansions for small angles, no epsilon added to an
// angle). Conventions: docs/body.md (axis-angle), docs/scenes.md (floor twists).
#include <array>

#include "mogras/core/types.hpp"

namespace mogras::geometry {

// ---------------------------------------------------------------------------------------
// SO(3)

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

/// Rotations by `angle` (radians) about +X, +Y, +Z (Eigen's AngleAxis).
Mat3d rot_x(double angle);
Mat3d rot_y(double angle);
Mat3d rot_z(double angle);

/// The minimal rotation taking the unit vector n to +Z (n_z > -1):
/// R = I + [v]x + [v]x^2 / (1 + c), v = n x e_z = (n_y, -n_x, 0), c = n_z.
Mat3d rotation_to_z(const Vec3d& n);
/// The rotation vector (rx, ry, 0) of rotation_to_z(n).
Vec3d rotvec_to_z(const Vec3d& n);

// ---------------------------------------------------------------------------------------
// SE(3)

/// The coefficients of the SE(3) exponential at angle t >= 0: a = sin t / t,
/// b = (1 - cos t) / t^2, c = (t - sin t) / t^3 (Taylor series below t = 0.05).
struct ExpCoefficients {
  double a, b, c;
};
ExpCoefficients se3_coefficients(double t);

/// A twist (w, v) in world coordinates: the rigid motion exp([w]x, v).
struct Twist {
  Vec3d w = Vec3d::Zero(), v = Vec3d::Zero();
};

/// Logarithm of the rigid motion p -> exp([w]x) p + t: the twist (w, V(w)^-1 t).
Twist se3_log(const Vec3d& w, const Vec3d& t);

/// exp of the twist applied to p (no matrices).
Vec3d se3_apply(const Twist& t, const Vec3d& p);

/// exp of the twist as p -> R p + t (R from Eigen's AngleAxis, t = V(w) v).
struct RigidMotion {
  Mat3d R = Mat3d::Identity();
  Vec3d t = Vec3d::Zero();
};
RigidMotion se3_exp(const Twist& t);

}  // namespace mogras::geometry
