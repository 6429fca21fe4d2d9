#pragma once
// Procedural walks: a parametric gait on the body model's own skeleton (rest joints of
// body::shape_body(model, betas)), returned as a motion::Clip in a Z-up world.
//
// World and facing. global_orient = Rz(heading) * Rz(90 deg) * Rx(90 deg) * (pelvis yaw
// oscillation): Rz(90) Rx(90) is the canonical rotation taking SMPL-X's +Y up to +Z and its
// facing +Z to world +X, so heading 0 walks along +X; the heading grows at turn_rate (rad/s,
// positive = counter-clockwise seen from above = turning left) along a constant-curvature path
// of the pelvis centre line that starts at the origin at t = 0 (frame 0 is at the origin up to
// the lateral sway). The floor is z = 0: the lowest rest vertex of the shaped body touches it
// when the foot is flat.
//
// Timing. step length L (m) and speed v (m/s) fix the step time L / v, the stride time
// T = 2 L / v and the cadence 60 v / L steps/min (or cadence given, L = 60 v / cadence).
// The left heel strikes at t = -phase T + k T, the right one half a stride later; each foot
// is planted for duty_factor T and swings for the rest.
//
// Footprints. The k-th planting of a foot is at the centre-line point of its mid-stance time
// (heel strike + duty_factor T / 2), offset sideways by +-step_width / 2, the foot turned to
// the heading there. A planted foot is flat and does not move at all: its ankle joint is
// exactly at the footprint (height: the rest ankle above the rest floor) and its world
// rotation is Rz(foot heading) * canonical. A swinging foot stays flat, rises
// foot_clearance (2 s - s^2), s = sin(pi u) (u the swing fraction), and travels to the next
// footprint during u in [lift_fraction, 1 - lift_fraction] (position and heading along a
// cubic whose end slopes make the foot start and end its travel at about the walking speed,
// so it neither trails the hip after lift-off nor waits ahead of it), so the sole leaves and
// meets the floor vertically.
//
// Legs: analytic two-bone IK (hip-knee-ankle, bone lengths of the rest skeleton) with the knee
// in the plane through the hip-ankle line and the foot's forward direction; the hip and shin
// frames come from that plane, the ankle rotation then gives the foot's target orientation.
// Pelvis height (vertical bob): at each frame, h_s = the highest pelvis for which planted foot
// s's ankle is at max_leg_extension (thigh + shin) from the hip (the rigid-leg arc over the
// foot), h = soft-min(rest pelvis height, h_s over the planted feet) with
// softmin(x) = min - k log sum exp(-(x_i - min) / k), k = 1 cm (smooth, never above any h_s);
// then h <- h_low + bob_fraction (h - h_low), h_low the lowest h of the clip. So planted ankles
// are always reached exactly (ConfigError if a step is too long for the leg), the pelvis is
// highest at mid-stance and lowest in double support (two bobs per stride), and the stance
// knee stays nearly at one flexion (which keeps the shin, and the sole vertices skinned to
// it, from sweeping the floor).
//
// Pelvis: lateral sway toward the planted foot sway_amplitude cos(2 pi (t - m_left) / T), yaw
// oscillation (the hip of the forward leg forward). The spine turns the thorax against the
// pelvis, the neck keeps the head on the heading. Arms: lowered by arm_down from the T-pose,
// swinging about the lateral axis with amplitude arm_swing, opposite to the leg of their side
// (left arm forward when the right heel strikes), elbows flexed by elbow_flexion (more when
// the arm is forward). Fingers, jaw and eyes stay at zero.
#include <array>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/motion/clip.hpp"

namespace mogras::motion {

struct GaitOptions {
  double speed = 1.2;         ///< m/s, mean speed of the pelvis along its path
  double step_length = 0.65;  ///< m, distance between successive left and right footprints
  double cadence = 0.0;       ///< steps/min; used (and L derived) only when step_length = 0
  double arm_swing = 0.3;     ///< rad, amplitude of the shoulder swing
  double turn_rate = 0.0;     ///< rad/s, heading change (+: left, counter-clockwise)
  double duration = 2.0;      ///< s, first to last frame (0.2 .. 10)
  double fps = 30.0;
  std::vector<double> betas;        ///< body shape (empty: mean shape); stored in the clip
  double heading = 0.0;             ///< rad, initial walking direction about +Z (0: +X)
  double phase = 0.0;               ///< gait phase at t = 0, fraction of a stride in [0, 1)
  double duty_factor = 0.6;         ///< fraction of a stride a foot is planted (0.5 .. 0.8)
  double foot_clearance = 0.06;     ///< m, peak lift of a swinging foot
  double lift_fraction = 0.05;      ///< of the swing spent lifting / setting down vertically
  double step_width = 0.0;          ///< m, lateral ankle separation; 0 = the rest ankles'
  double bob_fraction = 0.6;        ///< of the rigid-leg pelvis arc kept (0: level pelvis)
  double sway_amplitude = 0.02;     ///< m, pelvis lateral sway
  double pelvis_yaw = 0.07;         ///< rad, amplitude of the pelvis rotation about the vertical
  double arm_down = 1.3;            ///< rad, arms lowered from the T-pose
  double elbow_flexion = 0.25;      ///< rad
  double max_leg_extension = 0.98;  ///< planted hip-ankle distance / (thigh + shin), at most
};

/// Throws mogras::ConfigError naming the first bad option.
void validate(const GaitOptions& options);

/// What the generator planned, per frame (for tests and diagnostics).
struct GaitInfo {
  double step_length = 0.0;    ///< m
  double cadence = 0.0;        ///< steps/min
  double stride_time = 0.0;    ///< s
  double pelvis_height = 0.0;  ///< m, mean pelvis joint height
  double floor_offset = 0.0;   ///< rest floor height (lowest shaped vertex y, canonical)
  std::vector<std::array<bool, 2>> planted;        ///< [frame][side] (0 left, 1 right)
  std::vector<std::array<Vec3d, 2>> ankle_target;  ///< [frame][side], world
  double max_planted_ik_error = 0.0;  ///< m, ankle reached vs target over planted frames
};

/// A procedural walk on `model` (id "procedural", source "procedural", fps = options.fps,
/// frames round(duration fps) + 1). Deterministic: no randomness inside.
Clip make_walk(const body::BodyModel& model, const GaitOptions& options = {},
               GaitInfo* info = nullptr);

}  // namespace mogras::motion
