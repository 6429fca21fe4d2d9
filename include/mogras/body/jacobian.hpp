#pragma once
// Analytic Jacobians of posed joints and selected posed vertices with respect to the pose
// parameters x = [transl (3), theta_0 (3) = global_orient, theta_1, ..., theta_{J-1}]
// (the layout of to_vector(FullPose)). The derivative is the exact derivative of the
// axis-angle parameterisation (no local re-parameterisation): d exp([theta]x) / d theta_i =
// [J_l(theta) e_i]x exp([theta]x) with J_l the left Jacobian of SO(3), so a change of
// theta_k,i rotates the subtree of joint k about the posed joint p_k with world angular
// velocity W_parent(k) J_l(theta_k) e_i. Vertex Jacobians include the pose blend shapes
// (posedirs) when the model has them. Derivatives with respect to transl are the identity
// for every point and are not stored.
// See docs/body.md, "Jacobians".
#include <cstdint>
#include <span>
#include <vector>

#include "mogras/body/lbs.hpp"

namespace mogras::body {

/// Column of d/d theta_{joint, axis} in the parameter vector.
inline int rotation_param(int joint, int axis) {
  return 3 + 3 * joint + axis;
}

/// Sparse block Jacobian of N points: for point i, blocks offsets[i] .. offsets[i + 1] hold
/// d point_i / d theta_joint (3 x 3, column a = d / d theta_{joint, a}) for the joints it
/// depends on, in increasing joint order; every other rotation block is zero.
struct PointJacobian {
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint16_t> joints;
  std::vector<Mat3d> blocks;

  std::size_t num_points() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  /// The dense (3 N, 3 + 3 J) matrix, transl columns included.
  Eigen::MatrixXd dense(int num_joints) const;
};

struct PosedPoints {
  RowMatX3d positions;  ///< (N, 3)
  PointJacobian jacobian;
};

/// Posed joints and their Jacobian (J points). Joint positions do not depend on posedirs.
void joint_jacobian(const BodyModel& model, const Kinematics& kin, PosedPoints& out);

/// Posed vertices `indices` and their Jacobian. Reuses out's storage.
void vertex_jacobian(const BodyModel& model, const ShapedBody& shaped, const Kinematics& kin,
                     std::span<const std::uint32_t> indices, PosedPoints& out);

/// Reference implementation of vertex_jacobian (any number of joints, plain accumulation
/// along each influence's ancestor chain); vertex_jacobian uses it for models of more than
/// 64 joints.
void vertex_jacobian_reference(const BodyModel& model, const ShapedBody& shaped,
                               const Kinematics& kin, std::span<const std::uint32_t> indices,
                               PosedPoints& out);

/// Convenience: shape, forward kinematics and the Jacobian of an SMPL-X pose.
PosedPoints joints_with_jacobian(const BodyModel& model, const BodyPose& pose);
PosedPoints vertices_with_jacobian(const BodyModel& model, const BodyPose& pose,
                                   std::span<const std::uint32_t> indices);

/// Many poses of one shaped body (OpenMP over poses).
std::vector<PosedPoints> vertex_jacobian_batch(const BodyModel& model, const ShapedBody& shaped,
                                               std::span<const FullPose> poses,
                                               std::span<const std::uint32_t> indices);
/// The same into existing storage.
void vertex_jacobian_batch(const BodyModel& model, const ShapedBody& shaped,
                           std::span<const FullPose> poses, std::span<const std::uint32_t> indices,
                           std::vector<PosedPoints>& out);

}  // namespace mogras::body
