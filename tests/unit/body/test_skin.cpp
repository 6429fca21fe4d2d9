// The built-in skin: topology and geometry checked with CGAL, anatomy checked against the
// rest joints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <set>

#include "mogras/body/rest_pose.hpp"
#include "mogras/body/skeleton.hpp"
#include "mogras/body/skin.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/geometry/mesh_predicates.hpp"

#include "builtin_body.hpp"

namespace mogras::body {
namespace {

struct Fixture {
  RestShape shape;
  RestPose rest;
  SkinStats stats;
  geometry::TriMesh mesh;
  Fixture() : rest(rest_pose(shape)), mesh(make_skin(rest, shape, {}, &stats)) {}
};
const Fixture& fixture() {
  static const Fixture f;
  return f;
}

Vec3d vtx(const geometry::TriMesh& m, std::size_t i) {
  return m.vertices[i].cast<double>();
}

void mesh_ClosedManifoldWithoutSelfIntersections() {
  const auto& f = fixture();
  std::printf(
      "skin: %zu vertices, %zu faces, %.3f s (march %.3f s, simplify %.3f s; grid %zu points, %zu "
      "evaluated, raw half "
      "mesh %zu vertices)\n",
      f.mesh.num_vertices(), f.mesh.num_faces(), f.stats.seconds, f.stats.march_seconds,
      f.stats.simplify_seconds, f.stats.grid_points, f.stats.evaluated_points,
      f.stats.raw_vertices);
  const geometry::MeshPredicates pred(f.mesh, "skin");
  const auto& s = pred.stats();
  EXPECT_EQ(s.border_edges, 0u);
  EXPECT_EQ(s.nonmanifold_edges, 0u);
  EXPECT_EQ(s.misoriented_edges, 0u);
  EXPECT_EQ(s.degenerate_faces, 0u);
  EXPECT_TRUE(pred.is_closed());
  ASSERT_TRUE(pred.is_manifold());
  EXPECT_FALSE(pred.has_self_intersections());
  // One connected closed surface of genus 0: V - E + F = 2.
  EXPECT_EQ(long(f.mesh.num_vertices()) - long(s.edges) + long(f.mesh.num_faces()), 2);
}

void mesh_VertexCount() {
  // (Build time is measured by bench_body / docs/performance.md, not asserted here.)
  const auto& f = fixture();
  EXPECT_GE(f.mesh.num_vertices(), 8000u);
  EXPECT_LE(f.mesh.num_vertices(), 12000u);
  EXPECT_EQ(f.stats.retries, 0);
}

void mesh_VolumeOfAnAdult() {
  // Body density ~1.01-1.07 kg/l (Siri 1956; Durnin & Womersley 1974): 60-100 kg adults of
  // 1.70 m enclose about 0.055-0.10 m^3.
  const auto& f = fixture();
  const geometry::MeshPredicates pred(f.mesh, "skin");
  const double vol = pred.volume();
  std::printf("skin volume %.4f m^3, area %.3f m^2\n", vol, geometry::surface_area(f.mesh));
  EXPECT_GT(vol, 0.055);
  EXPECT_LT(vol, 0.10);
  // Du Bois body surface area for 1.70 m, 65-75 kg: 1.75-1.86 m^2 (broad bounds).
  EXPECT_GT(geometry::surface_area(f.mesh), 1.4);
  EXPECT_LT(geometry::surface_area(f.mesh), 2.2);
}

void mesh_ExtremesMatchTheRestPose() {
  const auto& f = fixture();
  const Box3d b = f.mesh.bounds();
  EXPECT_NEAR(b.lo.y(), f.rest.floor_y, 1e-4);        // soles on the floor
  EXPECT_NEAR(b.hi.y(), f.rest.head_top.y(), 0.005);  // stature
  const double span = b.hi.x() - b.lo.x();            // fingertip to fingertip
  EXPECT_NEAR(span, f.shape.arm_span_ratio * f.shape.stature, 0.01);
  // Every fingertip point lies on the skin.
  const geometry::MeshPredicates pred(f.mesh, "skin");
  for (int s = 0; s < 2; ++s)
    for (int k = 0; k < 5; ++k)
      EXPECT_LT(std::sqrt(pred.squared_distance(f.rest.fingertips[std::size_t(s)][std::size_t(k)])),
                0.003)
          << "side " << s << " finger " << k;
  // Every joint is inside the body, except none (the eyes sit inside the head).
  for (int j = 0; j < kNumJoints; ++j)
    EXPECT_EQ(pred.side(f.rest.joints[std::size_t(j)]), -1) << joint_name(j);
}

void mesh_FlatSoles() {
  const auto& f = fixture();
  for (int s = 0; s < 2; ++s) {
    // Vertices under the foot (between heel and toe tip, within 6 cm of the foot's axis) and
    // below 1 cm: the sole. It must be a sizeable patch, all of it on the floor.
    const Vec3d heel = f.rest.heels[std::size_t(s)], toe = f.rest.toe_tips[std::size_t(s)];
    int on_floor = 0, low = 0;
    double zmin = 1e9, zmax = -1e9;
    for (std::size_t i = 0; i < f.mesh.num_vertices(); ++i) {
      const Vec3d p = vtx(f.mesh, i);
      if (std::abs(p.x() - heel.x()) > 0.06 || p.z() < heel.z() - 0.01 || p.z() > toe.z() + 0.01)
        continue;
      if (p.y() > f.rest.floor_y + 0.01) continue;
      ++low;
      if (std::abs(p.y() - f.rest.floor_y) < 1e-4) {
        ++on_floor;
        zmin = std::min(zmin, p.z());
        zmax = std::max(zmax, p.z());
      }
    }
    EXPECT_GE(on_floor, 20) << "side " << s;
    EXPECT_GT(zmax - zmin, 0.6 * (toe.z() - heel.z())) << "sole spans heel to ball";
    EXPECT_GE(low, on_floor);
  }
}

/// Closed loops of the mesh cut by the plane n.x = d (only the cut segments with both ends
/// within `radius` of `center` are kept).
int count_loops(const geometry::TriMesh& m, const Vec3d& n, double d, const Vec3d& center,
                double radius) {
  // Nodes are mesh edges crossing the plane; each crossing face links two of them.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> node;
  std::vector<std::pair<int, int>> links;
  const auto side = [&](std::uint32_t v) { return n.dot(vtx(m, v)) - d >= 0; };
  const auto crossing = [&](std::uint32_t a, std::uint32_t b) {
    const double fa = n.dot(vtx(m, a)) - d, fb = n.dot(vtx(m, b)) - d;
    return Vec3d(vtx(m, a) + fa / (fa - fb) * (vtx(m, b) - vtx(m, a)));
  };
  const auto node_of = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    auto [it, ins] = node.try_emplace({key.first, key.second}, int(node.size()));
    return it->second;
  };
  for (const Face& f : m.faces) {
    std::vector<int> ends;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = f[std::size_t(k)], b = f[std::size_t((k + 1) % 3)];
      if (side(a) != side(b) && (crossing(a, b) - center).norm() < radius)
        ends.push_back(node_of(a, b));
    }
    if (ends.size() == 2) links.emplace_back(ends[0], ends[1]);
  }
  std::vector<int> parent(node.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int x) {
    while (parent[std::size_t(x)] != x)
      x = parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
    return x;
  };
  std::vector<int> degree(node.size(), 0);
  for (auto [a, b] : links) {
    parent[std::size_t(find(a))] = find(b);
    ++degree[std::size_t(a)], ++degree[std::size_t(b)];
  }
  for (int dgr : degree) EXPECT_EQ(dgr, 2) << "an open cut: a loop left the search radius";
  std::set<int> roots;
  for (std::size_t i = 0; i < node.size(); ++i) roots.insert(find(int(i)));
  return int(roots.size());
}

