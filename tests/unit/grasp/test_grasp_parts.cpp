// Grasp building blocks without the body model: pose parameter map, templates and their
// choice by size, the approach direction, segment distances.
#include <gtest/gtest.h>

#include <random>

#include "mogras/core/error.hpp"
#include "mogras/grasp/grasp_body.hpp"
#include "mogras/grasp/grasp_template.hpp"
#include "mogras/grasp/pose_parameters.hpp"

using namespace mogras;
using namespace mogras::grasp;

namespace {

TEST(PoseParameters, GraspSubsetMapsIntoTheFullLayout) {
  body::FullPose base;
  base.rotations.assign(body::kNumJoints, Vec3d::Zero());
  for (int j = 0; j < body::kNumJoints; ++j) base.rotations[j] = Vec3d(j, -j, 0.5 * j);
  base.transl = Vec3d(1, 2, 3);
  const PoseParameters p = grasp_pose_parameters(base);
  ASSERT_EQ(p.size(), 3 + 3 + 3 * 21 + 3 * 15);
  EXPECT_TRUE(std::is_sorted(p.full_index.begin(), p.full_index.end()));
  for (int k = 0; k < p.size(); ++k) EXPECT_EQ(p.column_of_full[p.full_index[k]], k);
  EXPECT_EQ(p.transl_column(2), 2);
  EXPECT_EQ(p.rotation_column(body::kPelvis, 0), 3);
  EXPECT_EQ(p.rotation_column(body::kJaw, 1), -1);
  EXPECT_EQ(p.rotation_column(body::kLeftHandFirst + 4, 2), -1);
  EXPECT_GE(p.rotation_column(body::kRightHandFirst + 14, 2), 0);

  // free values -> pose -> free values; fixed joints keep the base values.
  Eigen::VectorXd x = p.free_values(base);
  EXPECT_EQ(x[0], 1.0);
  x.setLinSpaced(p.size(), -1.0, 1.0);
  const body::FullPose q = p.pose(x);
  EXPECT_TRUE(p.free_values(q) == x);
  EXPECT_TRUE(q.rotations[body::kJaw] == base.rotations[body::kJaw]);
  EXPECT_TRUE(q.rotations[body::kLeftHandFirst + 3] == base.rotations[body::kLeftHandFirst + 3]);
  const Eigen::VectorXd full = body::to_vector(q);
  for (int k = 0; k < p.size(); ++k) EXPECT_EQ(full[p.full_index[k]], x[k]);

  const std::vector<int> joints = {5, 2, 5};
  const PoseParameters r = make_pose_parameters(base, joints, false);
  EXPECT_EQ(r.size(), 6);
  EXPECT_EQ(r.full_index.front(), body::rotation_param(2, 0));
  EXPECT_EQ(r.transl_column(0), -1);
}

TEST(GraspTemplate, ContactSetsAndChoiceBySize) {
  const GraspTemplate power = make_template(GraspKind::power);
  EXPECT_TRUE(power.palm);
  EXPECT_EQ(std::count(power.fingers.begin(), power.fingers.end(), true), 5);
  const GraspTemplate tripod = make_template(GraspKind::tripod);
  EXPECT_FALSE(tripod.palm);
  EXPECT_TRUE(tripod.fingers[int(body::Finger::thumb)]);
  EXPECT_TRUE(tripod.fingers[int(body::Finger::index)]);
  EXPECT_TRUE(tripod.fingers[int(body::Finger::middle)]);
  EXPECT_EQ(std::count(tripod.fingers.begin(), tripod.fingers.end(), true), 3);
  const GraspTemplate pinch = make_template(GraspKind::pinch);
  EXPECT_EQ(std::count(pinch.fingers.begin(), pinch.fingers.end(), true), 2);
  EXPECT_TRUE(pinch.fingers[int(body::Finger::thumb)] && pinch.fingers[int(body::Finger::index)]);

  auto box = [](double x, double y, double z) {
    Box3d b;
    b.extend(Vec3d::Zero());
    b.extend(Vec3d(x, y, z));
    return b;
  };
  // Width = the middle extent: a long thin pen is pinched, a bottle gets a tripod, a ball
  // a power grasp.
  EXPECT_DOUBLE_EQ(grasp_width(box(0.2, 0.01, 0.012)), 0.012);
  EXPECT_EQ(choose_grasp_kind(box(0.2, 0.01, 0.012)), GraspKind::pinch);
  EXPECT_EQ(choose_grasp_kind(box(0.05, 0.05, 0.2)), GraspKind::tripod);
  EXPECT_EQ(choose_grasp_kind(box(0.09, 0.09, 0.09)), GraspKind::power);
  EXPECT_EQ(choose_grasp_kind(box(0.03, 0.03, 0.03)), GraspKind::pinch);  // inclusive
  TemplateChoiceOptions o;
  o.tripod_max_width = 0.1;
  EXPECT_EQ(choose_grasp_kind(box(0.09, 0.09, 0.09), o), GraspKind::tripod);

  for (GraspKind k : {GraspKind::power, GraspKind::tripod, GraspKind::pinch})
    EXPECT_EQ(parse_grasp_kind(to_string(k)), k);
  try {
    parse_grasp_kind("claw", "grasp.template");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("grasp.template"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("claw"), std::string::npos);
  }
}

TEST(GraspTemplate, HorizontalApproach) {
  const Vec3d a = horizontal_approach(Vec3d(1, 1, 0.9), Vec3d(4, 5, 0.2));
  EXPECT_NEAR((a - Vec3d(0.6, 0.8, 0)).norm(), 0.0, 1e-15);
  EXPECT_TRUE(horizontal_approach(Vec3d(1, 1, 0), Vec3d(1, 1, 3)) == Vec3d::UnitX());
}

TEST(SegmentDistance, MatchesDenseSampling) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1, 1);
  auto rnd = [&] { return Vec3d(u(gen), u(gen), u(gen)); };
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3d p0 = rnd(), q0 = rnd();
    // Some parallel and degenerate segments.
    Vec3d p1 = rnd(), q1 = rnd();
    if (trial % 10 == 1) q1 = q0 + (p1 - p0);
    if (trial % 10 == 2) p1 = p0;
    if (trial % 10 == 3) q1 = q0;
    double s, t;
    const double d = segment_distance(p0, p1, q0, q1, s, t);
    EXPECT_GE(s, 0.0);
    EXPECT_LE(s, 1.0);
    EXPECT_GE(t, 0.0);
    EXPECT_LE(t, 1.0);
    EXPECT_NEAR(d, ((p0 + s * (p1 - p0)) - (q0 + t * (q1 - q0))).norm(), 1e-12);
    double best = 1e9;
    const int n = 400;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; j += 1) {
        const double a = double(i) / n, b = double(j) / n;
        best = std::min(best, ((p0 + a * (p1 - p0)) - (q0 + b * (q1 - q0))).norm());
      }
    EXPECT_LE(d, best + 1e-12);
    EXPECT_GT(d, best - 5e-3);  // the grid's resolution
  }
}

}  // namespace
