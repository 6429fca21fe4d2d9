#pragma once
// The SMPL-X forward model (linear blend skinning) over a body model in SMPL-X's .npz key
// layout. Both the built-in body and real SMPL-X files go through these functions; the model
// equations are stated at forward_kinematics. See docs/body.md, "Forward model".
#include <Eigen/SparseCore>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mogras/body/skeleton.hpp"
#include "mogras/core/types.hpp"

namespace mogras::body {

using RowMatX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using RowMatXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using SparseRowMatd = Eigen::SparseMatrix<double, Eigen::RowMajor>;
using Mat34d = Eigen::Matrix<double, 3, 4>;

/// Per-vertex non-zero skinning weights, built by finalize() from `weights`: CSR, and the
/// same padded to a fixed width (the most influences of any vertex; padding has weight 0 on
/// joint 0) for branch-free skinning when width <= kMaxPaddedInfluences.
struct SkinInfluences {
  static constexpr int kMaxPaddedInfluences = 8;
  std::vector<std::uint32_t> offsets;  ///< V + 1
  std::vector<std::uint16_t> joints;
  std::vector<double> weights;
  int width = 0;                             ///< max influences per vertex
  std::vector<std::uint16_t> padded_joints;  ///< V * width, if width <= kMaxPaddedInfluences
  std::vector<double> padded_weights;
};

/// A body model in the SMPL-X .npz layout. Fill the arrays, then call finalize().
struct BodyModel {
  std::string source = "<in-memory body model>";  ///< named in error messages
  RowMatX3d v_template;                           ///< (V, 3)
  std::vector<Face> faces;                        ///< f (F, 3)
  SparseRowMatd J_regressor;                      ///< (J, V)
  RowMatXd weights;                               ///< (V, J)
  std::vector<int> parents;                       ///< (J), kintree_table row 0; root -1
  RowMatXd shapedirs;        ///< (3V, B): row 3 v + c = the file's shapedirs[v, c, :]; may be empty
  int num_shape_space = -1;  ///< leading shapedirs columns used by betas (rest: expression); -1 all
  RowMatXd posedirs;         ///< (3V, 9 (J - 1)): row 3 v + c = posedirs[v, c, :]; empty = zero
  Eigen::MatrixXd hands_components_l, hands_components_r;  ///< (45, 45) rows = PCA components
  Eigen::VectorXd hands_mean_l, hands_mean_r;              ///< (45)
  SkinInfluences influences;                               ///< derived by finalize()

