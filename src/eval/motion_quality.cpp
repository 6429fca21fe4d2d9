#include "mogras/eval/motion_quality.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"

// The rules in full (docs/sequence-metrics.md has the user-facing description).
//
// Quality metrics of a posed motion (n frames at `fps`), over the window of frames
// [first, last]. World frame: +Z up, the floor at z = 0, metres, seconds. Frame f has all
// posed body vertices V_f and the posed joints p_f (the same counts in every frame). Feet:
// groups.soles and groups.feet_lower_legs, both sides. A stencil (the frames a difference
// reads) must lie inside [0, n); it is counted when the frame f it is attributed to lies in
// the window:
// - floor_penetration: max over frames f in [first, last] and feet_lower_legs vertices of -z
//   where z < 0 (0 and frame -1 when no vertex is below the floor).
// - surface metrics, with h(x, y) the local floor surface (floor_surface; 0 without one):
//   surface_depth = max over frames in the window and feet_lower_legs vertices of h - z where
//   z < h (frame of the max in surface_depth_frame; 0 and -1 when none is below);
//   surface_fraction = (vertex-frames with z < h) / (vertex-frames) over the window;
//   sole_gap = max over frames of max(0, min over the two sides of min over that side's soles
//   of z - h): the height of the lower (planted) foot above the surface.
// - skating: a step f-1 -> f, f in (first, last], of a sole vertex that is planted
//   (z <= contact_height) in both frames has the horizontal speed
//   sqrt(dx^2 + dy^2) fps. max_skating is the largest, skating_frame its f, mean_skating the
//   mean over all skating_steps such vertex-steps (0, -1, 0 when there is none).
// - floating: frame f in [first, last] floats when h_f = min over the two sides of
//   (min z over that side's soles) exceeds float_height; max_floating = max h_f over floating
//   frames (0 when none), floating_frames their count, floating_frame the frame of the max.
// - velocity jump at f (f in [first, last], 1 <= f <= n - 2): max over joints of
//   |p_{f+1} - 2 p_f + p_{f-1}| fps, the change of the finite-difference velocity across
//   frame f (m/s); a velocity step of dv at frame f gives dv there.
// - acceleration jump at f (f in [first, last], 1 <= f <= n - 3): max over joints of
//   |p_{f+2} - 3 p_{f+1} + 3 p_f - p_{f-1}| fps^2, the change of the finite-difference
//   acceleration between frames f and f + 1 (m/s^2).
// Maxima keep the earliest frame on ties (the frame is -1 when no stencil is counted).
// |.| is the Euclidean norm. The differences are evaluated as (p_{f+1} - p_f) - (p_f - p_{f-1})
// and (p_{f+2} - p_{f-1}) - 3 (p_{f+1} - p_f): differences of nearby positions first, so a
// resting joint gives exactly 0.

