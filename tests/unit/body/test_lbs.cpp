#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <functional>

#include "mogras/body/joint_limits.hpp"
#include "mogras/body/lbs.hpp"
#include "mogras/body/posed_mesh.hpp"
#include "mogras/body/rest_pose.hpp"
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

// Two-bone chain: joint 0 at c, joint 1 at c + (0, 1, 0). Vertices (relative to c):
// v0 (0, .5, 0) on joint 0, v1 (0, 1.5, 0) and v3 (0, 2, 0) on joint 1, v2 (1, 1, 0) half/half.
// The regressor gives J0 = 1.5 v0 - 0.5 v1 and J1 = (v0 + v1) / 2.
BodyModel chain(const Vec3d& c) {
  BodyModel m;
  m.source = "chain";
  m.parents = {-1, 0};
  m.v_template.resize(4, 3);
  m.v_template << 0, 0.5, 0, 0, 1.5, 0, 1, 1, 0, 0, 2, 0;
  m.v_template.rowwise() += c.transpose();
  m.weights.resize(4, 2);
  m.weights << 1, 0, 0, 1, 0.5, 0.5, 0, 1;
  m.J_regressor.resize(2, 4);
  std::vector<Eigen::Triplet<double>> t{{0, 0, 1.5}, {0, 1, -0.5}, {1, 0, 0.5}, {1, 1, 0.5}};
  m.J_regressor.setFromTriplets(t.begin(), t.end());
  m.faces = {{0, 1, 2}, {1, 3, 2}};
  finalize(m);
  return m;
}

FullPose chain_pose(const Vec3d& root, const Vec3d& bone, const Vec3d& transl) {
  FullPose p;
  p.transl = transl;
  p.rotations = {root, bone};
  return p;
}

RowMatX3d pose_all(const BodyModel& m, const FullPose& p, std::span<const double> betas = {}) {
  const ShapedBody s = shape_body(m, betas);
  Kinematics k;
  forward_kinematics(m, s, p, k);
  RowMatX3d out;
  pose_vertices(m, s, k, out);
  return out;
}

void expect_rows(const RowMatX3d& got, const std::vector<Vec3d>& want, double tol) {
  ASSERT_EQ(got.rows(), Eigen::Index(want.size()));
  for (std::size_t i = 0; i < want.size(); ++i)
    EXPECT_LT((got.row(Eigen::Index(i)).transpose() - want[i]).norm(), tol)
        << "row " << i << ": " << got.row(Eigen::Index(i)) << " vs " << want[i].transpose();
}

// A model whose vertices are the rest joints of the built-in body, each on its own joint, so
// posed vertex j = posed joint j.
BodyModel skeleton_model() {
  const RestPose r = rest_pose(RestShape{});
  BodyModel m;
  m.parents.assign(joint_parents().begin(), joint_parents().end());
  m.v_template.resize(kNumJoints, 3);
  for (int j = 0; j < kNumJoints; ++j) m.v_template.row(j) = r.joints[std::size_t(j)].transpose();
  m.weights = RowMatXd::Identity(kNumJoints, kNumJoints);
  m.J_regressor.resize(kNumJoints, kNumJoints);
  m.J_regressor.setIdentity();
  finalize(m);
  return m;
}

}  // namespace