void mesh_FiveSeparateFingersPerHand() {
  const auto& f = fixture();
  for (int s = 0; s < 2; ++s) {
    const Side side = Side(s);
    const double sx = s == 0 ? 1.0 : -1.0;
    // A plane across the four fingers' proximal phalanges (beyond the longest MCP, before
    // the shortest PIP).
    double x_mcp = 0, x_pip = 1e9;
    for (int k = 0; k < 4; ++k) {
      x_mcp =
          std::max(x_mcp, sx * f.rest.joints[std::size_t(finger_joint(side, Finger(k), 0))].x());
      x_pip =
          std::min(x_pip, sx * f.rest.joints[std::size_t(finger_joint(side, Finger(k), 1))].x());
    }
    const double xc = 0.5 * (x_mcp + x_pip);
    const Vec3d wrist = f.rest.joints[std::size_t(wrist_joint(side))];
    EXPECT_EQ(count_loops(f.mesh, Vec3d(sx, 0, 0), xc, Vec3d(sx * xc, wrist.y(), wrist.z()), 0.08),
              4)
        << "side " << s;
    // The thumb: a plane across its proximal phalanx, perpendicular to it.
    const Vec3d t2 = f.rest.joints[std::size_t(finger_joint(side, Finger::thumb, 1))];
    const Vec3d t3 = f.rest.joints[std::size_t(finger_joint(side, Finger::thumb, 2))];
    const Vec3d mid = 0.5 * (t2 + t3), n = (t3 - t2).normalized();
    EXPECT_EQ(count_loops(f.mesh, n, n.dot(mid), mid, 0.025), 1) << "side " << s;
  }
}

