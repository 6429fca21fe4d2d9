// Motion quality metrics with known answers on rigidly moved copies of a synthetic standing
// body (soles in rows from the floor up, lower legs, a hand below the floor that is no foot,
// 55 joints): static, constant horizontal speed, a start from rest (a velocity step), lifted and
// lowered frames, windows; a brute force over every frame on a jittered motion for many
// windows; size and window errors; option checks. (The metrics read only the vertex groups and
// the joints, so a synthetic body keeps the test fast; the built-in body's groups are tested in
// tests/unit/body.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "expect_error.hpp"
#include "mogras/core/error.hpp"
#include "mogras/eval/motion_quality.hpp"

using namespace mogras;
using namespace mogras::eval;

namespace {

/// Standing, feet on the floor: per side a 3 x 4 sole grid whose rows lie 4 mm apart in
/// height, from z = 0 (right foot) and z = 3 mm (left foot), so 9 + 6 sole vertices are at
/// or below 1 cm; 10 shin vertices per side up to 0.5 m; 60 other vertices up to 1.7 m, one of
/// them (a hand) 3 cm below the floor; 55 joints.
struct Standing {
  body::RowMatX3d vertices;
  std::vector<Vec3d> joints;
  body::VertexGroups groups;
};

const Standing& standing() {
  static const Standing* s = [] {
    auto* x = new Standing;
    std::vector<Vec3d> p;
    for (int side = 0; side < 2; ++side) {
      const double cx = side == 0 ? 0.1 : -0.1, base = side == 0 ? 0.003 : 0.0;
      for (int row = 0; row < 4; ++row)
        for (int c = 0; c < 3; ++c) {
          x->groups.soles[side].push_back(std::uint32_t(p.size()));
          x->groups.feet_lower_legs[side].push_back(std::uint32_t(p.size()));
          p.emplace_back(cx + 0.04 * (c - 1), -0.05 + 0.06 * row, base + 0.004 * row);
        }
      for (int k = 0; k < 10; ++k) {
        x->groups.feet_lower_legs[side].push_back(std::uint32_t(p.size()));
        p.emplace_back(cx, 0.0, 0.05 * (k + 1));
      }
    }
    for (int k = 0; k < 60; ++k)
      p.emplace_back(0.3 * std::sin(k), 0.1 * std::cos(k), 0.6 + 0.02 * k);
    p.emplace_back(0.4, 0.2, -0.03);  // a hand on the ground, below it: no foot
    x->vertices.resize(Eigen::Index(p.size()), 3);
    for (std::size_t i = 0; i < p.size(); ++i) x->vertices.row(Eigen::Index(i)) = p[i].transpose();
    for (int j = 0; j < 55; ++j) x->joints.emplace_back(0.01 * j, 0.02 * std::sin(j), 0.03 * j);
    return x;
  }();
  return *s;
}

/// Frames of the standing body translated by offset(f).
struct Motion {
  std::vector<body::RowMatX3d> vertices;
  std::vector<std::vector<Vec3d>> joints;
};

Motion translated(int n, const std::function<Vec3d(int)>& offset) {
  const Standing& s = standing();
  Motion m;
  for (int f = 0; f < n; ++f) {
    const Vec3d d = offset(f);
    m.vertices.push_back(s.vertices);
    m.vertices.back().rowwise() += d.transpose();
    m.joints.push_back(s.joints);
    for (Vec3d& j : m.joints.back()) j += d;
  }
  return m;
}

MotionQuality quality(const Motion& m, const MotionQualityOptions& o = {}, int first = 0,
                      int last = -1) {
  return motion_quality(m.vertices, m.joints, standing().groups, o, first, last);
}

double lowest_sole(const body::RowMatX3d& v, int side, const body::VertexGroups& g) {
  double z = std::numeric_limits<double>::infinity();
  for (std::uint32_t i : g.soles[side]) z = std::min(z, v(i, 2));
  return z;
}

double lowest_sole(const body::RowMatX3d& v, int side) {
  return lowest_sole(v, side, standing().groups);
}

TEST(MotionQuality, StaticBodyHasNoSkatingFloatingOrJumps) {
  const Motion m = translated(8, [](int) { return Vec3d::Zero(); });
  const MotionQuality q = quality(m);
  EXPECT_EQ(q.floor_penetration, 0.0);  // the hand below the floor is no foot vertex
  EXPECT_EQ(q.floor_penetration_frame, -1);
  EXPECT_EQ(q.skating_steps, 7u * 15u);  // 15 planted sole vertices, 7 steps
  EXPECT_EQ(q.max_skating, 0.0);
  EXPECT_EQ(q.mean_skating, 0.0);
  EXPECT_EQ(q.skating_frame, 1);
  EXPECT_EQ(q.floating_frames, 0);
  EXPECT_EQ(q.max_floating, 0.0);
  EXPECT_EQ(q.floating_frame, -1);
  EXPECT_EQ(q.max_velocity_jump, 0.0);
  EXPECT_EQ(q.velocity_jump_frame, 1);
  EXPECT_EQ(q.max_acceleration_jump, 0.0);
  EXPECT_EQ(q.acceleration_jump_frame, 1);
}

TEST(MotionQuality, ConstantHorizontalSpeedSkatesAtThatSpeedWithoutJumps) {
  const double speed = 0.5, fps = 30.0;
  const Vec3d dir(0.6, -0.8, 0.0);
  const Motion m = translated(12, [&](int f) { return Vec3d(speed * f / fps * dir); });
  const MotionQuality q = quality(m);
  EXPECT_NEAR(q.max_skating, speed, 1e-9);
  EXPECT_NEAR(q.mean_skating, speed, 1e-9);
  EXPECT_EQ(q.skating_steps, 11u * 15u);
  EXPECT_NEAR(q.max_velocity_jump, 0.0, 1e-9);
  EXPECT_NEAR(q.max_acceleration_jump, 0.0, 1e-6);
  EXPECT_EQ(q.floating_frames, 0);
  // At 60 fps the same displacement per frame is twice the speed.
  MotionQualityOptions o;
  o.fps = 60.0;
  EXPECT_NEAR(quality(m, o).max_skating, 2 * speed, 1e-9);
  // contact_height 0: only the right foot's lowest row (z = 0) is planted; 0.5 m: every sole.
  o.contact_height = 0.0;
  EXPECT_EQ(quality(m, o).skating_steps, 11u * 3u);
  EXPECT_NEAR(quality(m, o).mean_skating, 2 * speed, 1e-9);
  o.contact_height = 0.5;
  EXPECT_EQ(quality(m, o).skating_steps, 11u * 24u);
  // Lifted 2 cm: nothing planted, no skating.
  const Motion up =
      translated(12, [&](int f) { return Vec3d(speed * f / fps * dir + Vec3d(0, 0, 0.02)); });
  const MotionQuality lifted = quality(up);
  EXPECT_EQ(lifted.skating_steps, 0u);
  EXPECT_EQ(lifted.max_skating, 0.0);
  EXPECT_EQ(lifted.mean_skating, 0.0);
  EXPECT_EQ(lifted.skating_frame, -1);
}

TEST(MotionQuality, VelocityStepAtFrameK) {
  // At rest until frame k, then 0.4 m/s along +x (horizontal: the feet stay planted).
  const int n = 20, k = 9;
  const double fps = 30.0;
  const Vec3d dv(0.4, 0.0, 0.0);
  const Motion m = translated(n, [&](int f) { return Vec3d(std::max(0, f - k) / fps * dv); });
  const MotionQuality q = quality(m);
  EXPECT_NEAR(q.max_velocity_jump, dv.norm(), 1e-9);
  EXPECT_EQ(q.velocity_jump_frame, k);
  EXPECT_NEAR(velocity_jump(m.joints, k, fps), dv.norm(), 1e-9);
  EXPECT_NEAR(velocity_jump(m.joints, k - 1, fps), 0.0, 1e-9);
  EXPECT_NEAR(velocity_jump(m.joints, k + 1, fps), 0.0, 1e-9);
  EXPECT_EQ(velocity_jump(m.joints, 0, fps), 0.0);
  EXPECT_EQ(velocity_jump(m.joints, n - 1, fps), 0.0);
  EXPECT_EQ(velocity_jump(m.joints, k, fps), q.max_velocity_jump);
  // The third difference sees the step at k - 1 (rising) and k (falling), |dv| fps each.
  EXPECT_NEAR(q.max_acceleration_jump, dv.norm() * fps, 1e-6);
  EXPECT_TRUE(q.acceleration_jump_frame == k - 1 || q.acceleration_jump_frame == k)
      << q.acceleration_jump_frame;
  // Skating: the steps after k move at |dv|, the ones before do not.
  EXPECT_NEAR(q.max_skating, dv.norm(), 1e-9);
  EXPECT_GT(q.skating_frame, k);  // a moving step (their speeds differ by rounding)
  EXPECT_NEAR(q.mean_skating, dv.norm() * (n - 1 - k) / (n - 1), 1e-9);

  // Windows: stencils may reach outside [first, last], their frames may not.
  // [0, k - 2]: every stencil reads resting frames only (exact zeros, the first frame wins).
  const MotionQuality before = quality(m, {}, 0, k - 2);
  EXPECT_EQ(before.max_velocity_jump, 0.0);
  EXPECT_EQ(before.velocity_jump_frame, 1);
  EXPECT_EQ(before.max_acceleration_jump, 0.0);
  EXPECT_EQ(before.acceleration_jump_frame, 1);
  EXPECT_EQ(before.max_skating, 0.0);
  EXPECT_GT(before.skating_steps, 0u);
  // [0, k - 1]: the third difference at k - 1 reads frame k + 1.
  const MotionQuality to_k = quality(m, {}, 0, k - 1);
  EXPECT_EQ(to_k.max_velocity_jump, 0.0);
  EXPECT_NEAR(to_k.max_acceleration_jump, dv.norm() * fps, 1e-6);
  EXPECT_EQ(to_k.acceleration_jump_frame, k - 1);
  const MotionQuality at = quality(m, {}, k, k);
  EXPECT_NEAR(at.max_velocity_jump, dv.norm(), 1e-9);
  EXPECT_EQ(at.velocity_jump_frame, k);
  EXPECT_NEAR(at.max_acceleration_jump, dv.norm() * fps, 1e-6);
  EXPECT_EQ(at.acceleration_jump_frame, k);
  EXPECT_EQ(at.skating_steps, 0u);  // no step f - 1 -> f with f in (k, k]
  EXPECT_EQ(at.skating_frame, -1);
  const MotionQuality after = quality(m, {}, k + 1);
  EXPECT_NEAR(after.max_velocity_jump, 0.0, 1e-9);
  EXPECT_NEAR(after.max_acceleration_jump, 0.0, 1e-6);
  EXPECT_NEAR(after.max_skating, dv.norm(), 1e-9);
  EXPECT_NEAR(after.mean_skating, dv.norm(), 1e-9);
  EXPECT_GT(after.skating_frame, k + 1);
  EXPECT_EQ(quality(m, {}, k, k + 1).skating_frame, k + 1);
  // Window ends: no stencil fits at frame 0 or at the last frame.
  const MotionQuality first = quality(m, {}, 0, 0);
  EXPECT_EQ(first.velocity_jump_frame, -1);
  EXPECT_EQ(first.acceleration_jump_frame, -1);
  const MotionQuality last = quality(m, {}, n - 2, n - 1);
  EXPECT_EQ(last.velocity_jump_frame, n - 2);
  EXPECT_EQ(last.acceleration_jump_frame, -1);  // f + 2 = n is outside
}

// On a stepped floor surface: 5 mm under the left foot (x > 0), the plane under the right.
// The left sole's first row (z = 3 mm) is below it, 2 mm deep; frame 2 is lifted by 1 cm.
TEST(MotionQuality, FloorSurfaceDepthFractionAndSoleGap) {
  const int nx = 30, ny = 25;
  std::vector<float> h(std::size_t(nx * ny));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      h[std::size_t(i + nx * j)] = -0.3 + 0.02 * (i + 0.5) > 0 ? 0.005f : 0.f;
  const geometry::HeightMap floor(Vec2d(-0.3, -0.2), 0.02, nx, ny, h);
  const Motion m = translated(4, [](int f) { return Vec3d(0, 0, f == 2 ? 0.01 : 0.0); });
  const MotionQuality q =
      motion_quality(m.vertices, m.joints, standing().groups, {}, 0, -1, &floor);
  const double hv = double(0.005f);
  EXPECT_NEAR(q.surface_depth, hv - 0.003, 1e-9);
  EXPECT_EQ(q.surface_depth_frame, 0);
  EXPECT_DOUBLE_EQ(q.surface_fraction, 9.0 / 176.0);  // 3 of 44 foot vertices in 3 of 4 frames
  EXPECT_NEAR(q.sole_gap, 0.003 + 0.01 - hv, 1e-9);   // frame 2: the left sole is the lower one
  EXPECT_EQ(q.sole_gap_frame, 2);
  EXPECT_EQ(q.floor_penetration, 0.0);  // the plane metric: nothing below z = 0
  // Without a surface: the plane (nothing below it, the right sole on it except in frame 2).
  const MotionQuality p = quality(m);
  EXPECT_EQ(p.surface_depth, 0.0);
  EXPECT_EQ(p.surface_depth_frame, -1);
  EXPECT_EQ(p.surface_fraction, 0.0);
  EXPECT_NEAR(p.sole_gap, 0.01, 1e-12);
}

TEST(MotionQuality, FloatingAndFloorPenetration) {
  const int n = 10;
  // Frames 3-5 lifted by 6 cm (frame 4 by 6.1 cm), frame 7 by 4.5 cm (below float_height),
  // frame 8 lowered by 1.3 cm, frame 9 by 1 cm; in frame 1 only the left foot is 10 cm up.
  const auto lift = [](int f) {
    if (f >= 3 && f <= 5) return 0.06 + 0.001 * (f == 4);
    if (f == 7) return 0.045;
    if (f == 8) return -0.013;
    if (f == 9) return -0.01;
    return 0.0;
  };
  Motion m = translated(n, [&](int f) { return Vec3d(0, 0, lift(f)); });
  for (std::uint32_t i : standing().groups.feet_lower_legs[0]) m.vertices[1](i, 2) += 0.1;
  const Standing& s = standing();
  const double feet = std::min(lowest_sole(s.vertices, 0), lowest_sole(s.vertices, 1));
  ASSERT_EQ(feet, 0.0);
  const MotionQuality q = quality(m);
  EXPECT_EQ(q.floating_frames, 3);
  EXPECT_NEAR(q.max_floating, feet + 0.061, 1e-12);
  EXPECT_EQ(q.floating_frame, 4);
  EXPECT_NEAR(q.floor_penetration, 0.013, 1e-12);  // the lowest foot vertex; not the hand
  EXPECT_EQ(q.floor_penetration_frame, 8);
  const MotionQuality w = quality(m, {}, 5, 7);
  EXPECT_EQ(w.floating_frames, 1);
  EXPECT_NEAR(w.max_floating, feet + 0.06, 1e-12);
  EXPECT_EQ(w.floating_frame, 5);
  EXPECT_EQ(w.floor_penetration, 0.0);
  EXPECT_EQ(w.floor_penetration_frame, -1);
  const MotionQuality tail = quality(m, {}, 9);
  EXPECT_NEAR(tail.floor_penetration, 0.01, 1e-12);
  EXPECT_EQ(tail.floor_penetration_frame, 9);
  EXPECT_EQ(tail.floating_frames, 0);
  // A higher float_height: no frame floats.
  MotionQualityOptions o;
  o.float_height = 0.07;
  EXPECT_EQ(quality(m, o).floating_frames, 0);
  EXPECT_EQ(quality(m, o).max_floating, 0.0);
}

// The definitions written out over every frame, with each frame's membership of the window
// tested explicitly, against motion_quality on a jittered synthetic motion.
MotionQuality brute_force(const std::vector<body::RowMatX3d>& v,
                          const std::vector<std::vector<Vec3d>>& p, const body::VertexGroups& g,
                          const MotionQualityOptions& o, int first, int last) {
  const int n = int(v.size());
  if (last < 0) last = n - 1;
  const auto in = [&](int f) { return f >= first && f <= last; };
  MotionQuality q;
  double sum = 0;
  for (int f = 0; f < n; ++f) {
    for (int s = 0; s < 2; ++s)
      for (std::uint32_t i : g.feet_lower_legs[s])
        if (in(f) && v[f](i, 2) < 0 && -v[f](i, 2) > q.floor_penetration) {
          q.floor_penetration = -v[f](i, 2);
          q.floor_penetration_frame = f;
        }
    const double h = std::min(lowest_sole(v[f], 0, g), lowest_sole(v[f], 1, g));
    if (in(f) && h > o.float_height) {
      ++q.floating_frames;
      if (h > q.max_floating) {
        q.max_floating = h;
        q.floating_frame = f;
      }
    }
    if (in(f) && in(f - 1))
      for (int s = 0; s < 2; ++s)
        for (std::uint32_t i : g.soles[s])
          if (v[f - 1](i, 2) <= o.contact_height && v[f](i, 2) <= o.contact_height) {
            const double speed =
                std::hypot(v[f](i, 0) - v[f - 1](i, 0), v[f](i, 1) - v[f - 1](i, 1)) * o.fps;
            sum += speed;
            if (q.skating_steps++ == 0 || speed > q.max_skating) {
              q.max_skating = speed;
              q.skating_frame = f;
            }
          }
    if (in(f) && f - 1 >= 0 && f + 1 < n)
      for (std::size_t j = 0; j < p[f].size(); ++j) {
        const double a = (p[f + 1][j] - 2 * p[f][j] + p[f - 1][j]).norm() * o.fps;
        if (q.velocity_jump_frame < 0 || a > q.max_velocity_jump) {
          q.max_velocity_jump = a;
          q.velocity_jump_frame = f;
        }
      }
    if (in(f) && f - 1 >= 0 && f + 2 < n)
      for (std::size_t j = 0; j < p[f].size(); ++j) {
        const double a =
            (p[f + 2][j] - 3 * p[f + 1][j] + 3 * p[f][j] - p[f - 1][j]).norm() * o.fps * o.fps;
        if (q.acceleration_jump_frame < 0 || a > q.max_acceleration_jump) {
          q.max_acceleration_jump = a;
          q.acceleration_jump_frame = f;
        }
      }
  }
  q.mean_skating = q.skating_steps ? sum / double(q.skating_steps) : 0.0;
  return q;
}

TEST(MotionQuality, MatchesBruteForceOnJitteredMotion) {
  // 40 vertices: soles 0-5 (left) and 6-11 (right) near the floor, feet 0-19 (both sides);
  // 7 joints. Heights jitter around the thresholds, so planted and floating frames mix.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  body::VertexGroups g;
  for (std::uint32_t i = 0; i < 20; ++i) g.feet_lower_legs[i < 10 ? 0 : 1].push_back(i);
  for (std::uint32_t i = 0; i < 12; ++i) g.soles[i < 6 ? 0 : 1].push_back(i);
  const int n = 25;
  std::vector<body::RowMatX3d> v(n, body::RowMatX3d(40, 3));
  std::vector<std::vector<Vec3d>> p(n, std::vector<Vec3d>(7));
  for (int f = 0; f < n; ++f) {
    const double lift = f % 7 == 3 ? 0.06 : 0.0;
    for (int i = 0; i < 40; ++i) {
      v[f](i, 0) = 0.01 * f + 0.005 * u(rng);
      v[f](i, 1) = 0.3 * i + 0.005 * u(rng);
      v[f](i, 2) = (i < 20 ? 0.01 + 0.012 * u(rng) : 0.5) + lift;
    }
    for (int j = 0; j < 7; ++j) p[f][j] = Vec3d(0.02 * f + 0.003 * u(rng), j, 1 + 0.003 * u(rng));
  }
  MotionQualityOptions o;
  o.fps = 25.0;
  o.float_height = 0.055;
  int compared = 0;
  for (int first = 0; first < n; first += 3)
    for (int last : {first, first + 1, first + 2, first + 7, n - 1, -1}) {
      if (last >= n) continue;
      SCOPED_TRACE(testing::Message() << "[" << first << ", " << last << "]");
      const MotionQuality a = motion_quality(v, p, g, o, first, last);
      const MotionQuality b = brute_force(v, p, g, o, first, last);
      EXPECT_DOUBLE_EQ(a.floor_penetration, b.floor_penetration);
      EXPECT_EQ(a.floor_penetration_frame, b.floor_penetration_frame);
      EXPECT_DOUBLE_EQ(a.max_skating, b.max_skating);
      EXPECT_NEAR(a.mean_skating, b.mean_skating, 1e-12);
      EXPECT_EQ(a.skating_frame, b.skating_frame);
      EXPECT_EQ(a.skating_steps, b.skating_steps);
      EXPECT_DOUBLE_EQ(a.max_floating, b.max_floating);
      EXPECT_EQ(a.floating_frames, b.floating_frames);
      EXPECT_EQ(a.floating_frame, b.floating_frame);
      EXPECT_NEAR(a.max_velocity_jump, b.max_velocity_jump, 1e-12);
      EXPECT_EQ(a.velocity_jump_frame, b.velocity_jump_frame);
      EXPECT_NEAR(a.max_acceleration_jump, b.max_acceleration_jump,
                  1e-12 * b.max_acceleration_jump);
      EXPECT_EQ(a.acceleration_jump_frame, b.acceleration_jump_frame);
      ++compared;
    }
  EXPECT_GT(compared, 40);
  // The motion exercises every metric.
  const MotionQuality all = motion_quality(v, p, g, o);
  EXPECT_GT(all.floor_penetration, 0.0);
  EXPECT_GT(all.skating_steps, 0u);
  EXPECT_GT(all.floating_frames, 0);
  EXPECT_GT(all.max_velocity_jump, 0.0);
}

TEST(MotionQuality, ErrorsAndOptions) {
  body::VertexGroups g;
  g.soles = {body::VertexList{0}, body::VertexList{1}};
  g.feet_lower_legs = {body::VertexList{0, 2}, body::VertexList{1}};
  std::vector<body::RowMatX3d> v(3, body::RowMatX3d::Zero(3, 3));
  std::vector<std::vector<Vec3d>> p(3, std::vector<Vec3d>(2, Vec3d::Zero()));
  EXPECT_NO_THROW(motion_quality(v, p, g));
  EXPECT_NO_THROW(motion_quality(v, p, g, {}, 2, 2));
  EXPECT_THROW(motion_quality(v, p, g, {}, 3), Error);      // first >= n
  EXPECT_THROW(motion_quality(v, p, g, {}, -1), Error);     // first < 0
  EXPECT_THROW(motion_quality(v, p, g, {}, 2, 1), Error);   // first > last
  EXPECT_THROW(motion_quality(v, p, g, {}, 0, 3), Error);   // last >= n
  EXPECT_THROW(motion_quality(v, p, g, {}, 0, -2), Error);  // last < -1
  EXPECT_THROW(motion_quality({}, {}, g), Error);           // no frames
  EXPECT_THROW(motion_quality(std::span(v).first(2), p, g), Error);
  auto bad_rows = v;
  bad_rows[1] = body::RowMatX3d::Zero(4, 3);
  EXPECT_THROW(motion_quality(bad_rows, p, g), Error);
  auto bad_joints = p;
  bad_joints[2].pop_back();
  EXPECT_THROW(motion_quality(v, bad_joints, g), Error);
  EXPECT_THROW(velocity_jump(bad_joints, 1, 30.0), Error);
  EXPECT_THROW(velocity_jump(p, 3, 30.0), Error);
  EXPECT_THROW(velocity_jump(p, -1, 30.0), Error);
  auto bad_group = g;
  bad_group.feet_lower_legs[1].push_back(3);
  EXPECT_THROW(motion_quality(v, p, bad_group), Error);
  bad_group = g;
  bad_group.soles[0].clear();
  EXPECT_THROW(motion_quality(v, p, bad_group), Error);

  validate(MotionQualityOptions{});
  validate(MotionQualityOptions{1e-3, 0.0, 0.5});
  validate(MotionQualityOptions{120.0, 0.5, 0.0});
  using test::expect_option_refused;
  expect_option_refused<MotionQualityOptions>([](auto& o) { o.fps = 0.0; }, "quality option fps");
  expect_option_refused<MotionQualityOptions>([](auto& o) { o.fps = INFINITY; }, "fps");
  expect_option_refused<MotionQualityOptions>([](auto& o) { o.contact_height = -1e-9; },
                                              "quality option contact_height");
  expect_option_refused<MotionQualityOptions>([](auto& o) { o.contact_height = std::nan(""); },
                                              "contact_height");
  expect_option_refused<MotionQualityOptions>([](auto& o) { o.float_height = 0.5000001; },
                                              "quality option float_height");
}

}  // namespace