  int num_vertices() const { return static_cast<int>(v_template.rows()); }
  int num_joints() const { return static_cast<int>(parents.size()); }
  int num_betas() const;       ///< shape coefficients available
  int num_expression() const;  ///< expression coefficients available
};

/// Checks every array's shape against V and J, parents (root first, parent < child),
/// finite values, faces in range, weights summing to 1 (1e-4) and >= -1e-6; builds the
/// sparse influences. Throws mogras::InputError(model.source, array, expectation).
void finalize(BodyModel& model);

/// SMPL-X pose parameters (axis-angle, radians). Hands are full axis-angle; use
/// hand_pose_from_pca() for PCA coefficients.
struct BodyPose {
  Vec3d transl = Vec3d::Zero();
  Vec3d global_orient = Vec3d::Zero();
  std::array<Vec3d, kNumBodyJoints> body;
  Vec3d jaw = Vec3d::Zero(), leye = Vec3d::Zero(), reye = Vec3d::Zero();
  std::array<Vec3d, kNumHandJoints> left_hand, right_hand;
  std::vector<double> betas, expression;
  BodyPose() {
    body.fill(Vec3d::Zero());
    left_hand.fill(Vec3d::Zero());
    right_hand.fill(Vec3d::Zero());
  }
};

/// Model-independent pose: one axis-angle per joint (rotations[0] = global orientation).
struct FullPose {
  Vec3d transl = Vec3d::Zero();
  std::vector<Vec3d> rotations;
};

/// The 55 rotations of an SMPL-X pose in joint order.
FullPose full_pose(const BodyPose& pose);
/// Back: rotations must have 55 entries; betas/expression are left empty.
BodyPose body_pose(const FullPose& pose);

/// The parameter vector [transl, theta_0, ..., theta_{J-1}] (3 + 3J), the column layout of
/// the Jacobians.
Eigen::VectorXd to_vector(const FullPose& pose);
FullPose from_vector(const Eigen::VectorXd& x);

/// Hand pose from PCA coefficients as SMPL-X: theta = sum_i c_i components[i, :] (+ mean when
/// add_mean, SMPL-X's flat_hand_mean = false). At most 45 coefficients.
std::array<Vec3d, kNumHandJoints> hand_pose_from_pca(const BodyModel& model, Side side,
                                                     std::span<const double> coeffs, bool add_mean);
/// Least-squares PCA coefficients (num_coeffs of them) of a full hand pose.
std::vector<double> hand_pca_from_pose(const BodyModel& model, Side side,
                                       const std::array<Vec3d, kNumHandJoints>& hand,
                                       int num_coeffs, bool add_mean);

/// The shaped rest body: v_shaped and the regressed rest joints.
struct ShapedBody {
  RowMatX3d vertices;
  std::vector<Vec3d> joints;
};
/// Throws mogras::Error if more betas / expression coefficients are given than the model has.
ShapedBody shape_body(const BodyModel& model, std::span<const double> betas,
                      std::span<const double> expression = {});
/// The same into existing storage (no allocation once `out` has the model's size).
void shape_body(const BodyModel& model, std::span<const double> betas,
                std::span<const double> expression, ShapedBody& out);

/// Everything the skinning and the Jacobians need of one pose.
struct Kinematics {
  std::vector<Mat3d> local;      ///< R_k
  std::vector<Mat3d> world;      ///< W_k, the accumulated rotation
  std::vector<Vec3d> positions;  ///< posed joints p_k, transl included
  std::vector<Mat34d> skinning;  ///< A_k = [W_k | p_k - W_k J_k], transl included
  std::vector<Mat3d> angular;    ///< W_parent(k) J_l(theta_k): world angular velocity per d theta_k
  std::vector<double> pose_feature;  ///< (R_k - I) row-major for k >= 1
  Vec3d transl = Vec3d::Zero();
};
/// The forward model:
///   v_shaped = v_template + shapedirs * [betas, expression]
///   J        = J_regressor * v_shaped                        (rest joints)
///   R_k      = Rodrigues(theta_k)                            (local, in the parent frame)
///   feature  = (R_1 - I, ..., R_{J-1} - I) row-major          (9 (J - 1) values)
///   v_posed  = v_shaped + posedirs * feature
///   G_k      = G_parent(k) * [R_k | J_k - J_parent(k)]       (G_0 = [R_0 | J_0])
///   A_k      = G_k with the rest correction: [W_k | p_k - W_k J_k]
///   v        = sum_k weights[v, k] A_k v_posed + transl;  joints p_k + transl
///
/// Rodrigues is evaluated exactly (SMPL-X's reference code adds 1e-8 to the angle; the two
/// differ by less than ~1e-8 in the rotation).
void forward_kinematics(const BodyModel& model, const ShapedBody& shaped, const FullPose& pose,
                        Kinematics& out);

/// One pose's shaped body and its kinematics: the first two steps of every convenience
/// function below and of vertices_with_jacobian / joints_with_jacobian.
struct PoseKinematics {
  ShapedBody shaped;
  Kinematics kin;
};
PoseKinematics pose_kinematics(const BodyModel& model, const BodyPose& pose);

/// Posed joints (p_k + transl).
std::vector<Vec3d> pose_joints(const BodyModel& model, const BodyPose& pose);
/// All posed vertices (V, 3).
RowMatX3d pose_vertices(const BodyModel& model, const BodyPose& pose);
/// The posed vertices `indices` (N, 3). Throws on an index out of range.
RowMatX3d pose_vertices(const BodyModel& model, const BodyPose& pose,
                        std::span<const std::uint32_t> indices);

/// Allocation-free kernels for repeated evaluation (out is resized only when needed). The
/// convenience functions above allocate their results; a fresh 10k-vertex buffer costs more
/// in first-touch page faults than the posing itself, so loops should use these.
void pose_vertices(const BodyModel& model, const ShapedBody& shaped, const Kinematics& kin,
                   RowMatX3d& out);
void pose_vertices(const BodyModel& model, const ShapedBody& shaped, const Kinematics& kin,
                   std::span<const std::uint32_t> indices, RowMatX3d& out);

/// Many poses of one shaped body, OpenMP over poses (results do not depend on the thread count).
std::vector<RowMatX3d> pose_vertices_batch(const BodyModel& model, const ShapedBody& shaped,
                                           std::span<const FullPose> poses);
/// The same into existing storage (reused matrices are not reallocated).
void pose_vertices_batch(const BodyModel& model, const ShapedBody& shaped,
                         std::span<const FullPose> poses, std::vector<RowMatX3d>& out);
/// Many SMPL-X poses, each with its own betas.
std::vector<RowMatX3d> pose_vertices_batch(const BodyModel& model, std::span<const BodyPose> poses);

/// Reference: SMPL-X's lbs() written out literally (dense weights, 4x4 transforms, dense
/// posedirs product). Slow; for tests.
RowMatX3d pose_vertices_reference(const BodyModel& model, const BodyPose& pose);
RowMatX3d pose_vertices_reference(const BodyModel& model, const FullPose& pose,
                                  std::span<const double> betas);

}  // namespace mogras::body
