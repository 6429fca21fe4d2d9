#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "mogras/body/jacobian.hpp"
#include "mogras/body/joint_limits.hpp"
#include "mogras/body/reposing.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/geometry/rotation.hpp"
#include "synthetic_body.hpp"

using namespace mogras;
using namespace mogras::body;
using mogras::body::testing::make_synthetic_model;
using mogras::body::testing::random_pose;
using mogras::body::testing::SyntheticOptions;

namespace {

// Points as a function of the parameter vector: posed joints (indices empty) or vertices.
Eigen::VectorXd evaluate(const BodyModel& m, const ShapedBody& s, const Eigen::VectorXd& x,
                         const std::vector<std::uint32_t>* indices) {
  Kinematics k;
  forward_kinematics(m, s, from_vector(x), k);
  RowMatX3d pts;
  if (indices) {
    pose_vertices(m, s, k, *indices, pts);
  } else {
    pts.resize(Eigen::Index(k.positions.size()), 3);
    for (std::size_t j = 0; j < k.positions.size(); ++j)
      pts.row(Eigen::Index(j)) = k.positions[j].transpose();
  }
  return Eigen::Map<const Eigen::VectorXd>(pts.data(), pts.size());
}

Eigen::MatrixXd central_differences(const BodyModel& m, const ShapedBody& s,
                                    const Eigen::VectorXd& x,
                                    const std::vector<std::uint32_t>* indices) {
  const double h = 1e-6;
  Eigen::MatrixXd D(evaluate(m, s, x, indices).size(), x.size());
  for (Eigen::Index c = 0; c < x.size(); ++c) {
    Eigen::VectorXd xp = x, xm = x;
    xp[c] += h;
    xm[c] -= h;
    D.col(c) = (evaluate(m, s, xp, indices) - evaluate(m, s, xm, indices)) / (2 * h);
  }
  return D;
}

// Poses with ordinary, near-zero (1e-9 .. 1e-5), exactly zero and large (near pi) angles.
std::vector<FullPose> test_poses() {
  Rng rng(21);
  std::vector<FullPose> poses;
  poses.push_back(random_pose(rng, kNumJoints, 0.5));
  FullPose tiny = random_pose(rng, kNumJoints, 1.0);
  for (std::size_t j = 0; j < tiny.rotations.size(); ++j)
    tiny.rotations[j] *= std::pow(10.0, -9.0 + 4.0 * double(j % 5) / 4.0);
  poses.push_back(tiny);
  FullPose zero = random_pose(rng, kNumJoints, 0.0);
  poses.push_back(zero);
  FullPose large = random_pose(rng, kNumJoints, 1.0);
  for (auto& r : large.rotations) r = r.normalized() * 3.0;
  poses.push_back(large);
  return poses;
}

void expect_close(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& fd, const char* what,
                  int pose) {
  ASSERT_EQ(analytic.rows(), fd.rows());
  ASSERT_EQ(analytic.cols(), fd.cols());
  const double scale = analytic.cwiseAbs().maxCoeff();
  const double err = (analytic - fd).cwiseAbs().maxCoeff();
  EXPECT_LT(err / scale, 1e-6) << what << " pose " << pose << ": max error " << err << " scale "
                               << scale;
  // Column by column too, so that small columns (fingers) are checked as well.
  for (Eigen::Index c = 0; c < fd.cols(); ++c) {
    const double cs = fd.col(c).cwiseAbs().maxCoeff();
    if (cs > 1e-3) {
      EXPECT_LT((analytic.col(c) - fd.col(c)).cwiseAbs().maxCoeff() / cs, 1e-6)
          << what << " pose " << pose << " column " << c;
    }
  }
}

}  // namespace

TEST(Jacobian, JointsMatchCentralDifferences) {
  SyntheticOptions o;
  o.num_vertices = 400;
  const BodyModel m = make_synthetic_model(o);
  const std::vector<double> betas{0.3, -0.4};
  const ShapedBody s = shape_body(m, betas);
  const auto poses = test_poses();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Kinematics k;
    forward_kinematics(m, s, poses[i], k);
    PosedPoints out;
    joint_jacobian(m, k, out);
    expect_close(out.jacobian.dense(kNumJoints),
                 central_differences(m, s, to_vector(poses[i]), nullptr), "joints", int(i));
    // Blocks only for strict ancestors, in increasing order.
    for (std::size_t j = 0; j < kNumJoints; ++j)
      for (std::uint32_t b = out.jacobian.offsets[j]; b < out.jacobian.offsets[j + 1]; ++b) {
        EXPECT_TRUE(is_ancestor_or_self(out.jacobian.joints[b], int(j)));
        EXPECT_NE(out.jacobian.joints[b], j);
        if (b > out.jacobian.offsets[j]) {
          EXPECT_LT(out.jacobian.joints[b - 1], out.jacobian.joints[b]);
        }
      }
  }
}