void mesh_MirrorSymmetric() {
  const auto& f = fixture();
  std::map<std::array<float, 3>, int> set;
  for (const auto& v : f.mesh.vertices) set[{v.x(), v.y(), v.z()}]++;
  for (const auto& v : f.mesh.vertices) EXPECT_EQ(set.count({-v.x(), v.y(), v.z()}), 1u);
}

const BodyModel& model() {
  return test_support::builtin_body().model;
}

void model_Skin_Deterministic() {
  // make_builtin_body builds the default skin again: the same bytes.
  const auto& f = fixture();
  const BodyModel& m = model();
  ASSERT_EQ(std::size_t(m.num_vertices()), f.mesh.num_vertices());
  ASSERT_EQ(m.faces.size(), f.mesh.faces.size());
  for (std::size_t v = 0; v < f.mesh.num_vertices(); ++v)
    ASSERT_EQ(Vec3d(m.v_template.row(Eigen::Index(v)).transpose()), vtx(f.mesh, v)) << v;
  EXPECT_EQ(std::memcmp(m.faces.data(), f.mesh.faces.data(), f.mesh.faces.size() * sizeof(Face)),
            0);
}

void model_SkinWeights_PartitionOfUnity() {
  const BodyModel& m = model();
  ASSERT_EQ(m.weights.rows(), m.num_vertices());
  ASSERT_EQ(m.weights.cols(), kNumJoints);
  for (Eigen::Index v = 0; v < m.weights.rows(); ++v) {
    EXPECT_NEAR(m.weights.row(v).sum(), 1.0, 1e-12);
    EXPECT_GE(m.weights.row(v).minCoeff(), 0.0);
    EXPECT_LE((m.weights.row(v).array() > 0).count(), 4);
  }
  for (int j : {int(kJaw), int(kLeftEye), int(kRightEye)}) EXPECT_EQ(m.weights.col(j).sum(), 0.0);
  // Every weighted joint drives some skin.
  for (int j = 0; j < kNumJoints; ++j)
    if (j != kJaw && j != kLeftEye && j != kRightEye) {
      // (the short trunk bones share the thick trunk with their neighbours)
      const bool trunk = j == kPelvis || j == kSpine1 || j == kSpine2 || j == kSpine3 || j == kNeck;
      EXPECT_GT(m.weights.col(j).maxCoeff(), trunk ? 0.35 : 0.5) << joint_name(j);
    }
}

void model_SkinWeights_MainJointIsNearAndAnatomical() {
  const auto& f = fixture();
  const BodyModel& m = model();
  const auto bones = rest_bones(f.rest);
  const auto seg = [](const Vec3d& p, const Bone& b) { return b.distance(p); };
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
    const Vec3d p = m.v_template.row(v).transpose();
    int main = 0;
    m.weights.row(v).maxCoeff(&main);
    double dmin = 1e9;
    for (const Bone& b : bones)
      if (b.weighted) dmin = std::min(dmin, seg(p, b));
    EXPECT_LT(seg(p, bones[std::size_t(main)]), dmin + 0.03) << v;
    EXPECT_LT(seg(p, bones[std::size_t(main)]), 0.2) << v;
  }
  const auto nearest = [&](const Vec3d& q) {
    Eigen::Index best = 0;
    (m.v_template.rowwise() - q.transpose()).rowwise().squaredNorm().minCoeff(&best);
    return best;
  };
  for (int s = 0; s < 2; ++s)
    for (int k = 0; k < 5; ++k) {
      const int j = finger_joint(Side(s), Finger(k), 2);
      EXPECT_GT(m.weights(nearest(f.rest.fingertips[std::size_t(s)][std::size_t(k)]), j), 0.8)
          << joint_name(j);
    }
  EXPECT_GT(m.weights(nearest(f.rest.head_top), kHead), 0.8);
  for (int s = 0; s < 2; ++s) {
    const Eigen::Index heel = nearest(f.rest.heels[std::size_t(s)]);
    EXPECT_GT(m.weights(heel, s == 0 ? kLeftAnkle : kRightAnkle), 0.5);
    const Eigen::Index toe = nearest(f.rest.toe_tips[std::size_t(s)]);
    EXPECT_GT(m.weights(toe, s == 0 ? kLeftFoot : kRightFoot), 0.5);
  }
}