TEST(Lbs, TwoBoneChainByHand) {
  const BodyModel m = chain(Vec3d::Zero());
  const ShapedBody s = shape_body(m, {});
  EXPECT_LT((s.joints[0] - Vec3d(0, 0, 0)).norm(), 1e-15);
  EXPECT_LT((s.joints[1] - Vec3d(0, 1, 0)).norm(), 1e-15);
  // Rest pose: nothing moves.
  expect_rows(pose_all(m, chain_pose({0, 0, 0}, {0, 0, 0}, {0, 0, 0})),
              {{0, .5, 0}, {0, 1.5, 0}, {1, 1, 0}, {0, 2, 0}}, 1e-15);
  // Bone +90 deg about +Z (takes +Y to -X) about J1.
  expect_rows(pose_all(m, chain_pose({0, 0, 0}, {0, 0, kPi / 2}, {0, 0, 0})),
              {{0, .5, 0}, {-.5, 1, 0}, {.5, 1.5, 0}, {-1, 1, 0}}, 1e-15);
  // Root +90 deg about +X (takes +Y to +Z) then the bone as above, plus transl.
  const Vec3d t(1, 2, 3);
  expect_rows(
      pose_all(m, chain_pose({kPi / 2, 0, 0}, {0, 0, kPi / 2}, t)),
      {Vec3d(0, 0, .5) + t, Vec3d(-.5, 0, 1) + t, Vec3d(.5, 0, 1.5) + t, Vec3d(-1, 0, 1) + t},
      1e-15);
}

TEST(Lbs, GlobalOrientRotatesAboutThePelvisNotTheOrigin) {
  const Vec3d c(0.3, -0.2, 0.1);
  const BodyModel m = chain(c);
  const FullPose p = chain_pose({kPi / 2, 0, 0}, {0, 0, kPi / 2}, {1, 2, 3});
  const RowMatX3d v = pose_all(m, p);
  // Same answer as the chain at the origin, shifted by c: the rotation is about J0 = c.
  const std::vector<Vec3d> at_origin{{0, 0, .5}, {-.5, 0, 1}, {.5, 0, 1.5}, {-1, 0, 1}};
  std::vector<Vec3d> want;
  for (const Vec3d& x : at_origin) want.push_back(x + c + p.transl);
  expect_rows(v, want, 1e-14);
  // The pelvis joint stays at J0 + transl under any global orientation.
  Kinematics k;
  forward_kinematics(m, shape_body(m, {}), chain_pose({0.4, -1.2, 2.0}, {0, 0, 0}, p.transl), k);
  EXPECT_LT((k.positions[0] - (c + p.transl)).norm(), 1e-15);
}

TEST(Lbs, PoseBlendShapesAndShapeBlendShapes) {
  BodyModel m = chain(Vec3d::Zero());
  // posedirs[v3, x, (R1 - I)[0][0]] = 1: with R1 = Rz(90), (R1 - I)[0][0] = -1, so v3 is
  // displaced to (-1, 2, 0) before skinning and lands at J1 + R1 (-1, 1, 0) = (-1, 0, 0).
  m.posedirs = RowMatXd::Zero(12, 9);
  m.posedirs(9, 0) = 1.0;
  // One shape direction moving every vertex by +0.1 y per unit beta (so J moves too).
  m.shapedirs = RowMatXd::Zero(12, 1);
  for (int v = 0; v < 4; ++v) m.shapedirs(3 * v + 1, 0) = 0.1;
  finalize(m);
  const FullPose p = chain_pose({0, 0, 0}, {0, 0, kPi / 2}, {0, 0, 0});
  expect_rows(pose_all(m, p), {{0, .5, 0}, {-.5, 1, 0}, {.5, 1.5, 0}, {-1, 0, 0}}, 1e-15);
  const std::vector<double> beta{2.0};
  const RowMatX3d shifted = pose_all(m, p, beta);
  expect_rows(shifted, {{0, .7, 0}, {-.5, 1.2, 0}, {.5, 1.7, 0}, {-1, .2, 0}}, 1e-14);
  EXPECT_EQ(m.num_betas(), 1);
  const std::vector<double> too_many{1.0, 2.0};
  EXPECT_THROW(shape_body(m, too_many), Error);
}