TEST(Jacobian, VerticesMatchCentralDifferencesWithAndWithoutPoseBlendShapes) {
  for (bool posedirs : {false, true}) {
    SyntheticOptions o;
    o.num_vertices = 400;
    o.posedirs = posedirs;
    const BodyModel m = make_synthetic_model(o);
    const std::vector<double> betas{0.5};
    const ShapedBody s = shape_body(m, betas);
    std::vector<std::uint32_t> idx;
    for (std::uint32_t v = 0; v < 400; v += 7) idx.push_back(v);
    const auto poses = test_poses();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      Kinematics k;
      forward_kinematics(m, s, poses[i], k);
      PosedPoints out;
      vertex_jacobian(m, s, k, idx, out);
      expect_close(out.jacobian.dense(kNumJoints),
                   central_differences(m, s, to_vector(poses[i]), &idx),
                   posedirs ? "vertices+posedirs" : "vertices", int(i));
      RowMatX3d plain;
      pose_vertices(m, s, k, idx, plain);
      EXPECT_LT((out.positions - plain).cwiseAbs().maxCoeff(), 1e-13);
    }
  }
}

TEST(Jacobian, OptimisedMatchesReference) {
  for (bool posedirs : {false, true}) {
    SyntheticOptions o;
    o.num_vertices = 700;
    o.posedirs = posedirs;
    const BodyModel m = make_synthetic_model(o);
    const ShapedBody s = shape_body(m, std::vector<double>{0.2, 0.4});
    std::vector<std::uint32_t> idx;
    for (std::uint32_t v = 0; v < 700; v += 3) idx.push_back(v);
    for (const FullPose& p : test_poses()) {
      Kinematics k;
      forward_kinematics(m, s, p, k);
      PosedPoints fast, ref;
      vertex_jacobian(m, s, k, idx, fast);
      vertex_jacobian_reference(m, s, k, idx, ref);
      EXPECT_EQ(fast.jacobian.offsets, ref.jacobian.offsets);
      EXPECT_EQ(fast.jacobian.joints, ref.jacobian.joints);
      ASSERT_EQ(fast.jacobian.blocks.size(), ref.jacobian.blocks.size());
      for (std::size_t b = 0; b < ref.jacobian.blocks.size(); ++b)
        EXPECT_LT((fast.jacobian.blocks[b] - ref.jacobian.blocks[b]).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((fast.positions - ref.positions).cwiseAbs().maxCoeff(), 1e-13);
    }
  }
}

TEST(Jacobian, BatchedEqualsSingle) {
  SyntheticOptions o;
  o.num_vertices = 500;
  const BodyModel m = make_synthetic_model(o);
  const ShapedBody s = shape_body(m, {});
  Rng rng(5);
  std::vector<FullPose> poses;
  for (int i = 0; i < 5; ++i) poses.push_back(random_pose(rng, kNumJoints, 0.4));
  const std::vector<std::uint32_t> idx{1, 77, 300, 499};
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    const auto batch = vertex_jacobian_batch(m, s, poses, idx);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const PosedPoints single = vertices_with_jacobian(m, body_pose(poses[i]), idx);
      EXPECT_EQ(batch[i].positions, single.positions);
      EXPECT_EQ(batch[i].jacobian.dense(kNumJoints), single.jacobian.dense(kNumJoints));
    }
  }
}

TEST(Reposing, RigidMoveAboutThePelvisMovesEveryVertexRigidly) {
  SyntheticOptions o;
  o.num_vertices = 500;
  const BodyModel m = make_synthetic_model(o);
  Rng rng(8);
  for (int trial = 0; trial < 5; ++trial) {
    BodyPose pose = body_pose(random_pose(rng, kNumJoints, 0.5));
    pose.betas = {rng.normal(), rng.normal(), rng.normal()};
    const Mat3d R = geometry::rodrigues(Vec3d(rng.normal(), rng.normal(), rng.normal()) *
                                        (trial == 4 ? 3.0 : 1.0));
    const Vec3d t(rng.normal(), rng.normal(), rng.normal());
    const BodyPose moved = moved_rigidly(m, pose, R, t);
    const RowMatX3d v0 = pose_vertices(m, pose);
    const RowMatX3d v1 = pose_vertices(m, moved);
    const RowMatX3d want = (v0 * R.transpose()).rowwise() + t.transpose();
    EXPECT_LT((v1 - want).cwiseAbs().maxCoeff(), 1e-12);
    const auto j0 = pose_joints(m, pose), j1 = pose_joints(m, moved);
    for (std::size_t j = 0; j < j0.size(); ++j) EXPECT_LT((j1[j] - (R * j0[j] + t)).norm(), 1e-12);
    EXPECT_LT((rest_pelvis(m, pose.betas) - shape_body(m, pose.betas).joints[0]).norm(), 1e-14);
    // Only transl and global_orient change.
    EXPECT_EQ(moved.body[3], pose.body[3]);
    EXPECT_EQ(moved.right_hand[14], pose.right_hand[14]);
    // The naive rule (rotating transl about the origin) is wrong unless j0 = 0.
    BodyPose naive = pose;
    naive.transl = R * pose.transl + t;
    naive.global_orient = moved.global_orient;
    EXPECT_GT((pose_vertices(m, naive) - want).cwiseAbs().maxCoeff(), 1e-3);
  }
}

