#pragma once
// Approach infill: the frames from a walk frame (the boundary) to a static grasp pose, so that
// walk + infill + grasp is one continuous motion (the MOGRAS paper's section 3.4, built from
// kinematics instead of a learned infiller). World frame: +Z up, floor at z = 0, metres.
//
// - Boundary: a walk frame in double support (both feet planted) from which the grasp's pelvis
//   lies ahead: the root path never turns back (choose_boundary).
// - Root: a cubic Hermite curve per coordinate of the pelvis joint, from the walk's pelvis and
//   velocity at the boundary to the grasp's pelvis at rest; duration max(min_duration,
//   distance / speed, the time the steps need).
// - Rotations: every joint's local rotation is a cubic Hermite curve in the tangent space at
//   its boundary value (start slope: the walk's angular velocity; end: the grasp's rotation,
//   zero slope), so there is no velocity jump at either end. Fingers close over the last
//   (1 - hand_delay) of the infill.
// - Feet: a footstep plan from the boundary's footprints to the grasp's feet (alternating,
//   trailing foot first, decreasing step lengths); a planted foot is held exactly (ankle
//   position, ankle world rotation and toe rotation), a swinging foot follows a lifted arc, and
//   the legs are solved by a two-bone IK applied as the smallest change to the blended pose.
// The last frame is the grasp pose itself. Deterministic; no randomness.
// Details: docs/sequences.md; the rules in full at the top of motion/infill.cpp.
#include <array>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/motion/clip.hpp"

namespace mogras::motion {

struct InfillOptions {
  double speed = 0.6;         ///< m/s, mean pelvis speed: duration >= path length / speed
  double min_duration = 0.8;  ///< s
  double max_duration = 5.0;  ///< s; a longer infill is refused (InfillPlan::feasible)
  double max_travel = 0.8;    ///< m, longest travel of one foot in one step
  double min_swing = 0.25;    ///< s, shortest swing of a foot
  /// m/s, peak horizontal ankle speed of a swing, at most: a step of travel d swings at least
  /// 1.5 d / (0.7 max_swing_speed) (the smoothstep's peak over the travelling 70 %)
  double max_swing_speed = 4.0;
  double swing_fraction = 0.8;   ///< of a step's slot a foot swings (the rest is double support)
  double settle_fraction = 0.2;  ///< of the infill in the final stance (no step)
  double foot_clearance = 0.05;  ///< m, peak lift of a swinging ankle (less for short steps)
  double hand_delay = 0.4;       ///< fraction of the infill before the fingers start closing
  double arm_lead = 0.7;         ///< fraction of the infill by which the arms have the grasp's pose
  // Boundary choice.
  double max_turn = radians(90.0);  ///< rad, heading change and path direction off the walk
  double max_trim = 1.5;            ///< s, how far before the walk's end the boundary may lie
  double min_walk = 0.5;            ///< s, walk kept before the boundary, at least
  double plant_speed = 0.25;        ///< m/s, ankle speed below which a walk foot is planted
  /// m, ankle height above its stance height in the walk (the median height of its frames
  /// slower than plant_speed), at most
  double plant_height = 0.03;
};

/// Throws ConfigError naming the first bad option.
void validate(const InfillOptions& options);

/// Posed joints of every frame of a clip (body::forward_kinematics positions, transl
/// included) and the feet the infill needs.
struct WalkKinematics {
  std::vector<std::vector<Vec3d>> joints;         ///< [frame][joint], 55 joints
  std::vector<std::array<Mat3d, 2>> ankle_world;  ///< [frame][side] world rotation of the ankle
  std::vector<std::array<bool, 2>> planted;       ///< [frame][side], by plant_speed/height
  std::array<double, 2> stance_height{};          ///< m, [side]: median ankle height of slow frames
};
WalkKinematics walk_kinematics(const body::BodyModel& model, const body::ShapedBody& shaped,
                               const Clip& walk, const InfillOptions& options = {});

/// The outcome of the boundary search.
struct BoundaryChoice {
  int frame = -1;      ///< walk frame the infill starts from (-1: none)
  double forward = 0;  ///< m, grasp pelvis ahead of the boundary pelvis along its heading
  double lateral = 0;  ///< m, sideways
  double turn = 0;     ///< rad, heading change from the boundary to the grasp
  std::string reason;  ///< why no frame qualified ("" when one did)
};

/// The latest walk frame f, at most max_trim before the end and with at least min_walk
/// before it, at which both feet are planted and from which the pelvis moves forward to the
/// grasp. When no frame of that window has both feet planted (captured walks at 30 fps have
/// a double support of a frame or two, with both feet rolling), single-support frames
/// qualify instead: one foot planted and the other landing again within the walk (the infill
/// then finishes that swing along the walk's own trajectory). The rules at f: the grasp pelvis lies
/// ahead ((p_G - p_f) . d_f >= 0, d_f the heading at f), the path's direction and the heading
/// change are within max_turn, and the root curve's progress along d_f is monotone for the duration
/// infill_duration gives. latest >= 0: only frames f <= latest (to re-plan from an earlier frame).
BoundaryChoice choose_boundary(const body::BodyModel& model, const body::ShapedBody& shaped,
                               const Clip& walk, const WalkKinematics& kin,
                               const body::FullPose& grasp, const InfillOptions& options = {},
                               int latest = -1);

/// The latest frame within max_trim of the walk's end that choose_boundary's support rule
/// admits (double support, or single support with a landing when the window has no double
/// support; -1: none).
int last_double_support(const WalkKinematics& kin, double fps, const InfillOptions& options);

/// Walk frame after `frame` at which foot `side` (0 left, 1 right), not planted at `frame`,
/// is planted again (-1: not within the walk).
int landing_frame(const WalkKinematics& kin, int frame, int side);

/// Duration of an infill over a pelvis chord (m) with `steps` foot steps of at least `swing`
/// seconds each (<= 0: min_swing) after `busy` seconds of a swing being finished, in whole
/// frames.
double infill_duration(double distance, int steps, double fps, const InfillOptions& options,
                       double busy = 0.0, double swing = 0.0);

/// The infill frames and what was planned.
struct InfillPlan {
  bool feasible = false;
  std::string reason;                        ///< why not feasible
  int boundary = -1;                         ///< walk frame the infill starts from
  std::vector<body::FullPose> frames;        ///< frames after the boundary; the last is the grasp
  double duration = 0;                       ///< s
  double distance = 0;                       ///< m, pelvis path (horizontal chord)
  int steps = 0;                             ///< foot steps
  std::vector<std::array<bool, 2>> planted;  ///< [infill frame][side]
  double max_ik_error = 0;                   ///< m, largest ankle miss of a planted foot
  double min_progress_rate = 0;              ///< m/s, least pelvis speed along the boundary heading
  /// m/s, planned peak horizontal ankle speed of the swings (1.5 d / (0.7 swing) for the longest
  /// step; above max_swing_speed only where the forward-only root or max_duration cap the time)
  double swing_speed = 0;
};

/// The infill from walk frame `boundary` to `grasp` (55 rotations) at the walk's fps.
InfillPlan infill(const body::BodyModel& model, const body::ShapedBody& shaped, const Clip& walk,
                  const WalkKinematics& kin, int boundary, const body::FullPose& grasp,
                  const InfillOptions& options = {});

/// Horizontal unit heading of a pose: global orientation applied to +Z, projected (+X when
/// vertical).
Vec2d pose_heading(const body::FullPose& pose);

}  // namespace mogras::motion
