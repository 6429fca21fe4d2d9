// Multi-start grasp synthesis on the built-in body: the start list, the postures, the hard
// limits, selection rejecting known-bad candidates (hand far from the object, body inside the
// scene), the hand-only contact re-solve closing a fingertip gap, thread-count independence.
// Checks sharing one synthesis run are grouped (the body takes 2-3 s per process).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "expect_error.hpp"
#include "grasp_fixture.hpp"
#include "mogras/body/joint_limits.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/grasp/grasp_synthesis.hpp"

using namespace mogras;
using namespace mogras::grasp;
using namespace mogras::grasp::testing;

namespace {

// A table (column-filled box) in front of the standing body (which faces -Y), a sphere on
// it; scene SDF and occupancy on a 2 cm grid.
struct TableScene {
  double table_top = 0.9, radius = 0.04;
  Vec3d table_centre = Vec3d(-0.15, -0.75, 0.0), table_half = Vec3d(0.4, 0.3, 0.0);
  Vec3d sphere = Vec3d(-0.2, -0.5, 0.9 + 0.04);
  geometry::VoxelGrid occupancy;
  geometry::DistanceField scene_sdf, object_sdf;
  geometry::TriMesh object_mesh;
  TableScene() {
    occupancy = geometry::VoxelGrid(Vec3d(-1.0, -1.3, -0.1), 0.02, {100, 100, 100});
    for (int k = 0; k < occupancy.nz(); ++k)
      for (int j = 0; j < occupancy.ny(); ++j)
        for (int i = 0; i < occupancy.nx(); ++i) {
          const Vec3d c = occupancy.voxel_center(i, j, k);
          const Vec3d d = (c - table_centre).cwiseAbs();
          if (d.x() < table_half.x() && d.y() < table_half.y() && c.z() < table_top && c.z() > 0)
            occupancy.set(i, j, k, true);
        }
    scene_sdf = geometry::signed_distance_field(occupancy);
    object_sdf = object_field([this](const Vec3d& p) { return sphere_sdf(p, radius); }, radius);
    object_mesh = box_corners(Vec3d::Constant(radius));
  }
  GraspObject object(const Vec3d& at) const {
    return make_grasp_object(object_mesh, object_sdf, Mat3d::Identity(), at);
  }
  SceneFieldsView fields() const { return {&scene_sdf, &occupancy}; }
};

const TableScene& table_scene() {
  static const TableScene* s = new TableScene;
  return *s;
}

void starts_and_postures() {
  const BodyFixture& f = body_fixture();
  const TableScene& ts = table_scene();
  SynthesisOptions o;
  // High object (centre 0.94 m): stand and lean, three approaches each, no top-down.
  auto starts = grasp_starts(ts.object(ts.sphere), o);
  ASSERT_EQ(starts.size(), 6u);
  EXPECT_EQ(starts[0].name(), "stand/+0");
  EXPECT_EQ(starts[1].name(), "stand/-30");
  EXPECT_EQ(starts[5].name(), "lean/+30");
  // Low object (0.3 m): crouch too, and a top-down start per posture.
  starts = grasp_starts(ts.object(Vec3d(0, -0.5, 0.3)), o);
  ASSERT_EQ(starts.size(), 12u);
  EXPECT_EQ(starts[3].name(), "stand/top");
  EXPECT_EQ(starts[11].name(), "crouch/top");
  o.lean = o.crouch = o.top_down = false;
  o.approach_offsets = {0.0};
  EXPECT_EQ(grasp_starts(ts.object(Vec3d(0, -0.5, 0.3)), o).size(), 1u);

  // Postures: within the joint limits, soles on the floor, crouch lowers the pelvis, lean
  // moves the head forward (-Y) and keeps the feet where they were.
  const body::FullPose stand = standing_pose();
  auto joints = [&](const body::FullPose& p) {
    body::Kinematics kin;
    body::forward_kinematics(f.model, f.grasp_body.shaped, p, kin);
    return kin.positions;
  };
  auto lowest_sole = [&](const body::FullPose& p) {
    body::Kinematics kin;
    body::forward_kinematics(f.model, f.grasp_body.shaped, p, kin);
    body::RowMatX3d v;
    body::pose_vertices(f.model, f.grasp_body.shaped, kin, v);
    double z = 1e9;
    for (int s = 0; s < 2; ++s)
      for (std::uint32_t i : f.grasp_body.groups.soles[s]) z = std::min(z, v(i, 2));
    return z;
  };
  const auto j0 = joints(stand);
  const SynthesisOptions def;
  const body::FullPose crouch = posture_pose(f.grasp_body, stand, Posture::crouch, def);
  const body::FullPose lean = posture_pose(f.grasp_body, stand, Posture::lean, def);
  EXPECT_TRUE(body::within_limits(crouch, 1e-12));
  EXPECT_TRUE(body::within_limits(lean, 1e-12));
  EXPECT_NEAR(lowest_sole(crouch), 0.0, 1e-9);
  EXPECT_NEAR(lowest_sole(lean), 0.0, 1e-9);
  const auto jc = joints(crouch), jl = joints(lean);
  EXPECT_LT(jc[body::kPelvis].z(), j0[body::kPelvis].z() - 0.15);
  EXPECT_LT(jl[body::kHead].y(), j0[body::kHead].y() - 0.1);
  EXPECT_LT((jl[body::kLeftAnkle] - j0[body::kLeftAnkle]).norm(), 0.05);
  // Feet stay flat when crouching: the ankle-to-foot joint vector keeps its height change.
  const Vec3d foot0 = j0[body::kLeftFoot] - j0[body::kLeftAnkle];
  const Vec3d footc = jc[body::kLeftFoot] - jc[body::kLeftAnkle];
  EXPECT_NEAR(footc.z(), foot0.z(), 0.01);
}

TEST(GraspSynthesis, HardLimits) {
  eval::GraspMetrics m;
  m.fingertips_in_contact = 4;
  m.palm_contact = true;
  HardLimits l;
  EXPECT_EQ(check_hard_limits(m, l).violations, 0);
  EXPECT_EQ(check_hard_limits(m, l).reason, "");
  EXPECT_EQ(check_hard_limits(m, l).failed, 0u);
  // The floor limits read the floor-surface metrics (the plane's are reported only).
  m.feet_height = 0.04;
  m.floor_penetration = 0.5;
  EXPECT_EQ(check_hard_limits(m, l).violations, 0);
  m.scene_penetration = 0.02;
  m.feet_surface_height = 0.03;
  m.palm_contact = false;
  m.hand_max_depth = 0.0025;
  const LimitCheck c = check_hard_limits(m, l);
  EXPECT_EQ(c.violations, 4);
  EXPECT_NE(c.reason.find("scene penetration 2.00%"), std::string::npos);
  EXPECT_NE(c.reason.find("feet 30.0 mm"), std::string::npos);
  EXPECT_NE(c.reason.find("no palm"), std::string::npos);
  EXPECT_NE(c.reason.find("2.50 mm inside"), std::string::npos);
  EXPECT_EQ(c.failed,
            kLimitScenePenetration | kLimitFeetHeight | kLimitHandContact | kLimitHandDepth);
  m = {};
  m.fingertips_in_contact = 2;
  m.palm_contact = true;
  m.surface_penetration = 2e-4;
  EXPECT_EQ(check_hard_limits(m, l).violations, 2);
  EXPECT_EQ(check_hard_limits(m, l).failed, kLimitFloorPenetration | kLimitHandContact);
  // One vertex below the surface is within the fraction, but 6 mm deep is not.
  m.surface_penetration = 5e-5;
  m.surface_depth = 0.006;
  const LimitCheck d = check_hard_limits(m, l);
  EXPECT_EQ(d.violations, 2);
  EXPECT_EQ(d.failed, kLimitFloorPenetration | kLimitHandContact);
  EXPECT_NE(d.reason.find("foot 6.0 mm below the floor"), std::string::npos);
  m.surface_depth = 0.004;
  EXPECT_EQ(check_hard_limits(m, l).failed, std::uint32_t(kLimitHandContact));
}

void expect_same(const GraspResult& a, const GraspResult& b) {
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  EXPECT_EQ(a.chosen, b.chosen);
  EXPECT_EQ(a.success, b.success);
  EXPECT_TRUE(a.pose.transl == b.pose.transl);
  EXPECT_TRUE(a.pose.rotations == b.pose.rotations);
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].cost, b.candidates[i].cost);
    EXPECT_EQ(a.candidates[i].iterations, b.candidates[i].iterations);
    EXPECT_EQ(a.candidates[i].limits.reason, b.candidates[i].limits.reason);
  }
  EXPECT_EQ(a.contact_vertices, b.contact_vertices);
}