void model_SkinWeights_RigidSoles() {
  // Low foot vertices carry no knee weight (planted soles do not follow the shin), and the
  // knee weight returns gradually above them.
  const auto& f = fixture();
  const BodyModel& m = model();
  const SkinWeightOptions o;
  int low = 0, ramp = 0;
  for (int s = 0; s < 2; ++s) {
    const int knee = s == 0 ? kLeftKnee : kRightKnee, ankle = s == 0 ? kLeftAnkle : kRightAnkle,
              foot = s == 0 ? kLeftFoot : kRightFoot;
    const double ankle_h = f.rest.joints[std::size_t(ankle)].y() - f.rest.floor_y;
    for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
      if (m.weights(v, ankle) + m.weights(v, foot) <= 0) continue;
      const double h = (m.v_template(v, 1) - f.rest.floor_y) / ankle_h;
      if (h < o.sole_rigid_low) {
        ++low;
        EXPECT_EQ(m.weights(v, knee), 0.0) << v;
      } else if (h < o.sole_rigid_high && m.weights(v, knee) > 0) {
        ++ramp;
      }
    }
  }
  EXPECT_GT(low, 200);  // the soles and the lower foot of both sides
  EXPECT_GT(ramp, 10);  // the knee weight returns by the ankle
}

void model_SkinWeights_NoLeakAcrossLimbs() {
  // Every weight of a vertex is on a joint at most max_tree_distance tree edges from its
  // heaviest one (edges counted here from the parents); so swinging the left leg leaves the
  // right foot exactly where it was (before the rule a right sole vertex carried 0.5 % of the
  // left ankle and slid while that foot swung).
  const BodyModel& m = model();
  const SkinWeightOptions o;
  const auto& parent = joint_parents();
  const auto depth = [&](int j) {
    int d = 0;
    for (; parent[std::size_t(j)] >= 0; j = parent[std::size_t(j)]) ++d;
    return d;
  };
  const auto edges = [&](int a, int b) {
    int n = 0;
    while (a != b) {
      if (depth(a) >= depth(b))
        a = parent[std::size_t(a)];
      else
        b = parent[std::size_t(b)];
      ++n;
    }
    return n;
  };
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
    Eigen::Index top = 0;
    m.weights.row(v).maxCoeff(&top);
    for (int j = 0; j < kNumJoints; ++j)
      if (m.weights(v, j) > 0) {
        ASSERT_LE(edges(int(top), j), o.max_tree_distance) << v << " " << j;
      }
  }
  BodyPose pose;
  pose.body[kLeftHip - 1] = Vec3d(-0.6, 0.1, 0.2);
  pose.body[kLeftKnee - 1] = Vec3d(0.8, 0, 0);
  pose.body[kLeftAnkle - 1] = Vec3d(0.3, 0, 0);
  const RowMatX3d posed = pose_vertices(m, pose);
  int right_foot = 0;
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
    if (m.weights(v, kRightAnkle) + m.weights(v, kRightFoot) < 0.5) continue;
    ++right_foot;
    EXPECT_LT((posed.row(v) - m.v_template.row(v)).norm(), 1e-12) << v;
  }
  EXPECT_GT(right_foot, 100);
}

void model_SkinWeights_MirrorSymmetric() {
  const BodyModel& m = model();
  std::map<std::array<double, 3>, Eigen::Index> index;
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v)
    index[{m.v_template(v, 0), m.v_template(v, 1), m.v_template(v, 2)}] = v;
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
    const auto it = index.find({-m.v_template(v, 0), m.v_template(v, 1), m.v_template(v, 2)});
    ASSERT_NE(it, index.end());
    for (int j = 0; j < kNumJoints; ++j)
      ASSERT_NEAR(m.weights(v, j), m.weights(it->second, mirror_joint(j)), 1e-9) << v << " " << j;
  }
}

