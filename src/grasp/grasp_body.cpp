#include "mogras/grasp/grasp_body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mogras/core/error.hpp"

// The rules in full (moved here from mogras/grasp/grasp_body.hpp; docs/ has the
// user-facing description).
//
// What the grasp residuals need of a body model, derived once per (model, betas) and shared
// read-only by every problem of a batch:
// - the shaped rest body and the vertex groups (body/vertex_groups.hpp);
// - contact vertices of the right hand: fingertip_contact per finger and the palm centre (the
//   right palm vertex nearest to the palm vertices' centroid, at rest);
// - the rest palm normal of the right hand (normalised mean rest normal of its palm
//   vertices; -Y at rest for SMPL-X's T-pose);
// - hand vertices: every right-hand vertex (object penetration);
// - body vertices: the collision subset without right-hand vertices (object penetration);
// - sole samples: up to `sole_samples` vertices per sole by farthest-point sampling among the
//   sole vertices within sole_flat_tolerance of the sole's lowest rest vertex (the flat part);
// - capsules per bone (segment between two posed joints, radius = capsule_radius_scale x the
//   median rest distance of the bone's dominant vertices to the segment) and the pairs tested
//   for self-penetration: each forearm and hand against the lower and upper torso, thigh
//   against thigh, shin against shin;
// - masses per joint for the centre of mass: segment masses (fractions of body mass after de
//   Leva 1996) split evenly between the segment's two end joints, normalised to sum 1.