TEST(Lbs, OptimisedMatchesLiteralSmplxReference) {
  for (bool posedirs : {false, true}) {
    SyntheticOptions o;
    o.num_vertices = 600;
    o.num_betas = 6;
    o.num_expression = 3;
    o.posedirs = posedirs;
    const BodyModel m = make_synthetic_model(o);
    Rng rng({9, std::uint64_t(posedirs)});
    for (int trial = 0; trial < 3; ++trial) {
      BodyPose pose = body_pose(random_pose(rng, kNumJoints, 0.6));
      pose.betas = {0.5, -1.0, 2.0};
      pose.expression = {0.3, -0.7};
      const RowMatX3d fast = pose_vertices(m, pose);
      const RowMatX3d ref = pose_vertices_reference(m, pose);
      EXPECT_LT((fast - ref).cwiseAbs().maxCoeff(), 1e-12);
      // Selected vertices are the same rows.
      const std::vector<std::uint32_t> idx{5, 0, 599, 331, 5};
      const RowMatX3d sel = pose_vertices(m, pose, idx);
      for (std::size_t i = 0; i < idx.size(); ++i)
        EXPECT_EQ(sel.row(Eigen::Index(i)), fast.row(idx[i]));
      // Joints: the pose_joints pelvis is J0 + transl.
      const auto joints = pose_joints(m, pose);
      EXPECT_LT(
          (joints[0] - shape_body(m, pose.betas, pose.expression).joints[0] - pose.transl).norm(),
          1e-14);
    }
    const std::vector<std::uint32_t> bad{600};
    EXPECT_THROW(pose_vertices(m, BodyPose{}, bad), Error);
  }
}

TEST(Lbs, BatchedEqualsSingleForAnyThreadCount) {
  SyntheticOptions o;
  o.num_vertices = 800;
  const BodyModel m = make_synthetic_model(o);
  const std::vector<double> betas{0.2, 0.1};
  const ShapedBody s = shape_body(m, betas);
  Rng rng(11);
  std::vector<FullPose> poses;
  std::vector<BodyPose> smplx;
  for (int i = 0; i < 7; ++i) {
    poses.push_back(random_pose(rng, kNumJoints, 0.5));
    smplx.push_back(body_pose(poses.back()));
    smplx.back().betas = {double(i) * 0.1};
  }
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    const auto batch = pose_vertices_batch(m, s, poses);
    const auto batch2 = pose_vertices_batch(m, smplx);
    ASSERT_EQ(batch.size(), poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i) {
      EXPECT_EQ(batch[i], pose_all(m, poses[i], betas));
      EXPECT_EQ(batch2[i], pose_vertices(m, smplx[i]));
    }
  }
}

TEST(Lbs, HandPcaAsSmplx) {
  SyntheticOptions o;
  o.hand_pca = true;
  const BodyModel m = make_synthetic_model(o);
  const std::vector<double> c{0.5, -1.0, 0.25, 2.0, 0.1, -0.3};
  for (Side side : {Side::left, Side::right}) {
    const auto& comp = side == Side::left ? m.hands_components_l : m.hands_components_r;
    const auto& mean = side == Side::left ? m.hands_mean_l : m.hands_mean_r;
    const auto hand = hand_pose_from_pca(m, side, c, true);
    // theta = c @ components[:n] + mean, as smplx's einsum('bi,ij->bj').
    const Eigen::VectorXd want =
        comp.topRows(6).transpose() * Eigen::Map<const Eigen::VectorXd>(c.data(), 6) + mean;
    for (int j = 0; j < kNumHandJoints; ++j)
      EXPECT_LT((hand[j] - want.segment<3>(3 * j)).norm(), 1e-14);
    const auto back = hand_pca_from_pose(m, side, hand, 6, true);
    for (std::size_t i = 0; i < c.size(); ++i) EXPECT_NEAR(back[i], c[i], 1e-12);
    const auto flat = hand_pose_from_pca(m, side, c, false);
    EXPECT_LT((flat[0] + mean.segment<3>(0) - hand[0]).norm(), 1e-14);
  }
  EXPECT_THROW(hand_pose_from_pca(chain(Vec3d::Zero()), Side::left, c, true), Error);
}