namespace mogras::eval {

void validate(const MotionQualityOptions& o) {
  const OptionCheck check("quality");
  check.positive("fps", o.fps, "Hz");
  check.in_closed("contact_height", o.contact_height, 0.0, 0.5, "m");
  check.in_closed("float_height", o.float_height, 0.0, 0.5, "m");
}

namespace {

double second_difference(const std::vector<Vec3d>& prev, const std::vector<Vec3d>& here,
                         const std::vector<Vec3d>& next, double fps) {
  double worst = 0.0;
  for (std::size_t j = 0; j < here.size(); ++j)
    worst = std::max(worst, ((next[j] - here[j]) - (here[j] - prev[j])).norm() * fps);
  return worst;
}

double third_difference(const std::vector<Vec3d>& prev, const std::vector<Vec3d>& here,
                        const std::vector<Vec3d>& next, const std::vector<Vec3d>& next2,
                        double fps) {
  double worst = 0.0;
  for (std::size_t j = 0; j < here.size(); ++j)
    worst = std::max(worst, ((next2[j] - prev[j]) - 3.0 * (next[j] - here[j])).norm());
  return worst * fps * fps;
}

void check_group(const body::VertexList& list, Eigen::Index rows, const char* name) {
  for (std::uint32_t i : list)
    MOGRAS_CHECK(Eigen::Index(i) < rows,
                 std::string("motion_quality: ") + name + " index out of range of the vertices");
}

void check_joint_counts(std::span<const std::vector<Vec3d>> joints) {
  for (const auto& p : joints)
    MOGRAS_CHECK(p.size() == joints[0].size(),
                 "motion_quality: frames with different joint counts");
}

}  // namespace

MotionQuality motion_quality(std::span<const body::RowMatX3d> vertices,
                             std::span<const std::vector<Vec3d>> joints,
                             const body::VertexGroups& groups, const MotionQualityOptions& o,
                             int first, int last, const geometry::HeightMap* floor_surface) {
  const geometry::HeightMap plane;
  const geometry::HeightMap& surface = floor_surface ? *floor_surface : plane;
  const int n = static_cast<int>(vertices.size());
  MOGRAS_CHECK(joints.size() == vertices.size(),
               "motion_quality: " + std::to_string(vertices.size()) + " vertex frames but " +
                   std::to_string(joints.size()) + " joint frames");
  if (last == -1) last = n - 1;
  MOGRAS_CHECK(first >= 0 && first <= last && last < n,
               "motion_quality: window [" + std::to_string(first) + ", " + std::to_string(last) +
                   "] outside the " + std::to_string(n) + " frames");
  const Eigen::Index rows = vertices[0].rows();
  for (const auto& v : vertices)
    MOGRAS_CHECK(v.rows() == rows, "motion_quality: frames with different vertex counts");
  check_joint_counts(joints);
  for (int s = 0; s < 2; ++s) {
    MOGRAS_CHECK(!groups.soles[s].empty(), "motion_quality: a side without sole vertices");
    check_group(groups.soles[s], rows, "soles");
    check_group(groups.feet_lower_legs[s], rows, "feet_lower_legs");
  }

  MotionQuality q;
  // Floor penetration and floating, per frame.
  std::size_t foot_frames = 0, below_frames = 0;
  for (int f = first; f <= last; ++f) {
    const body::RowMatX3d& v = vertices[f];
    for (int s = 0; s < 2; ++s)
      for (std::uint32_t i : groups.feet_lower_legs[s]) {
        const double depth = -v(i, 2);
        if (depth > q.floor_penetration) {
          q.floor_penetration = depth;
          q.floor_penetration_frame = f;
        }
        const double below = surface.height(v(i, 0), v(i, 1)) - v(i, 2);
        ++foot_frames;
        if (below > 0) {
          ++below_frames;
          if (below > q.surface_depth) {
            q.surface_depth = below;
            q.surface_depth_frame = f;
          }
        }
      }
    double gap = std::numeric_limits<double>::infinity();
    for (int s = 0; s < 2; ++s)
      for (std::uint32_t i : groups.soles[s])
        gap = std::min(gap, v(i, 2) - surface.height(v(i, 0), v(i, 1)));
    gap = std::max(gap, 0.0);
    if (q.sole_gap_frame < 0 || gap > q.sole_gap) {
      q.sole_gap = gap;
      q.sole_gap_frame = f;
    }
    double lowest_foot = std::numeric_limits<double>::infinity();
    for (int s = 0; s < 2; ++s) {
      double lowest = std::numeric_limits<double>::infinity();
      for (std::uint32_t i : groups.soles[s]) lowest = std::min(lowest, v(i, 2));
      lowest_foot = std::min(lowest_foot, lowest);
    }
    if (lowest_foot > o.float_height) {
      ++q.floating_frames;
      if (q.floating_frame < 0 || lowest_foot > q.max_floating) {
        q.max_floating = lowest_foot;
        q.floating_frame = f;
      }
    }
  }

  q.surface_fraction = foot_frames ? double(below_frames) / double(foot_frames) : 0.0;

  // Skating: steps f-1 -> f inside the window.
  double speed_sum = 0.0;
  for (int f = first + 1; f <= last; ++f) {
    const body::RowMatX3d& a = vertices[f - 1];
    const body::RowMatX3d& b = vertices[f];
    for (int s = 0; s < 2; ++s)
      for (std::uint32_t i : groups.soles[s]) {
        if (!(a(i, 2) <= o.contact_height && b(i, 2) <= o.contact_height)) continue;
        const double dx = b(i, 0) - a(i, 0), dy = b(i, 1) - a(i, 1);
        const double speed = std::sqrt(dx * dx + dy * dy) * o.fps;
        ++q.skating_steps;
        speed_sum += speed;
        if (q.skating_steps == 1 || speed > q.max_skating) {
          q.max_skating = speed;
          q.skating_frame = f;
        }
      }
  }
  q.mean_skating = q.skating_steps ? speed_sum / double(q.skating_steps) : 0.0;

  // Joint jumps: centre frames in the window whose stencils lie inside [0, n).
  for (int f = std::max(first, 1); f <= std::min(last, n - 2); ++f) {
    const double jump = second_difference(joints[f - 1], joints[f], joints[f + 1], o.fps);
    if (q.velocity_jump_frame < 0 || jump > q.max_velocity_jump) {
      q.max_velocity_jump = jump;
      q.velocity_jump_frame = f;
    }
  }
  for (int f = std::max(first, 1); f <= std::min(last, n - 3); ++f) {
    const double jump =
        third_difference(joints[f - 1], joints[f], joints[f + 1], joints[f + 2], o.fps);
    if (q.acceleration_jump_frame < 0 || jump > q.max_acceleration_jump) {
      q.max_acceleration_jump = jump;
      q.acceleration_jump_frame = f;
    }
  }
  return q;
}

double velocity_jump(std::span<const std::vector<Vec3d>> joints, int f, double fps) {
  const int n = static_cast<int>(joints.size());
  MOGRAS_CHECK(f >= 0 && f < n, "velocity_jump: frame " + std::to_string(f) + " outside the " +
                                    std::to_string(n) + " frames");
  if (f == 0 || f == n - 1) return 0.0;
  MOGRAS_CHECK(joints[f - 1].size() == joints[f].size() && joints[f + 1].size() == joints[f].size(),
               "velocity_jump: frames with different joint counts");
  return second_difference(joints[f - 1], joints[f], joints[f + 1], fps);
}

}  // namespace mogras::eval
