// The grasp problem on the built-in body: analytic Jacobians of every residual block against
// central differences, a pose fit with a known optimum, grasps of analytic objects next to a
// floor and a table, and thread-count independence. Checks sharing the body build are
// grouped (ctest runs each test in its own process; the body takes 2-3 s).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "grasp_fixture.hpp"
#include "mogras/body/jacobian.hpp"
#include "mogras/grasp/grasp_problem.hpp"

using namespace mogras;
using namespace mogras::grasp;
using namespace mogras::grasp::testing;

namespace {

body::FullPose perturbed(const body::FullPose& p, std::uint32_t seed, double amplitude) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  body::FullPose q = p;
  for (int j = 1; j < body::kNumJoints; ++j) q.rotations[j] += Vec3d(u(gen), u(gen), u(gen));
  return body::clamp_to_limits(q);
}

// Max |analytic - FD| over a block relative to max(1, max |FD|); also whether the block's
// analytic Jacobian has any entry.
struct BlockError {
  double error = 0.0;
  bool nonzero = false;
};

std::array<BlockError, kNumBlocks> jacobian_errors(GraspProblem& problem,
                                                   const Eigen::VectorXd& x) {
  JacobianRows J;
  Eigen::VectorXd r;
  problem.evaluate(x, r, &J);
  const Eigen::MatrixXd A = J.dense();
  const Eigen::MatrixXd F = finite_difference_jacobian(problem, x, 1e-6);
  std::array<BlockError, kNumBlocks> out;
  for (int b = 0; b < kNumBlocks; ++b) {
    const auto [first, last] = problem.block_rows(Block(b));
    if (last == first) continue;
    const auto a = A.middleRows(first, last - first), f = F.middleRows(first, last - first);
    out[b].error = (a - f).cwiseAbs().maxCoeff() / std::max(1.0, f.cwiseAbs().maxCoeff());
    out[b].nonzero = a.cwiseAbs().maxCoeff() > 0;
  }
  return out;
}