void sphere_on_a_table() {
  const BodyFixture& f = body_fixture();
  const TableScene& ts = table_scene();
  const body::FullPose start = standing_pose();
  SynthesisOptions o;
  o.threads = 1;
  const GraspResult one =
      synthesize_grasp(f.grasp_body, start, ts.object(ts.sphere), ts.fields(), o);
  for (const CandidateDiagnostics& c : one.candidates)
    std::printf(
        "%-10s it %3d cost %.4g -> %.4g gap %.1f -> %.1f mm scene %.2f%% floor %.3f%% "
        "feet %.1f mm tips %d palm %d depth %.2f mm %.2fs %s\n",
        c.start.name().c_str(), c.iterations, c.initial_cost, c.cost, 1e3 * c.gap_before,
        1e3 * c.gap_after, 100 * c.limits.scene_penetration, 100 * c.limits.floor_penetration,
        1e3 * c.limits.feet_height, c.limits.fingertips, int(c.limits.palm),
        1e3 * c.limits.hand_depth, c.seconds, c.limits.reason.c_str());
  std::printf("chosen %d success %d %.2fs\n", one.chosen, int(one.success), one.seconds);
  ASSERT_TRUE(one.success);
  const CandidateDiagnostics& chosen = one.candidates[one.chosen];
  EXPECT_TRUE(chosen.accepted);
  for (const CandidateDiagnostics& c : one.candidates) {
    // Accepted iff the recorded limit values meet every limit, and the chosen one has the
    // lowest cost among the accepted.
    EXPECT_EQ(c.accepted, check_hard_limits(
                              [&] {
                                eval::GraspMetrics m;
                                m.scene_penetration = c.limits.scene_penetration;
                                m.floor_penetration = c.limits.floor_penetration;
                                m.feet_height = c.limits.feet_height;
                                m.hand_max_depth = c.limits.hand_depth;
                                m.fingertips_in_contact = c.limits.fingertips;
                                m.palm_contact = c.limits.palm;
                                return m;
                              }(),
                              o.limits)
                                  .violations == 0);
    if (c.accepted) {
      EXPECT_GE(c.cost, chosen.cost);
    }
  }
  EXPECT_LE(one.metrics.scene_penetration, o.limits.max_scene_penetration);
  EXPECT_GE(one.metrics.fingertips_in_contact, 3);
  EXPECT_TRUE(one.metrics.palm_contact);
  EXPECT_LE(one.metrics.hand_max_depth, 0.002);
  EXPECT_FALSE(one.contact_vertices.empty());
  EXPECT_TRUE(body::within_limits(one.pose, 1e-9));

  o.threads = 2;
  const GraspResult two =
      synthesize_grasp(f.grasp_body, start, ts.object(ts.sphere), ts.fields(), o);
  expect_same(one, two);
}