TEST(Lbs, FinalizeRefusesInconsistentModels) {
  const auto refuses = [](const std::function<void(BodyModel&)>& spoil, const char* what) {
    BodyModel m = chain(Vec3d::Zero());
    spoil(m);
    try {
      finalize(m);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "chain");
      EXPECT_NE(e.where().find(what), std::string::npos) << e.what();
    }
  };
  refuses([](BodyModel& m) { m.weights(2, 0) = 0.7; }, "weights row 2");
  refuses(
      [](BodyModel& m) {
        m.weights.resize(4, 3);
        m.weights.setConstant(1.0 / 3);
      },
      "weights");
  refuses([](BodyModel& m) { m.parents[1] = 1; }, "kintree_table column 1");
  refuses([](BodyModel& m) { m.parents[0] = 1; }, "kintree_table");
  refuses([](BodyModel& m) { m.faces.push_back({0, 1, 4}); }, "f row 2");
  refuses([](BodyModel& m) { m.J_regressor.resize(3, 4); }, "J_regressor");
  refuses([](BodyModel& m) { m.posedirs = RowMatXd::Zero(12, 18); }, "posedirs");
  refuses([](BodyModel& m) { m.shapedirs = RowMatXd::Zero(11, 2); }, "shapedirs");
  refuses([](BodyModel& m) { m.v_template(1, 1) = std::nan(""); }, "v_template");
  // A root parent stored as a large value (uint32 -1 in kintree_table) is accepted.
  BodyModel m = chain(Vec3d::Zero());
  m.parents[0] = 4194303;
  EXPECT_NO_THROW(finalize(m));
  EXPECT_EQ(m.parents[0], -1);
}

