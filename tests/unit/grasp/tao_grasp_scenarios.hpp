#pragma once
// Grasp problems for comparing the solver backends (test_tao, bench_solvers): the built-in
// body standing at the origin, a table, and analytic objects (sphere, cylinder, small box) on
// the table at several positions; plus the grasp checks of test_grasp_problem (contact
// distance, hand and body penetration, soles on the floor, joint limits) for a solution.
#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "grasp_fixture.hpp"
#include "mogras/body/joint_limits.hpp"
#include "mogras/grasp/grasp_problem.hpp"
#include "mogras/grasp/levenberg_marquardt.hpp"

namespace mogras::grasp::testing {

struct SolverScenario {
  std::string name;
  std::function<double(const Vec3d&)> phi;  // object frame
  Vec3d half;                               // bounding half extents
  Vec3d position;                           // world
};

/// What the hard limits of a grasp look like after a solve.
struct GraspChecks {
  double bound_violation = 0.0;   ///< max over parameters of (lower - x, x - upper), >= 0
  double contact_distance = 0.0;  ///< max |phi_object| at the template's contact vertices
  double hand_depth = 0.0;        ///< deepest hand vertex inside the object (>= 0)
  double sole_height = 0.0;       ///< max |z| of a sole sample
  double floor_depth = 0.0;       ///< deepest collision vertex below z = 0 (>= 0)
  double scene_depth = 0.0;       ///< deepest collision vertex inside the table (>= 0)
  bool within_joint_limits = true;
};

/// The table every scenario stands next to (column-filled to the floor).
inline double table_sdf(const Vec3d& p) {
  constexpr double top = 0.96;
  return box_sdf(p - Vec3d(-0.3, -0.75, 0.5 * top), Vec3d(0.4, 0.35, 0.5 * top));
}

/// A batch of `count` grasp problems: the three objects of test_grasp_problem, cycling, each at
/// a position shifted along the table edge by 4 cm per round.
class SolverScenarios {
 public:
  explicit SolverScenarios(int count)
      : scene_(sample_field(table_sdf, Vec3d(-1.5, -1.5, -0.2), Vec3d(1.5, 1.5, 2.2), 0.02)) {
    const BodyFixture& f = body_fixture();
    const body::FullPose start = standing_pose();
    const double rs = 0.04, rc = 0.03, hc = 0.08;
    const std::vector<SolverScenario> base = {
        {"sphere", [=](const Vec3d& p) { return sphere_sdf(p, rs); }, Vec3d::Constant(rs),
         Vec3d(-0.25, -0.35, 1.0)},
        {"cylinder", [=](const Vec3d& p) { return cylinder_sdf(p, rc, hc); }, Vec3d(rc, rc, hc),
         Vec3d(-0.3, -0.4, 1.04)},
        {"small box", [](const Vec3d& p) { return box_sdf(p, Vec3d(0.01, 0.01, 0.03)); },
         Vec3d(0.01, 0.01, 0.03), Vec3d(-0.2, -0.4, 0.99)}};
    for (int i = 0; i < count; ++i) {
      SolverScenario s = base[i % 3];
      s.position.x() += 0.04 * (i / 3);
      s.name += " +" + std::to_string(4 * (i / 3)) + "cm";
      fields_.push_back(object_field(s.phi, s.half.maxCoeff()));
      const GraspObject obj =
          make_grasp_object(box_corners(s.half), fields_.back(), Mat3d::Identity(), s.position);
      problems_.emplace_back(f.grasp_body, default_grasp_inputs(f.grasp_body, start, obj, &scene_),
                             GraspOptions{});
      scenarios_.push_back(s);
    }
    for (GraspProblem& p : problems_) pointers_.push_back(&p);
  }

  std::deque<GraspProblem>& problems() { return problems_; }
  const std::vector<LeastSquaresProblem*>& pointers() const { return pointers_; }
  const SolverScenario& scenario(int i) const { return scenarios_[i]; }

  GraspChecks check(int i, const Eigen::VectorXd& x) {
    const BodyFixture& f = body_fixture();
    const GraspBody& gb = f.grasp_body;
    GraspProblem& problem = problems_[i];
    const SolverScenario& s = scenarios_[i];
    GraspChecks c;
    Eigen::VectorXd lo, hi;
    problem.bounds(lo, hi);
    for (int j = 0; j < x.size(); ++j)
      c.bound_violation = std::max({c.bound_violation, lo[j] - x[j], x[j] - hi[j]});
    const body::FullPose pose = problem.parameters().pose(x);
    c.within_joint_limits = body::within_limits(pose, 1e-12);
    body::Kinematics kin;
    body::forward_kinematics(f.model, gb.shaped, pose, kin);
    body::RowMatX3d v;
    body::pose_vertices(f.model, gb.shaped, kin, v);
    const auto phi = [&](std::uint32_t k) {
      return s.phi(Vec3d(v.row(k).transpose()) - s.position);
    };
    for (std::uint32_t k : problem.contact_vertices())
      c.contact_distance = std::max(c.contact_distance, std::abs(phi(k)));
    for (std::uint32_t k : gb.hand_vertices) c.hand_depth = std::max(c.hand_depth, -phi(k));
    for (std::uint32_t k : gb.sole_vertices)
      c.sole_height = std::max(c.sole_height, std::abs(v(k, 2)));
    for (std::uint32_t k : gb.collision_vertices) {
      c.floor_depth = std::max(c.floor_depth, -v(k, 2));
      c.scene_depth = std::max(c.scene_depth, -table_sdf(v.row(k).transpose()));
    }
    return c;
  }

 private:
  geometry::DistanceField scene_;
  std::deque<geometry::DistanceField> fields_;  // stable addresses
  std::deque<GraspProblem> problems_;
  std::vector<SolverScenario> scenarios_;
  std::vector<LeastSquaresProblem*> pointers_;
};

}  // namespace mogras::grasp::testing