void rejects_known_bad_candidates() {
  const BodyFixture& f = body_fixture();
  const TableScene& ts = table_scene();
  const body::FullPose start = standing_pose();
  SynthesisOptions o;
  o.lean = false;
  o.approach_offsets = {0.0};
  o.solve.lm.max_iterations = 20;
  o.solve.pregrasp_lm.max_iterations = 10;
  // Hand far away: the object is 3 m away; nothing can touch it.
  const GraspResult far =
      synthesize_grasp(f.grasp_body, start, ts.object(Vec3d(0, -3.0, 0.9)), ts.fields(), o);
  EXPECT_FALSE(far.success);
  for (const CandidateDiagnostics& c : far.candidates) {
    EXPECT_FALSE(c.accepted);
    EXPECT_NE(c.limits.reason.find("hand not in contact"), std::string::npos);
  }
  // Body inside the scene: an occupancy grid filled everywhere above the floor.
  geometry::VoxelGrid full(Vec3d(-1.5, -1.5, 0.0), 0.05, {60, 60, 50});
  for (std::uint8_t& b : full.data()) b = 1;
  SceneFieldsView inside{nullptr, &full};
  const GraspResult bad = synthesize_grasp(f.grasp_body, start, ts.object(ts.sphere), inside, o);
  EXPECT_FALSE(bad.success);
  for (const CandidateDiagnostics& c : bad.candidates) {
    EXPECT_GT(c.limits.scene_penetration, 0.9);
    EXPECT_NE(c.limits.reason.find("scene penetration"), std::string::npos);
    EXPECT_FALSE(c.contact_resolved);  // body limits fail: no hand re-solve
  }
}