TEST(GraspProblem, JacobianOfEveryBlockMatchesCentralDifferences) {
  const BodyFixture& f = body_fixture();
  // Capsules inflated so that the self-penetration rows are active.
  GraspBody gb = f.grasp_body;
  for (Capsule& c : gb.capsules) c.radius *= 3.0;

  // Linear fields (exact under trilinear interpolation, so the central differences do not
  // straddle gradient jumps at cell faces): the object is a half-space through the right
  // palm, posed by a rotation and translation; the scene a half-space through the left arm.
  body::FullPose start = perturbed(standing_pose(), 7, 0.25);
  start.transl.z() -= 0.02;  // soles and toes below the floor
  body::Kinematics kin;
  body::forward_kinematics(f.model, gb.shaped, start, kin);
  body::RowMatX3d v;
  body::pose_vertices(f.model, gb.shaped, kin, v);
  const Vec3d palm = v.row(gb.palm_centre).transpose();
  const Vec3d left_hand = kin.positions[body::kLeftElbow];
  const Vec3d n_obj = Vec3d(0.3, -0.5, 0.8).normalized();
  const Mat3d R = Eigen::AngleAxisd(0.7, Vec3d(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3d t = palm - R * Vec3d(0.01, 0.02, -0.01);
  // Object frame: phi(q) = (R n)_obj . q, i.e. the world half-space n . (p - t) < 0.
  const Vec3d n_local = R.transpose() * n_obj;
  const auto object = sample_field([&](const Vec3d& q) { return n_local.dot(q); },
                                   Vec3d::Constant(-2.5), Vec3d::Constant(2.5), 0.05);
  const Vec3d n_scene = Vec3d(-1, 0.2, 0.1).normalized();
  const auto scene = sample_field([&](const Vec3d& p) { return n_scene.dot(p - left_hand); },
                                  Vec3d(-2, -2, -1), Vec3d(2, 2, 3), 0.05);
  GraspObject obj = make_grasp_object(box_corners(Vec3d::Constant(0.03)), object, R, t);
  GraspInputs in = default_grasp_inputs(gb, start, obj, &scene);
  in.grasp_template = make_template(GraspKind::power);
  in.prior = perturbed(start, 8, 0.1);
  in.root_target = start.transl + Vec3d(0.05, -0.03, 0);
  GraspOptions options;
  options.support_radius = 0.0;  // balance row always active
  options.weights.palm_target = 50.0;
  for (int b = 0; b < kNumBlocks; ++b) options.weights[Block(b)] *= 1.0 + 0.1 * b;
  GraspProblem problem(gb, in, options);
  ASSERT_EQ(problem.num_parameters(), 114);

  for (int trial = 0; trial < 2; ++trial) {
    const Eigen::VectorXd x = problem.parameters().free_values(perturbed(start, 20 + trial, 0.05));
    const auto errors = jacobian_errors(problem, x);
    for (int b = 0; b < kNumBlocks; ++b) {
      SCOPED_TRACE(std::string(block_name(Block(b))));
      EXPECT_TRUE(errors[b].nonzero);
      EXPECT_LT(errors[b].error, 1e-6);
    }
  }

  // Contact rows are the template's vertices; the hinge rows vanish outside the margins.
  EXPECT_EQ(problem.contact_vertices().size(), 6u);
  GraspOptions no_scene_options;
  GraspInputs far = in;
  far.scene_sdf = nullptr;
  far.object.translation = Vec3d(10, 10, 10);
  far.object.centre = Vec3d(10, 10, 11);
  GraspProblem far_problem(gb, far, no_scene_options);
  Eigen::VectorXd r;
  far_problem.evaluate(far_problem.initial_point(), r, nullptr);
  const auto costs = far_problem.block_costs(r);
  EXPECT_EQ(costs[int(Block::hand_object)], 0.0);
  EXPECT_EQ(costs[int(Block::body_object)], 0.0);
  EXPECT_EQ(far_problem.block_rows(Block::body_scene).first,
            far_problem.block_rows(Block::body_scene).second);
  // Contact residual = weight x SDF, about the distance to the far object.
  const auto [c0, c1] = far_problem.block_rows(Block::contact);
  EXPECT_GT(r.segment(c0, c1 - c0).minCoeff(), no_scene_options.weights.contact * 10.0);
}

// The floor rows on a floor surface (inputs.floor_surface): analytic Jacobians on a tilted
// (affine, so bilinear-exact) surface against central differences, and on a constant surface
// at height c the rows equal the plane's rows of the body lowered by c.
TEST(GraspProblem, FloorRowsFollowTheFloorSurface) {
  const BodyFixture& f = body_fixture();
  const GraspBody& gb = f.grasp_body;
  body::FullPose start = perturbed(standing_pose(), 7, 0.25);
  start.transl.z() -= 0.02;  // soles and toes below the floor
  const auto object = sample_field([](const Vec3d& q) { return q.z(); }, Vec3d::Constant(-0.5),
                                   Vec3d::Constant(0.5), 0.05);
  const GraspObject obj = make_grasp_object(box_corners(Vec3d::Constant(0.03)), object,
                                            Mat3d::Identity(), Vec3d(0.4, 0.0, 0.9));
  const auto map = [](const std::function<double(const Vec2d&)>& h) {
    const int n = 80;
    std::vector<float> s;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        s.push_back(float(h(Vec2d(-2, -2) + 0.05 * Vec2d(i + 0.5, j + 0.5))));
    return geometry::HeightMap(Vec2d(-2, -2), 0.05, n, n, s);
  };
  const geometry::HeightMap tilted =
      map([](const Vec2d& p) { return 0.01 + 0.05 * p.x() - 0.03 * p.y(); });
  GraspInputs in = default_grasp_inputs(gb, start, obj, nullptr);
  in.floor_surface = &tilted;
  GraspOptions options;
  GraspProblem problem(gb, in, options);
  for (int trial = 0; trial < 2; ++trial) {
    const Eigen::VectorXd x = problem.parameters().free_values(perturbed(start, 30 + trial, 0.05));
    const auto errors = jacobian_errors(problem, x);
    for (Block b : {Block::floor_contact, Block::floor_penetration}) {
      SCOPED_TRACE(std::string(block_name(b)));
      EXPECT_TRUE(errors[int(b)].nonzero);
      EXPECT_LT(errors[int(b)].error, 1e-6);
    }
  }
  const float c = 0.0125f;
  const geometry::HeightMap flat = map([c](const Vec2d&) { return double(c); });
  GraspInputs on_flat = in;
  on_flat.floor_surface = &flat;
  GraspInputs on_plane = in;
  on_plane.floor_surface = nullptr;
  body::FullPose lowered = start;
  lowered.transl.z() -= double(c);
  on_plane.start = lowered;
  GraspProblem pf(gb, on_flat, options), pp(gb, on_plane, options);
  Eigen::VectorXd rf, rp;
  pf.evaluate(pf.parameters().free_values(start), rf, nullptr);
  pp.evaluate(pp.parameters().free_values(lowered), rp, nullptr);
  for (Block b : {Block::floor_contact, Block::floor_penetration}) {
    const auto [f0, f1] = pf.block_rows(b);
    const auto [p0, p1] = pp.block_rows(b);
    ASSERT_EQ(f1 - f0, p1 - p0);
    ASSERT_GT(f1 - f0, 0);
    EXPECT_LT((rf.segment(f0, f1 - f0) - rp.segment(p0, p1 - p0)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_GT(rf.segment(f0, f1 - f0).cwiseAbs().maxCoeff(), 1e-3);  // the rows are active
  }
}

// Fit a pose to target joint positions generated from a known pose: the optimum has zero
// cost (the joints are reproduced, twists about the bones aside).
class JointFit : public LeastSquaresProblem {
 public:
  JointFit(const BodyFixture& f, const body::FullPose& start, const std::vector<Vec3d>& target)
      : f_(f), params_(grasp_pose_parameters(start)), target_(target) {}
  int num_parameters() const override { return params_.size(); }
  int num_residuals() const override { return 3 * body::kNumJoints; }
  Eigen::VectorXd initial_point() const override { return params_.free_values(params_.base); }
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, JacobianRows* J) override {
    params_.pose(x, pose_);
    body::forward_kinematics(f_.model, f_.grasp_body.shaped, pose_, kin_);
    r.resize(num_residuals());
    for (int j = 0; j < body::kNumJoints; ++j) r.segment<3>(3 * j) = kin_.positions[j] - target_[j];
    if (!J) return;
    body::joint_jacobian(f_.model, kin_, pts_);
    J->begin(num_parameters());
    const auto& pj = pts_.jacobian;
    for (int j = 0; j < body::kNumJoints; ++j)
      for (int c = 0; c < 3; ++c) {
        J->add(params_.transl_column(c), 1.0);
        for (std::uint32_t b = pj.offsets[j]; b < pj.offsets[j + 1]; ++b)
          for (int i = 0; i < 3; ++i) {
            const int col = params_.rotation_column(pj.joints[b], i);
            if (col >= 0) J->add(col, pj.blocks[b](c, i));
          }
        J->end_row();
      }
  }

 private:
  const BodyFixture& f_;
  PoseParameters params_;
  std::vector<Vec3d> target_;
  body::FullPose pose_;
  body::Kinematics kin_;
  body::PosedPoints pts_;
};

TEST(GraspProblem, LmFitsAPoseToTargetJoints) {
  const BodyFixture& f = body_fixture();
  body::FullPose truth = perturbed(standing_pose(), 3, 0.4);
  for (int j = body::kJaw; j < body::kRightHandFirst; ++j) truth.rotations[j].setZero();  // fixed
  body::Kinematics kin;
  body::forward_kinematics(f.model, f.grasp_body.shaped, truth, kin);
  body::FullPose start = standing_pose();
  start.transl += Vec3d(0.1, -0.05, 0.03);
  JointFit fit(f, start, kin.positions);
  EXPECT_LT((finite_difference_jacobian(fit, fit.initial_point()) -
             [&] {
               JacobianRows J;
               Eigen::VectorXd r;
               fit.evaluate(fit.initial_point(), r, &J);
               return J.dense();
             }())
                .cwiseAbs()
                .maxCoeff(),
            1e-6);
  LmOptions options;
  options.max_iterations = 100;
  const LmResult result = solve_lm(fit, options);
  EXPECT_GT(result.initial_cost, 1e-3);
  EXPECT_LT(result.cost, 1e-14);
  Eigen::VectorXd r;
  fit.evaluate(result.x, r, nullptr);
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-7);
}

struct Scenario {
  std::string name;
  std::function<double(const Vec3d&)> phi;  // object frame
  Vec3d half;                               // bounding half-extents
  Vec3d position;                           // world
};

TEST(GraspProblem, GraspsOfAnalyticObjectsNextToAFloorAndATable) {
  const BodyFixture& f = body_fixture();
  const GraspBody& gb = f.grasp_body;
  const body::FullPose start = standing_pose();
  const double rs = 0.04, rc = 0.03, hc = 0.08;
  std::vector<Scenario> scenarios = {
      {"sphere", [=](const Vec3d& p) { return sphere_sdf(p, rs); }, Vec3d::Constant(rs),
       Vec3d(-0.25, -0.35, 1.0)},
      {"cylinder", [=](const Vec3d& p) { return cylinder_sdf(p, rc, hc); }, Vec3d(rc, rc, hc),
       Vec3d(-0.3, -0.4, 1.04)},
      {"small box", [](const Vec3d& p) { return box_sdf(p, Vec3d(0.01, 0.01, 0.03)); },
       Vec3d(0.01, 0.01, 0.03), Vec3d(-0.2, -0.4, 0.99)}};
  // A table top under the objects (column-filled down to the floor, as the scene fields are).
  const double table_top = 0.96;
  const auto table = [&](const Vec3d& p) {
    return box_sdf(p - Vec3d(-0.3, -0.75, 0.5 * table_top), Vec3d(0.4, 0.35, 0.5 * table_top));
  };
  const auto scene = sample_field(table, Vec3d(-1.5, -1.5, -0.2), Vec3d(1.5, 1.5, 2.2), 0.02);

  std::vector<geometry::DistanceField> fields;
  fields.reserve(scenarios.size());
  std::vector<GraspProblem> problems;
  for (const Scenario& s : scenarios) {
    fields.push_back(object_field(s.phi, s.half.maxCoeff()));
    GraspObject obj = make_grasp_object(box_corners(s.half), fields.back(), Mat3d::Identity(),
                                        s.position - Vec3d(0, 0, 0.0));
    problems.emplace_back(gb, default_grasp_inputs(gb, start, obj, &scene), GraspOptions{});
  }
  EXPECT_EQ(problems[0].inputs().grasp_template.kind, GraspKind::power);
  EXPECT_EQ(problems[1].inputs().grasp_template.kind, GraspKind::tripod);
  EXPECT_EQ(problems[2].inputs().grasp_template.kind, GraspKind::pinch);

  GraspSolveOptions options;
  const auto one = solve_grasps(problems, options, 1);
  const auto two = solve_grasps(problems, options, 2);
  for (std::size_t i = 0; i < problems.size(); ++i) {
    SCOPED_TRACE(scenarios[i].name);
    // Identical for 1 and 2 threads.
    EXPECT_TRUE(one[i].solve.x == two[i].solve.x);
    EXPECT_EQ(one[i].solve.iterations, two[i].solve.iterations);
    EXPECT_EQ(one[i].solve.cost_history, two[i].solve.cost_history);

    const GraspSolution& sol = one[i];
    EXPECT_LT(sol.solve.cost, 0.02 * sol.solve.initial_cost);
    EXPECT_TRUE(body::within_limits(sol.pose, 1e-12));
    body::Kinematics kin;
    body::forward_kinematics(f.model, gb.shaped, sol.pose, kin);
    body::RowMatX3d v;
    body::pose_vertices(f.model, gb.shaped, kin, v);
    auto phi = [&](std::uint32_t k) {
      return scenarios[i].phi(Vec3d(v.row(k).transpose()) - scenarios[i].position);
    };
    for (std::uint32_t c : problems[i].contact_vertices()) EXPECT_LT(std::abs(phi(c)), 0.004);
    double deepest = 1.0;
    for (std::uint32_t h : gb.hand_vertices) deepest = std::min(deepest, phi(h));
    EXPECT_GT(deepest, -0.002);
    for (std::uint32_t s : gb.sole_vertices) EXPECT_LT(std::abs(v(s, 2)), 0.005);
    double lowest = 1.0, scene_depth = 1.0;
    for (std::uint32_t c : gb.collision_vertices) {
      lowest = std::min(lowest, v(c, 2));
      scene_depth = std::min(scene_depth, table(v.row(c).transpose()));
    }
    EXPECT_GT(lowest, -0.003);
    EXPECT_GT(scene_depth, -0.01);
    // The palm faces along the approach direction.
    const Vec3d n = kin.world[body::kRightWrist] * gb.palm_normal_rest;
    EXPECT_GT(n.dot(problems[i].inputs().approach), 0.9);
  }
}

}  // namespace

namespace {

TEST(GraspBodyShape, PrecomputedGroupsGiveTheSameBody) {
  // A clip's own betas: the body made with the run's vertex groups equals the one made from
  // scratch, and differs from the default shape's.
  const BodyFixture& f = body_fixture();
  const std::vector<double> betas = {0.8, -0.5};
  const GraspBody a = make_grasp_body(f.model, betas);
  const GraspBody b = make_grasp_body(f.model, f.grasp_body.groups, betas);
  EXPECT_TRUE(a.shaped.vertices == b.shaped.vertices);
  EXPECT_EQ(a.sole_vertices, b.sole_vertices);
  EXPECT_EQ(a.body_vertices, b.body_vertices);
  EXPECT_EQ(a.palm_centre, b.palm_centre);
  ASSERT_EQ(a.capsules.size(), b.capsules.size());
  for (std::size_t i = 0; i < a.capsules.size(); ++i)
    EXPECT_EQ(a.capsules[i].radius, b.capsules[i].radius);
  EXPECT_EQ(a.joint_mass, b.joint_mass);
  EXPECT_FALSE(a.shaped.vertices == f.grasp_body.shaped.vertices);
  EXPECT_NE(a.capsules[0].radius, f.grasp_body.capsules[0].radius);
}

}  // namespace
