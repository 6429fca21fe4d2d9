// Vertex groups of the built-in body: each group is where its name says, at the rest pose.
#include <gtest/gtest.h>

#include <algorithm>

#include "mogras/body/rest_pose.hpp"
#include "mogras/body/skin.hpp"
#include "mogras/body/vertex_groups.hpp"

#include "builtin_body.hpp"

using namespace mogras;
using namespace mogras::body;

namespace {

struct Fixture {
  const BodyModel& model;  // test_support::builtin_body()
  RestPose rest;
  const VertexGroups& groups;
};

const Fixture& fixture() {
  static const Fixture f{test_support::builtin_body().model, rest_pose(RestShape{}),
                         test_support::builtin_body().groups};
  return f;
}

Vec3d P(const BodyModel& m, std::uint32_t v) {
  return m.v_template.row(v).transpose();
}
Vec3d J(const BodyModel& m, int j) {
  return (m.J_regressor.row(j) * m.v_template).transpose();
}

bool sorted_unique(const VertexList& l) {
  return std::adjacent_find(l.begin(), l.end(), std::greater_equal<>()) == l.end();
}

}  // namespace

TEST(VertexGroups, HandsPalmsAndFingertips) {
  const auto& f = fixture();
  const auto& m = f.model;
  const auto n = rest_vertex_normals(m);
  for (int s = 0; s < 2; ++s) {
    const Side side = static_cast<Side>(s);
    const double sign = side == Side::left ? 1.0 : -1.0;  // left at +X
    const double elbow_x = J(m, side == Side::left ? kLeftElbow : kRightElbow).x();
    const double wrist_x = J(m, wrist_joint(side)).x();
    ASSERT_GT(f.groups.hand[s].size(), 500u) << "a hand with fingers needs many vertices";
    EXPECT_TRUE(sorted_unique(f.groups.hand[s]));
    for (auto v : f.groups.hand[s]) EXPECT_GT(sign * P(m, v).x(), sign * elbow_x);
    ASSERT_FALSE(f.groups.palm[s].empty());
    for (auto v : f.groups.palm[s]) {
      EXPECT_TRUE(std::binary_search(f.groups.hand[s].begin(), f.groups.hand[s].end(), v));
      EXPECT_GT(sign * P(m, v).x(), sign * wrist_x);
      EXPECT_LT(n[v].y(), -0.5);  // palms face down in the T-pose
    }
    for (int fi = 0; fi < 5; ++fi) {
      const auto& tips = f.groups.fingertips[s][fi];
      ASSERT_FALSE(tips.empty());
      Vec3d c = Vec3d::Zero();
      for (auto v : tips) c += P(m, v);
      c /= static_cast<double>(tips.size());
      // The tip region is near the anatomical fingertip of the rest pose.
      EXPECT_LT((c - f.rest.fingertips[s][fi]).norm(), 0.02) << "side " << s << " finger " << fi;
      const auto contact = f.groups.fingertip_contact[s][fi];
      EXPECT_TRUE(std::binary_search(tips.begin(), tips.end(), contact));
      if (static_cast<Finger>(fi) != Finger::thumb) {
        EXPECT_LT(n[contact].y(), -0.5);
      }
    }
  }
  // Left and right are mirror images.
  EXPECT_EQ(f.groups.hand[0].size(), f.groups.hand[1].size());
  EXPECT_EQ(f.groups.palm[0].size(), f.groups.palm[1].size());
}

TEST(VertexGroups, SolesFeetHeadAndGaze) {
  const auto& f = fixture();
  const auto& m = f.model;
  for (int s = 0; s < 2; ++s) {
    ASSERT_GT(f.groups.soles[s].size(), 20u);
    for (auto v : f.groups.soles[s]) EXPECT_LT(P(m, v).y(), f.rest.floor_y + 0.015);
    const double knee_y = J(m, s == 0 ? kLeftKnee : kRightKnee).y();
    for (auto v : f.groups.feet_lower_legs[s]) EXPECT_LT(P(m, v).y(), knee_y + 0.12);
    for (auto v : f.groups.soles[s])
      EXPECT_TRUE(std::binary_search(f.groups.feet_lower_legs[s].begin(),
                                     f.groups.feet_lower_legs[s].end(), v));
  }
  const double neck_y = J(m, kNeck).y();
  ASSERT_GT(f.groups.head.size(), 100u);
  for (auto v : f.groups.head) EXPECT_GT(P(m, v).y(), neck_y - 0.02);
  EXPECT_LT((f.groups.gaze_origin_rest - 0.5 * (J(m, kLeftEye) + J(m, kRightEye))).norm(), 1e-12);
  EXPECT_EQ(f.groups.gaze_joint, kHead);
}

TEST(VertexGroups, CollisionSubsetCoversTheBody) {
  const auto& f = fixture();
  const auto& m = f.model;
  const auto& c = f.groups.collision;
  EXPECT_EQ(c.size(), 1000u);
  EXPECT_TRUE(sorted_unique(c));
  // Every vertex has a collision vertex nearby (farthest-point sampling spreads them).
  double worst = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    double best = 1e9;
    for (auto k : c) best = std::min(best, (P(m, static_cast<std::uint32_t>(v)) - P(m, k)).norm());
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 0.06);
  // Deterministic.
  EXPECT_EQ(make_vertex_groups(m).collision, c);
}