void hand_resolve_closes_a_gap() {
  const BodyFixture& f = body_fixture();
  const GraspBody& gb = f.grasp_body;
  const TableScene& ts = table_scene();
  const body::FullPose start = standing_pose();
  SynthesisOptions o;
  o.lean = false;
  o.approach_offsets = {0.0};
  o.contact_check = false;
  const GraspObject obj = ts.object(ts.sphere);
  const GraspResult r = synthesize_grasp(gb, start, obj, ts.fields(), o);
  // Open the fingers: every right-hand joint back to zero (flat hand) in the grasp pose.
  body::FullPose open = r.pose;
  for (int j = body::kRightHandJoints.begin; j < body::kRightHandJoints.end; ++j)
    open.rotations[j].setZero();
  GraspInputs in = default_grasp_inputs(gb, open, obj, &ts.scene_sdf, o.choice);
  in.prior = r.pose;
  GraspProblem inner(gb, in, o.grasp);
  HandOnlyProblem hand(inner);
  EXPECT_EQ(hand.num_parameters(), 48);
  // The hand Jacobian is the inner one restricted to the hand columns.
  {
    const Eigen::VectorXd x = hand.initial_point();
    JacobianRows J, Ji;
    Eigen::VectorXd rh, ri;
    hand.evaluate(x, rh, &J);
    inner.evaluate(hand.inner_point(x), ri, &Ji);
    EXPECT_TRUE(rh == ri);
    const Eigen::MatrixXd A = J.dense(), B = Ji.dense();
    Eigen::VectorXd lo, hi;
    hand.bounds(lo, hi);
    EXPECT_EQ(lo.size(), 48);
    int k = 0;
    for (int col = 0; col < B.cols(); ++col) {
      const int j = inner.parameters().full_index[col];
      const int joint = (j - 3) / 3;
      if (j >= 3 && (joint == body::kRightWrist || joint >= body::kRightHandJoints.begin)) {
        EXPECT_TRUE(A.col(k) == B.col(col));
        ++k;
      }
    }
    EXPECT_EQ(k, 48);
  }
  eval::PlacedObject placed{obj.sdf, nullptr, obj.rotation, obj.translation};
  auto gap = [&](const body::FullPose& p) {
    body::Kinematics kin;
    body::forward_kinematics(f.model, gb.shaped, p, kin);
    body::RowMatX3d v;
    body::pose_vertices(f.model, gb.shaped, kin, v);
    const auto m = eval::grasp_metrics(v, gb.groups, placed, nullptr);
    double g = 0;
    for (int fi = 0; fi < 5; ++fi)
      if (in.grasp_template.fingers[fi]) g = std::max(g, m.fingertip_distance[fi]);
    return g;
  };
  const double before = gap(open);
  LmOptions lm;
  lm.max_iterations = 40;
  const LmResult res = solve_lm(hand, lm);
  const body::FullPose closed = inner.parameters().pose(hand.inner_point(res.x));
  const double after = gap(closed);
  std::printf("gap %.2f mm -> %.2f mm (%d iterations)\n", 1e3 * before, 1e3 * after,
              res.iterations);
  EXPECT_GT(before, 0.01);
  EXPECT_LT(after, 0.005);
  // The body did not move.
  EXPECT_TRUE(closed.transl == open.transl);
  for (int j = 0; j < body::kNumJoints; ++j)
    if (j != body::kRightWrist && j < body::kRightHandJoints.begin) {
      EXPECT_TRUE(closed.rotations[j] == open.rotations[j]);
    }
}

// Grouped: each ctest process builds the body once (2-3 s).
TEST(GraspSynthesis, StartsPosturesSelectionAndThreads) {
  starts_and_postures();
  sphere_on_a_table();
}

TEST(GraspSynthesis, RejectsBadCandidatesAndReSolvesTheHand) {
  rejects_known_bad_candidates();
  hand_resolve_closes_a_gap();
}

}  // namespace

// The options validator: the defaults and the edges of each bound pass; just outside a bound,
// or NaN, is a ConfigError naming the option.
TEST(GraspSynthesis, OptionsAreValidated) {
  const SynthesisOptions defaults;
  EXPECT_NO_THROW(validate(defaults));
  auto refused = [](const char* key, auto&& edit) {
    mogras::test::expect_option_refused<SynthesisOptions>(edit, key);
  };
  SynthesisOptions edge;
  edge.limits.max_scene_penetration = 1.0;
  edge.limits.max_floor_penetration = 0.0;
  edge.limits.min_fingertips = 5;
  edge.approach_offsets = {-kPi, kPi};
  edge.solve.lm.max_iterations = 1;
  EXPECT_NO_THROW(validate(edge));
  refused("limits.max_scene_penetration", [](auto& o) { o.limits.max_scene_penetration = 1.01; });
  refused("limits.max_floor_penetration", [](auto& o) { o.limits.max_floor_penetration = -1e-9; });
  refused("limits.max_feet_height", [](auto& o) { o.limits.max_feet_height = std::nan(""); });
  refused("limits.min_fingertips", [](auto& o) { o.limits.min_fingertips = 6; });
  refused("limits.max_hand_depth", [](auto& o) { o.limits.max_hand_depth = -0.001; });
  refused("approach_offsets", [](auto& o) { o.approach_offsets = {0.0, 3.2}; });
  refused("solve.lm.max_iterations", [](auto& o) { o.solve.lm.max_iterations = 0; });
  refused("solver.max_iterations", [](auto& o) { o.solver.max_iterations = 0; });
  refused("grasp.hinge_width", [](auto& o) { o.grasp.hinge_width = 0.0; });
  refused("grasp.weights.contact", [](auto& o) { o.grasp.weights.contact = -1.0; });
  refused("metrics.contact_distance", [](auto& o) { o.metrics.contact_distance = 0.0; });
}
