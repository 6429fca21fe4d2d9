#pragma once
// Retargeting a tracked skeleton onto the body model: fit the model's pose (transl,
// global_orient, the 21 body joints) to target positions of some of its joints, frame by
// frame, by Levenberg-Marquardt on the analytic joint Jacobian (body/jacobian.hpp). The fit
// matches segment directions at the model's own lengths (and the pelvis position), within the
// joint limits; the clip is then levelled, put on the floor and refitted with the planted feet
// held on it.
// Details: docs/motion-bvh.md; the residuals and floor rules in full at the top of
// motion/retarget.cpp.
#include <array>
#include <span>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/motion/clip.hpp"

namespace mogras::motion {

/// Target positions of model joints per frame, in the clip's world (Z-up, metres).
struct JointTrack {
  std::vector<int> joints;                 ///< model joints 0..21, distinct; the pelvis required
  std::vector<std::vector<Vec3d>> frames;  ///< [frame][i]: target of joints[i]
  /// Optional rest pose of the source skeleton (same world and units), for the feet's
  /// calibration; empty = none.
  std::vector<Vec3d> rest;
  double fps = 30.0;
};

struct RetargetOptions {
  int max_iterations = 30;   ///< LM iterations per frame
  double pose_prior = 1e-4;  ///< weight of sum |theta_k|^2 over the body joints (m^2 / rad^2)
  double root_weight = 1.0;
  double body_scale = 0.0;  ///< trajectory scale s; 0 = measured from the legs
  bool joint_limits = true;
  bool floor = true;            ///< shift to the floor (needs sole vertices)
  double planted_speed = 0.3;   ///< m/s
  bool level_floor = true;      ///< remove a tilt of the capture floor (retarget.cpp)
  double contact_weight = 3.0;  ///< second pass: planted soles held on z = 0; 0 = no second pass
  /// Second pass, clips with planted feet: a frame with no planted foot whose lower foot's
  /// lowest sole vertex is below this height (after the floor shift) holds that foot on the
  /// floor too (walks always touch the ground; the gap is a fitting artefact near heel
  /// strike). 0 = off.
  double ground_max_height = 0.06;       ///< m
  double level_min_extent = 1.0;         ///< m, planted soles spread needed to level
  double level_max_tilt = radians(5.0);  ///< rad; larger tilts are left alone (warning)
  double step_tolerance = 1e-7;
};

/// Throws ConfigError naming the first bad option: max_iterations >= 1, pose_prior >= 0,
/// root_weight > 0, body_scale >= 0, planted_speed > 0.
void validate(const RetargetOptions& options);

struct RetargetResult {
  std::vector<ClipFrame> frames;  ///< floor shift included
  double body_scale = 1.0;        ///< used
  double floor_shift = 0.0;       ///< m added to every frame's transl.z
  double floor_tilt = 0.0;        ///< degrees the clip was turned to level the floor
  double foot_pitch = 0.0;        ///< degrees added to the source feet's elevation (last foot)
  /// |p_j - s q_j| over the mapped joints and frames, q moved like the clip (levelled and
  /// shifted) (m). It contains the skeletons' proportion differences, which the direction
  /// fit does not remove.
  double mean_error = 0.0, max_error = 0.0;
  /// Angle between each fitted model segment and its target direction (degrees).
  double mean_direction_error = 0.0, max_direction_error = 0.0;
  double mean_iterations = 0.0;                    ///< LM iterations per frame, both passes
  int planted_frames = 0;                          ///< frames with at least one planted foot
  std::vector<std::array<double, 2>> sole_height;  ///< [frame][side] lowest sole vertex z, shifted
  std::vector<std::array<bool, 2>> planted;        ///< [frame][side]
  std::vector<std::string> warnings;
};

/// Throws mogras::Error for a malformed track (no pelvis, joint outside 0..21, ragged frames).
/// `soles` ([Side] vertex lists, e.g. body::VertexGroups::soles) are needed when
/// options.floor is set.
RetargetResult retarget_joint_track(const body::BodyModel& model, std::span<const double> betas,
                                    const JointTrack& track,
                                    const std::array<body::VertexList, 2>& soles,
                                    const RetargetOptions& options = {});

}  // namespace mogras::motion
