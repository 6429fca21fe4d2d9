#pragma once
// Procedural walks: a parametric gait on the body model's own skeleton (rest joints of
// body::shape_body(model, betas)), returned as a motion::Clip in a Z-up world: a pelvis path at
// the given speed and turning rate, planted feet on footprints (two-bone IK), swinging arms.
// Deterministic: no randomness inside.
// Details: docs/motion.md; the rules in full at the top of motion/gait.cpp.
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