void model_JointRegressor_ReproducesTheRestJoints() {
  const auto& f = fixture();
  const BodyModel& m = model();
  ASSERT_EQ(m.J_regressor.rows(), kNumJoints);
  ASSERT_EQ(m.J_regressor.cols(), m.num_vertices());
  const RowMatX3d J = m.J_regressor * m.v_template;
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_LT((Vec3d(J.row(j).transpose()) - f.rest.joints[std::size_t(j)]).norm(), 1e-3)
        << joint_name(j);
    double sum = 0;
    int nnz = 0;
    for (SparseRowMatd::InnerIterator it(m.J_regressor, j); it; ++it) {
      EXPECT_GT(it.value(), 0.0);
      sum += it.value();
      ++nnz;
      // Nearby vertices only.
      EXPECT_LT(
          (Vec3d(m.v_template.row(it.col()).transpose()) - f.rest.joints[std::size_t(j)]).norm(),
          0.3);
    }
    EXPECT_NEAR(sum, 1.0, 1e-9);
    EXPECT_GE(nnz, 2);
  }
}

void model_BuiltinBody_ForwardModel() {
  const auto& f = fixture();
  const BodyModel& m = model();
  // Rest pose: the joints are the anthropometric ones.
  const std::vector<Vec3d> j0 = pose_joints(m, BodyPose{});
  for (int j = 0; j < kNumJoints; ++j)
    EXPECT_LT((j0[std::size_t(j)] - f.rest.joints[std::size_t(j)]).norm(), 1e-3);
  // Beta 0 is stature: the regressed joints follow rest_pose of the taller shape.
  const RestPose tall = rest_pose(shape_from_betas(std::vector<double>{1.0}));
  const ShapedBody sb = shape_body(m, std::vector<double>{1.0, 0.0});
  for (int j = 0; j < kNumJoints; ++j)
    EXPECT_LT((sb.joints[std::size_t(j)] - tall.joints[std::size_t(j)]).norm(), 1e-3);
  EXPECT_NEAR(sb.vertices.col(1).maxCoeff() - sb.vertices.col(1).minCoeff(),
              tall.head_top.y() - tall.floor_y, 0.006);
  // Beta 1 (girth) adds volume to the trunk without moving the soles.
  const ShapedBody fat = shape_body(m, std::vector<double>{0.0, 1.0});
  EXPECT_NEAR(fat.vertices.col(1).minCoeff(), f.rest.floor_y, 1e-3);
  // Bending the left elbow moves the vertices skinned to it rigidly and leaves the right arm.
  BodyPose pose;
  pose.body[kLeftElbow - 1] = Vec3d(0, -kPi / 2, 0);
  const RowMatX3d posed = pose_vertices(m, pose);
  const std::vector<Vec3d> pj = pose_joints(m, pose);
  int rigid = 0;
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
    const Vec3d p0 = m.v_template.row(v).transpose(), p1 = posed.row(v).transpose();
    // Skinned only to the elbow and its descendants (which the elbow carries rigidly).
    double below = 0;
    for (int j = 0; j < kNumJoints; ++j)
      if (is_ancestor_or_self(kLeftElbow, j)) below += m.weights(v, j);
    if (below > 1 - 1e-12) {
      ++rigid;
      EXPECT_NEAR((p1 - pj[kLeftElbow]).norm(), (p0 - j0[kLeftElbow]).norm(), 1e-9);
      EXPECT_NEAR((p1 - pj[kLeftWrist]).norm(), (p0 - j0[kLeftWrist]).norm(), 1e-9);
    }
    if (p0.x() < 0) {
      EXPECT_LT((p1 - p0).norm(), 1e-9);
    }
  }
  EXPECT_GT(rigid, 100);
  // SMPL-X convention: a negative rotation about +y swings the left forearm forward (+z).
  EXPECT_GT(pj[kLeftWrist].z() - pj[kLeftElbow].z(), 0.2);
}

// Each TEST runs in its own process under ctest; the checks sharing one (~2 s) build are
// grouped so that it is built once.
TEST(Skin, RestMesh) {
  {
    SCOPED_TRACE("ClosedManifoldWithoutSelfIntersections");
    mesh_ClosedManifoldWithoutSelfIntersections();
  }
  {
    SCOPED_TRACE("VertexCount");
    mesh_VertexCount();
  }
  {
    SCOPED_TRACE("VolumeOfAnAdult");
    mesh_VolumeOfAnAdult();
  }
  {
    SCOPED_TRACE("ExtremesMatchTheRestPose");
    mesh_ExtremesMatchTheRestPose();
  }
  {
    SCOPED_TRACE("FlatSoles");
    mesh_FlatSoles();
  }
  {
    SCOPED_TRACE("FiveSeparateFingersPerHand");
    mesh_FiveSeparateFingersPerHand();
  }
  {
    SCOPED_TRACE("MirrorSymmetric");
    mesh_MirrorSymmetric();
  }
}