TEST(Reposing, ModelWithoutShapeBlendShapes) {
  SyntheticOptions o;
  o.num_vertices = 400;
  BodyModel m = make_synthetic_model(o);
  m.shapedirs.resize(0, 0);
  m.num_shape_space = -1;
  finalize(m);
  EXPECT_LT((rest_pelvis(m, {}) - shape_body(m, {}).joints[0]).norm(), 1e-15);
  BodyPose pose;
  pose.global_orient = Vec3d(0.1, 2.0, -0.3);
  pose.transl = Vec3d(0.5, 0.0, 1.0);
  const Mat3d R = geometry::rodrigues(Vec3d(0, kPi / 2, 0));
  const Vec3d t(0, 0, 2);
  const RowMatX3d want = (pose_vertices(m, pose) * R.transpose()).rowwise() + t.transpose();
  EXPECT_LT((pose_vertices(m, moved_rigidly(m, pose, R, t)) - want).cwiseAbs().maxCoeff(), 1e-12);
  const std::vector<double> betas{1.0};
  EXPECT_THROW(rest_pelvis(m, betas), Error);
}

TEST(JointLimits, TableIsConsistentAndMirrored) {
  const auto& t = smplx_joint_limits();
  EXPECT_TRUE(std::isinf(t[kPelvis].lower.x()));
  for (int j = 1; j < kNumJoints; ++j) {
    EXPECT_TRUE((t[j].lower.array() < t[j].upper.array()).all()) << joint_name(j);
    EXPECT_TRUE((t[j].lower.array() <= 0).all() && (t[j].upper.array() >= 0).all())
        << joint_name(j) << ": the rest pose must be inside the limits";
    EXPECT_LT(t[j].upper.maxCoeff(), kPi) << joint_name(j);
    const auto& l = t[std::size_t(mirror_joint(j))];
    EXPECT_NEAR(t[j].lower.x(), l.lower.x(), 1e-15);
    EXPECT_NEAR(t[j].lower.y(), -l.upper.y(), 1e-15);
    EXPECT_NEAR(t[j].lower.z(), -l.upper.z(), 1e-15);
  }
  const double d = kPi / 180;
  // AAOS: knee flexion 135 (+X), elbow flexion 150 (left -Y, right +Y), hip flexion 120 (-X).
  EXPECT_NEAR(t[kLeftKnee].upper.x(), 135 * d, 1e-12);
  EXPECT_NEAR(t[kRightKnee].upper.x(), 135 * d, 1e-12);
  EXPECT_NEAR(t[kLeftElbow].lower.y(), -150 * d, 1e-12);
  EXPECT_NEAR(t[kRightElbow].upper.y(), 150 * d, 1e-12);
  EXPECT_NEAR(t[kLeftHip].lower.x(), -120 * d, 1e-12);
  // Right hip abduction (45) is -Z.
  EXPECT_NEAR(t[kRightHip].lower.z(), -45 * d, 1e-12);
  FullPose p;
  p.rotations.assign(kNumJoints, Vec3d::Zero());
  EXPECT_TRUE(within_limits(p));
  p.rotations[kLeftKnee] = Vec3d(-0.5, 0, 0);  // knee hyperextended by 29 degrees
  EXPECT_FALSE(within_limits(p));
  EXPECT_TRUE(within_limits(p, 0.4));
  const FullPose c = clamp_to_limits(p);
  EXPECT_TRUE(within_limits(c));
  EXPECT_NEAR(c.rotations[kLeftKnee].x(), -10 * d, 1e-12);
  p.rotations.pop_back();
  EXPECT_THROW(within_limits(p), Error);
}