namespace mogras::grasp {

using namespace mogras::body;

double segment_distance(const Vec3d& p0, const Vec3d& p1, const Vec3d& q0, const Vec3d& q1,
                        double& s, double& t) {
  // Closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9).
  const Vec3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const double eps = 1e-18;
  if (a <= eps && e <= eps) {
    s = t = 0.0;
  } else if (a <= eps) {
    s = 0.0;
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      t = 0.0;
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > eps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

namespace {

int dominant_joint(const BodyModel& model, int v) {
  int best = 0;
  model.weights.row(v).maxCoeff(&best);
  return best;
}

// Farthest-point sampling of k vertices of `list` (deterministic: starts at the first).
VertexList farthest_points(const ShapedBody& shaped, const VertexList& list, int k) {
  if (int(list.size()) <= k) return list;
  VertexList out;
  std::vector<double> d(list.size(), std::numeric_limits<double>::infinity());
  std::size_t next = 0;
  for (int n = 0; n < k; ++n) {
    out.push_back(list[next]);
    const Vec3d p = shaped.vertices.row(list[next]).transpose();
    std::size_t far = 0;
    for (std::size_t i = 0; i < list.size(); ++i) {
      d[i] = std::min(d[i], (Vec3d(shaped.vertices.row(list[i]).transpose()) - p).norm());
      if (d[i] > d[far]) far = i;
    }
    next = far;
  }
  std::sort(out.begin(), out.end());
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

GraspBody make_grasp_body(const BodyModel& model, std::span<const double> betas,
                          const GraspBodyOptions& options) {
  MOGRAS_CHECK(model.num_joints() == kNumJoints,
               "make_grasp_body: the body model must have SMPL-X's 55 joints");
  return make_grasp_body(model, make_vertex_groups(model, options.groups), betas, options);
}

GraspBody make_grasp_body(const BodyModel& model, const VertexGroups& groups,
                          std::span<const double> betas, const GraspBodyOptions& options) {
  MOGRAS_CHECK(model.num_joints() == kNumJoints,
               "make_grasp_body: the body model must have SMPL-X's 55 joints");
  GraspBody gb;
  gb.model = &model;
  gb.shaped = shape_body(model, betas);
  gb.groups = groups;
  const int right = static_cast<int>(Side::right);
  gb.fingertip_contact = gb.groups.fingertip_contact[right];

  const std::vector<Vec3d> normals = rest_vertex_normals(model);
  const VertexList& palm = gb.groups.palm[right];
  Vec3d centroid = Vec3d::Zero(), normal = Vec3d::Zero();
  for (std::uint32_t v : palm) {
    centroid += gb.shaped.vertices.row(v).transpose();
    normal += normals[v];
  }
  centroid /= double(palm.size());
  MOGRAS_CHECK(normal.norm() > 1e-9, "make_grasp_body: the right palm has no normal");
  gb.palm_normal_rest = normal.normalized();
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t v : palm) {
    const double d = (Vec3d(gb.shaped.vertices.row(v).transpose()) - centroid).norm();
    if (d < best) {
      best = d;
      gb.palm_centre = v;
    }
  }

  gb.hand_vertices = gb.groups.hand[right];
  gb.collision_vertices = gb.groups.collision;
  for (std::uint32_t v : gb.groups.collision)
    if (!std::binary_search(gb.hand_vertices.begin(), gb.hand_vertices.end(), v))
      gb.body_vertices.push_back(v);
  for (int s = 0; s < 2; ++s) {
    // The flat part of the sole: within sole_flat_tolerance of its lowest rest vertex (+Y up).
    const VertexList& sole = gb.groups.soles[s];
    double lowest = std::numeric_limits<double>::infinity();
    for (std::uint32_t v : sole) lowest = std::min(lowest, gb.shaped.vertices(v, 1));
    VertexList flat;
    for (std::uint32_t v : sole)
      if (gb.shaped.vertices(v, 1) <= lowest + options.sole_flat_tolerance) flat.push_back(v);
    const VertexList sample = farthest_points(gb.shaped, flat, options.sole_samples);
    gb.sole_vertices.insert(gb.sole_vertices.end(), sample.begin(), sample.end());
  }
  std::sort(gb.sole_vertices.begin(), gb.sole_vertices.end());

  // Capsules: (a, b, dominant joints whose vertices give the radius).
  struct Spec {
    int a, b;
    std::vector<int> dominant;
  };
  const int rmid = finger_joint(Side::right, Finger::middle, 0);
  const int lmid = finger_joint(Side::left, Finger::middle, 0);
  const std::vector<Spec> specs = {
      {kSpine1, kSpine3, {kSpine1, kSpine2}},  // 0 lower torso
      {kSpine3, kNeck, {kSpine3}},             // 1 upper torso
      {kRightElbow, kRightWrist, {kRightElbow}},
      {kRightWrist, rmid, {kRightWrist}},
      {kLeftElbow, kLeftWrist, {kLeftElbow}},
      {kLeftWrist, lmid, {kLeftWrist}},
      {kLeftHip, kLeftKnee, {kLeftHip}},
      {kRightHip, kRightKnee, {kRightHip}},
      {kLeftKnee, kLeftAnkle, {kLeftKnee}},
      {kRightKnee, kRightAnkle, {kRightKnee}},
  };
  std::vector<int> dom(model.num_vertices());
  for (int v = 0; v < model.num_vertices(); ++v) dom[v] = dominant_joint(model, v);
  for (const Spec& sp : specs) {
    const Vec3d A = gb.shaped.joints[sp.a], B = gb.shaped.joints[sp.b];
    std::vector<double> dist;
    for (int v = 0; v < model.num_vertices(); ++v) {
      if (std::find(sp.dominant.begin(), sp.dominant.end(), dom[v]) == sp.dominant.end()) continue;
      const Vec3d p = gb.shaped.vertices.row(v).transpose();
      double s, t;
      dist.push_back(segment_distance(p, p, A, B, s, t));
    }
    gb.capsules.push_back({sp.a, sp.b, options.capsule_radius_scale * median(dist)});
  }
  gb.capsule_pairs = {{2, 0}, {2, 1}, {3, 0}, {3, 1}, {4, 0},
                      {4, 1}, {5, 0}, {5, 1}, {6, 7}, {8, 9}};

  // Segment masses (de Leva 1996, fractions of body mass), split evenly between the two
  // joints that bound the segment (the centre of mass from joint positions: coarse, smooth).
  auto& m = gb.joint_mass;
  m.fill(0.0);
  auto segment = [&](int a, int b, double mass) {
    m[a] += 0.5 * mass;
    m[b] += 0.5 * mass;
  };
  segment(kPelvis, kSpine1, 0.12);
  segment(kSpine1, kSpine3, 0.20);
  segment(kSpine3, kNeck, 0.12);
  segment(kNeck, kHead, 0.07);
  for (int o = 0; o < 2; ++o) {  // left/right joints differ by 1 in SMPL-X's order
    segment(kLeftShoulder + o, kLeftElbow + o, 0.0271);
    segment(kLeftElbow + o, kLeftWrist + o, 0.0162);
    m[kLeftWrist + o] += 0.0061;
    segment(kLeftHip + o, kLeftKnee + o, 0.1416);
    segment(kLeftKnee + o, kLeftAnkle + o, 0.0433);
    segment(kLeftAnkle + o, kLeftFoot + o, 0.0137);
  }
  double total = 0.0;
  for (double x : m) total += x;
  for (double& x : m) x /= total;
  return gb;
}

}  // namespace mogras::grasp