TEST(Skin, BuiltinBodyModel) {
  {
    SCOPED_TRACE("Skin.Deterministic");
    model_Skin_Deterministic();
  }
  {
    SCOPED_TRACE("SkinWeights.PartitionOfUnity");
    model_SkinWeights_PartitionOfUnity();
  }
  {
    SCOPED_TRACE("SkinWeights.MainJointIsNearAndAnatomical");
    model_SkinWeights_MainJointIsNearAndAnatomical();
  }
  {
    SCOPED_TRACE("SkinWeights.RigidSoles");
    model_SkinWeights_RigidSoles();
  }
  {
    SCOPED_TRACE("SkinWeights.NoLeakAcrossLimbs");
    model_SkinWeights_NoLeakAcrossLimbs();
  }
  {
    SCOPED_TRACE("SkinWeights.MirrorSymmetric");
    model_SkinWeights_MirrorSymmetric();
  }
  {
    SCOPED_TRACE("JointRegressor.ReproducesTheRestJoints");
    model_JointRegressor_ReproducesTheRestJoints();
  }
  {
    SCOPED_TRACE("BuiltinBody.ForwardModel");
    model_BuiltinBody_ForwardModel();
  }
}

TEST(Skin, ShapeChangesTheSkin) {
  // A taller, heavier body: larger volume, still closed and manifold, on the floor.
  RestShape big;
  big.stature = 1.85;
  big.girth = 1.2;
  const RestPose rest = rest_pose(big);
  const geometry::TriMesh m = make_skin(rest, big);
  const geometry::MeshPredicates pred(m, "big skin");
  ASSERT_TRUE(pred.is_manifold());
  EXPECT_FALSE(pred.has_self_intersections());
  const geometry::MeshPredicates base(fixture().mesh, "skin");
  EXPECT_GT(pred.volume(), 1.3 * base.volume());
  EXPECT_NEAR(m.bounds().lo.y(), rest.floor_y, 1e-4);
  EXPECT_NEAR(m.bounds().hi.y(), rest.head_top.y(), 0.005);
}

TEST(Skin, SmallSlimShapeIsValid) {
  RestShape small;
  small.stature = 1.30;
  small.girth = 0.7;
  small.arm_span_ratio = 0.95;
  const RestPose rest = rest_pose(small);
  SkinStats st;
  const geometry::TriMesh m = make_skin(rest, small, {}, &st);
  const geometry::MeshPredicates pred(m, "small skin");
  ASSERT_TRUE(pred.is_manifold());
  EXPECT_FALSE(pred.has_self_intersections());
  EXPECT_EQ(st.retries, 0);
  EXPECT_GE(m.num_vertices(), 8000u);
  EXPECT_LE(m.num_vertices(), 12000u);
  EXPECT_NEAR(m.bounds().hi.x() - m.bounds().lo.x(), 0.95 * 1.30, 0.01);
}

TEST(Skin, DistanceFunctionSigns) {
  struct {
    RestShape shape;
    RestPose rest = rest_pose(RestShape{});
  } f;
  EXPECT_LT(skin_distance(f.rest, f.shape, f.rest.joints[kSpine2]), -0.05);
  EXPECT_GT(skin_distance(f.rest, f.shape, f.rest.joints[kSpine2] + Vec3d(0, 0, 1)), 0.5);
  EXPECT_NEAR(skin_distance(f.rest, f.shape, f.rest.head_top), 0.0,
              0.002);  // the face blend lifts it slightly
}

TEST(Skin, RejectsBadOptions) {
  struct {
    RestShape shape;
    RestPose rest = rest_pose(RestShape{});
  } f;
  SkinOptions o;
  o.fine_spacing = 0.01;
  o.coarse_spacing = 0.005;
  EXPECT_THROW(make_skin(f.rest, f.shape, o), Error);
  o = {};
  o.target_vertices = 10;
  EXPECT_THROW(make_skin(f.rest, f.shape, o), Error);
  o = {};
  o.finger_gap_spacing = 0.005;  // would merge the fingers
  EXPECT_THROW(make_skin(f.rest, f.shape, o), Error);
}

}  // namespace
}  // namespace mogras::body
