#pragma once
// Motion quality metrics of a posed sequence over a window of its frames: floor penetration,
// foot skating and floating (over the sole and foot vertex groups), and velocity and
// acceleration jumps of the joints (finite differences at the sequence's frame rate). World
// frame: +Z up, floor at z = 0, metres, seconds.
// Details: docs/sequence-metrics.md; the rules in full at the top of eval/motion_quality.cpp.
#include <cstddef>
#include <span>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/core/types.hpp"
#include "mogras/geometry/height_map.hpp"

namespace mogras::eval {

struct MotionQualityOptions {
  double fps = 30.0;
  double contact_height = 0.01;  ///< m: a sole vertex at or below this height is planted
  double float_height =
      0.05;  ///< m: a frame floats when both feet's lowest sole vertices are higher
};

/// OptionCheck("quality"): fps finite and > 0, both heights finite and in [0, 0.5] m.
void validate(const MotionQualityOptions& options);

struct MotionQuality {
  double floor_penetration = 0;  ///< m (>= 0): deepest groups.feet_lower_legs vertex below z = 0
  int floor_penetration_frame = -1;
  /// m (>= 0): deepest feet_lower_legs vertex below the local floor surface, max (h - z)
  double surface_depth = 0;
  int surface_depth_frame = -1;
  /// [0, 1]: fraction of the feet_lower_legs vertex-frames of the window below the surface
  double surface_fraction = 0;
  /// m (>= 0): max over frames of the lower foot's gap above the surface, min over the two
  /// sides of min over the sole of (z - h), clamped at 0 (the planted sole's height)
  double sole_gap = 0;
  int sole_gap_frame = -1;
  /// m/s: largest horizontal speed |dxy| fps of a sole vertex (groups.soles, both sides) that is
  /// at or below contact_height in both frames of the step
  double max_skating = 0;
  double mean_skating = 0;        ///< m/s: mean over those vertex-steps (0 if none)
  int skating_frame = -1;         ///< f of the worst step (f-1 -> f)
  std::size_t skating_steps = 0;  ///< the planted vertex-steps counted
  /// m: over frames, min over the two feet of the lowest sole vertex z, when that exceeds
  /// float_height (0 if no frame floats)
  double max_floating = 0;
  int floating_frames = 0;
  int floating_frame = -1;  ///< the frame of max_floating
  /// m/s: max over frames f (f-1, f+1 existing) and joints of |p(f+1) - 2 p(f) + p(f-1)| fps
  double max_velocity_jump = 0;
  int velocity_jump_frame = -1;
  /// m/s^2: max over f (f-1, f+2 existing) and joints of
  /// |p(f+2) - 3p(f+1) + 3p(f) - p(f-1)| fps^2
  double max_acceleration_jump = 0;
  int acceleration_jump_frame = -1;
};

/// Metrics over the frames [first, last] of a motion (last = -1: the last frame); every
/// difference stencil must lie inside [0, n) but is only counted when its centre frame f (as
/// defined above) lies in [first, last]: steps f-1 -> f count for f in (first, last]. Frames
/// are the posed vertices and joints of each frame (same count, same vertex count).
/// floor_surface (null or empty: the plane z = 0) is the local floor of the surface metrics.
/// Throws
/// mogras::Error for mismatched sizes or an out-of-range window.
MotionQuality motion_quality(std::span<const body::RowMatX3d> vertices,
                             std::span<const std::vector<Vec3d>> joints,
                             const body::VertexGroups& groups,
                             const MotionQualityOptions& options = {}, int first = 0, int last = -1,
                             const geometry::HeightMap* floor_surface = nullptr);

/// Velocity jump at one frame f: max over joints of |p(f+1) - 2 p(f) + p(f-1)| fps (0 when f
/// is the first or last frame). Throws mogras::Error for f outside [0, n) or frames with
/// different joint counts.
double velocity_jump(std::span<const std::vector<Vec3d>> joints, int f, double fps);

}  // namespace mogras::eval
