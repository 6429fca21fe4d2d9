#include "mogras/body/vertex_groups.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mogras/core/error.hpp"

namespace mogras::body {

namespace {

constexpr int kKnee[2] = {kLeftKnee, kRightKnee};
constexpr int kAnkle[2] = {kLeftAnkle, kRightAnkle};
constexpr int kFoot[2] = {kLeftFoot, kRightFoot};

std::vector<int> dominant_joints(const BodyModel& m) {
  std::vector<int> d(static_cast<std::size_t>(m.num_vertices()));
  for (int v = 0; v < m.num_vertices(); ++v) {
    Eigen::Index j = 0;
    m.weights.row(v).maxCoeff(&j);
    d[static_cast<std::size_t>(v)] = static_cast<int>(j);
  }
  return d;
}

void require(const VertexList& l, const BodyModel& m, const char* what) {
  if (l.empty()) throw Error(m.source + ": body model has no vertices for the group " + what);
}

}  // namespace

std::vector<Vec3d> rest_vertex_normals(const BodyModel& m) {
  std::vector<Vec3d> n(static_cast<std::size_t>(m.num_vertices()), Vec3d::Zero());
  for (const auto& f : m.faces) {
    const Vec3d a = m.v_template.row(f[0]).transpose(), b = m.v_template.row(f[1]).transpose(),
                c = m.v_template.row(f[2]).transpose();
    const Vec3d fn = (b - a).cross(c - a);
    for (auto i : f) n[i] += fn;
  }
  for (auto& x : n)
    if (x.norm() > 0) x.normalize();
  return n;
}

VertexGroups make_vertex_groups(const BodyModel& m, const VertexGroupOptions& o) {
  MOGRAS_CHECK(m.num_joints() == kNumJoints,
               m.source << ": vertex groups need the 55 SMPL-X joints, got " << m.num_joints());
  const int V = m.num_vertices();
  const auto d = dominant_joints(m);
  const auto n = rest_vertex_normals(m);
  const RowMatX3d rest_j = m.J_regressor * m.v_template;
  const auto J = [&](int j) { return Vec3d(rest_j.row(j).transpose()); };
  const auto P = [&](std::uint32_t v) { return Vec3d(m.v_template.row(v).transpose()); };
  const Vec3d down(0, -1, 0);
  VertexGroups g;

  for (int s = 0; s < 2; ++s) {
    const Side side = static_cast<Side>(s);
    const int wrist = wrist_joint(side);
    const auto is_hand_joint = [&](int j) {
      return j == wrist || (j != wrist && is_ancestor_or_self(wrist, j));
    };
    for (int v = 0; v < V; ++v) {
      const auto uv = static_cast<std::uint32_t>(v);
      const int dj = d[uv];
      if (is_hand_joint(dj)) g.hand[s].push_back(uv);
      if (dj == wrist && std::abs(P(uv).x()) > std::abs(J(wrist).x()) &&
          n[uv].dot(down) >= o.palm_cos)
        g.palm[s].push_back(uv);
      if (dj == kKnee[s] || dj == kAnkle[s] || dj == kFoot[s]) g.feet_lower_legs[s].push_back(uv);
    }
    // Soles: downward-facing foot vertices near the lowest one.
    double lowest = std::numeric_limits<double>::infinity();
    for (int v = 0; v < V; ++v)
      if (d[v] == kAnkle[s] || d[v] == kFoot[s]) lowest = std::min(lowest, P(v).y());
    for (int v = 0; v < V; ++v) {
      const auto uv = static_cast<std::uint32_t>(v);
      if ((d[uv] == kAnkle[s] || d[uv] == kFoot[s]) && n[uv].dot(down) >= o.sole_cos &&
          P(uv).y() <= lowest + o.sole_height)
        g.soles[s].push_back(uv);
    }
    // Fingertips: the outer part of each distal segment, and one contact vertex.
    const Vec3d index_base = J(finger_joint(side, Finger::index, 0));
    for (int f = 0; f < 5; ++f) {
      const int j3 = finger_joint(side, static_cast<Finger>(f), 2);
      const int j2 = finger_joint(side, static_cast<Finger>(f), 1);
      const Vec3d axis = (J(j3) - J(j2)).normalized();
      double tmax = -std::numeric_limits<double>::infinity();
      for (int v = 0; v < V; ++v)
        if (d[v] == j3) tmax = std::max(tmax, (P(v) - J(j3)).dot(axis));
      auto& tips = g.fingertips[s][f];
      for (int v = 0; v < V; ++v)
        if (d[v] == j3 && (P(v) - J(j3)).dot(axis) >= (1.0 - o.tip_fraction) * tmax)
          tips.push_back(static_cast<std::uint32_t>(v));
      require(tips, m, "fingertip");
      Vec3d toward = down;
      if (static_cast<Finger>(f) == Finger::thumb) {
        Vec3d c = Vec3d::Zero();
        for (auto v : tips) c += P(v);
        c /= static_cast<double>(tips.size());
        toward = (index_base - c).normalized();
      }
      std::uint32_t best = tips.front();
      for (auto v : tips)
        if (n[v].dot(toward) > n[best].dot(toward)) best = v;
      g.fingertip_contact[s][f] = best;
    }
    require(g.hand[s], m, "hand");
    require(g.palm[s], m, "palm");
    require(g.soles[s], m, "soles");
    require(g.feet_lower_legs[s], m, "feet and lower legs");
  }
  for (int v = 0; v < V; ++v) {
    const int dj = d[v];
    if (dj == kHead || dj == kJaw || dj == kLeftEye || dj == kRightEye)
      g.head.push_back(static_cast<std::uint32_t>(v));
  }
  require(g.head, m, "head");
  g.gaze_origin_rest = 0.5 * (J(kLeftEye) + J(kRightEye));
  g.gaze_joint = kHead;

  // Farthest-point sampling, deterministic.
  const int k = std::min(o.collision_vertices, V);
  std::vector<double> dist(static_cast<std::size_t>(V), std::numeric_limits<double>::infinity());
  Eigen::Index start = 0;
  m.v_template.col(1).maxCoeff(&start);
  auto cur = static_cast<std::uint32_t>(start);
  for (int i = 0; i < k; ++i) {
    g.collision.push_back(cur);
    const Vec3d c = P(cur);
    std::uint32_t next = cur;
    double far = -1;
    for (int v = 0; v < V; ++v) {
      auto& dv = dist[static_cast<std::size_t>(v)];
      dv = std::min(dv, (P(static_cast<std::uint32_t>(v)) - c).squaredNorm());
      if (dv > far) {
        far = dv;
        next = static_cast<std::uint32_t>(v);
      }
    }
    cur = next;
  }
  std::sort(g.collision.begin(), g.collision.end());
  g.collision.erase(std::unique(g.collision.begin(), g.collision.end()), g.collision.end());

  // The spatial order: (dominant joint, Morton code of the 2 cm rest cell, index).
  const Vec3d lo = m.v_template.colwise().minCoeff().transpose();
  const auto spread = [](std::uint64_t x) {  // 21 bits -> every third of 63
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffULL;
    x = (x | x << 16) & 0x1f0000ff0000ffULL;
    x = (x | x << 8) & 0x100f00f00f00f00fULL;
    x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
    x = (x | x << 2) & 0x1249249249249249ULL;
    return x;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key(static_cast<std::size_t>(V));
  for (int v = 0; v < V; ++v) {
    const Vec3d c = (P(static_cast<std::uint32_t>(v)) - lo) / 0.02;
    const auto cell = [&](int axis) { return static_cast<std::uint64_t>(std::max(0.0, c[axis])); };
    const std::uint64_t morton = spread(cell(0)) | spread(cell(1)) << 1 | spread(cell(2)) << 2;
    key[static_cast<std::size_t>(v)] = {static_cast<std::uint64_t>(d[static_cast<std::size_t>(v)])
                                                << 56 |
                                            (morton & ((1ULL << 56) - 1)),
                                        static_cast<std::uint32_t>(v)};
  }
  std::sort(key.begin(), key.end());
  g.spatial.reserve(key.size());
  for (const auto& entry : key) g.spatial.push_back(entry.second);
  return g;
}

}  // namespace mogras::body