// SMPL-X's kinematic convention in its Y-up, +Z-facing frame (right-hand rule).
TEST(Lbs, CanonicalPoseDirections) {
  const BodyModel m = skeleton_model();
  const RestPose rest = rest_pose(RestShape{});
  const auto posed = [&](std::initializer_list<std::pair<int, Vec3d>> rots) {
    FullPose p;
    p.rotations.assign(kNumJoints, Vec3d::Zero());
    for (const auto& [j, r] : rots) p.rotations[std::size_t(j)] = r;
    EXPECT_TRUE(within_limits(p)) << "canonical pose outside the joint limits";
    return pose_all(m, p);
  };
  const auto at = [](const RowMatX3d& v, int j) { return Vec3d(v.row(j).transpose()); };
  const auto r0 = [&](int j) { return rest.joints[std::size_t(j)]; };

  // Knee bend: +X at the knee moves the ankle backward (-Z) and up.
  auto v = posed({{kLeftKnee, {1.0, 0, 0}}});
  EXPECT_LT(at(v, kLeftAnkle).z(), -0.2);
  EXPECT_GT(at(v, kLeftAnkle).y(), r0(kLeftAnkle).y());
  // Hip flexion: -X at the hip moves the knee forward (+Z).
  v = posed({{kRightHip, {-1.2, 0, 0}}});
  EXPECT_GT(at(v, kRightKnee).z(), 0.3);
  // Arm raise: +Z at the left shoulder, -Z at the right one, lifts the wrists.
  v = posed({{kLeftShoulder, {0, 0, 1.2}}, {kRightShoulder, {0, 0, -1.2}}});
  EXPECT_GT(at(v, kLeftWrist).y(), r0(kLeftWrist).y() + 0.4);
  EXPECT_GT(at(v, kRightWrist).y(), r0(kRightWrist).y() + 0.4);
  EXPECT_NEAR(at(v, kLeftWrist).x(), -at(v, kRightWrist).x(), 1e-12);
  // Arms down to the sides: -Z (left) / +Z (right) by 90 degrees.
  v = posed({{kLeftShoulder, {0, 0, -kPi / 2}}});
  EXPECT_NEAR(at(v, kLeftWrist).x(), r0(kLeftShoulder).x(), 1e-12);
  EXPECT_LT(at(v, kLeftWrist).y(), r0(kLeftShoulder).y() - 0.4);
  // Reach forward: -Y at the left shoulder, +Y at the right, move the wrists to +Z.
  v = posed({{kLeftShoulder, {0, -1.3, 0}}, {kRightShoulder, {0, 1.3, 0}}});
  EXPECT_GT(at(v, kLeftWrist).z(), 0.4);
  EXPECT_GT(at(v, kRightWrist).z(), 0.4);
  // Elbow flexion: -Y (left) / +Y (right) brings the hand forward.
  v = posed({{kLeftElbow, {0, -1.5, 0}}, {kRightElbow, {0, 1.5, 0}}});
  EXPECT_GT(at(v, kLeftWrist).z(), 0.2);
  EXPECT_GT(at(v, kRightWrist).z(), 0.2);
  // Forward bend: +X at spine1 moves the head forward and down.
  v = posed({{kSpine1, {0.4, 0, 0}}, {kSpine2, {0.4, 0, 0}}});
  EXPECT_GT(at(v, kHead).z(), 0.15);
  EXPECT_LT(at(v, kHead).y(), r0(kHead).y());
  // Head turn to the left (+Y): the eyes move towards +X.
  v = posed({{kNeck, {0, 0.5, 0}}, {kHead, {0, 0.5, 0}}});
  EXPECT_GT(at(v, kLeftEye).x() + at(v, kRightEye).x(), 0.05);
  // Crouch: hips flexed, knees bent: knees forward, ankles behind the knees and higher.
  v = posed({{kLeftHip, {-1.5, 0, 0}},
             {kRightHip, {-1.5, 0, 0}},
             {kLeftKnee, {2.0, 0, 0}},
             {kRightKnee, {2.0, 0, 0}}});
  EXPECT_GT(at(v, kLeftKnee).z(), 0.3);
  EXPECT_LT(at(v, kLeftAnkle).z(), at(v, kLeftKnee).z());
  EXPECT_GT(at(v, kLeftAnkle).y(), r0(kLeftAnkle).y() + 0.3);
  // Finger curl: -Z (left) / +Z (right) at the MCP moves the fingertips down (palm side).
  v = posed({{finger_joint(Side::left, Finger::index, 0), {0, 0, -1.0}},
             {finger_joint(Side::right, Finger::index, 0), {0, 0, 1.0}}});
  EXPECT_LT(at(v, finger_joint(Side::left, Finger::index, 2)).y(), r0(kLeftWrist).y() - 0.02);
  EXPECT_LT(at(v, finger_joint(Side::right, Finger::index, 2)).y(), r0(kRightWrist).y() - 0.02);
  // Global orientation +90 deg about +Y turns the body to face +X.
  FullPose turn;
  turn.rotations.assign(kNumJoints, Vec3d::Zero());
  turn.rotations[0] = {0, kPi / 2, 0};
  v = pose_all(m, turn);
  EXPECT_GT(at(v, kJaw).x(), 0.01);
  EXPECT_LT(at(v, kLeftHip).z(), -0.05);  // the left side now at -Z
}

TEST(Lbs, PosedMeshCarriesTheFacesAndPosedVertices) {
  const BodyModel m = chain(Vec3d::Zero());
  const RowMatX3d v = pose_all(m, chain_pose({0, 0, 0}, {0, 0, kPi / 2}, {1, 0, 0}));
  const geometry::TriMesh mesh = posed_mesh(m, v);
  EXPECT_EQ(mesh.faces, m.faces);
  ASSERT_EQ(mesh.num_vertices(), 4u);
  EXPECT_EQ(mesh.vertices[3], Vec3f(0, 1, 0));  // (-1, 1, 0) + transl
  EXPECT_NO_THROW(mesh.validate("posed chain"));
  EXPECT_THROW(posed_mesh(m, v.topRows(3)), Error);
}
