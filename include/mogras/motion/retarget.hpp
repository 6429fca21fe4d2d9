#pragma once
// Retargeting a tracked skeleton onto the body model: fit the model's pose (transl,
// global_orient, the 21 body joints) to target positions of some of its joints, frame by
// frame, by Levenberg-Marquardt on the analytic joint Jacobian (body/jacobian.hpp).
//
// Why directions: the source skeleton's bone lengths and proportions differ from the model's
// (CMU's thorax is short, its hip joints sit forward of the pelvis, ...), so fitting absolute
// positions would bend the model's limbs to make up for the length differences (a longer
// source leg straightens the model's knee). Instead the fit matches, for every mapped segment,
// the model segment to the source segment's DIRECTION at the model's own length, and only the
// pelvis to a position. Residuals (metres), per frame:
//   root       w_root (p_pelvis - s q_pelvis)
//   segment    (p_b - p_a) - |J_b - J_a| unit(q_b - q_a)    for each mapped joint b, a its
//              nearest mapped ancestor in the SMPL-X tree; the two hips (when both are mapped
//              under the pelvis) form one segment right_hip -> left_hip instead, so a source
//              whose hip joints sit forward of or below its root does not tilt the pelvis.
//              Segments whose source length is below 1e-6 m in a frame are skipped there.
//              Feet (ankle -> foot) with a source rest pose: skeletons put the foot joint at
//              different heights (CMU's toe base is 10 deg below its ankle at rest, SMPL-X's
//              ~20 deg), so both rest poses are taken as flat-footed and the source direction's
//              elevation is raised by (model rest elevation - source rest elevation), keeping
//              its heading; otherwise the model's soles would tilt toe-up by the difference.
//   prior      sqrt(pose_prior) theta_k, k = 1..21 (keeps undetermined twists and unmapped
//              joints near the rest pose)
// p = posed model joints, J = shaped rest joints, q = source positions, s = body_scale (the
// model's leg length / the source's, hip-knee-ankle over both sides at frame 0; all mapped
// segments if the legs are not mapped), so the pelvis trajectory is scaled like the legs and
// the feet do not slide. Joint limits: after every step each body joint's axis-angle is
// clamped into body::smplx_joint_limits() (projected LM). Frame 0 starts from the rest pose
// rigidly aligned to the targets (Kabsch over the mapped joints about the pelvis); every later
// frame starts from the previous frame's solution, translated by the pelvis target's motion.
//
// Floor: after the fit the clip is shifted along z so that the lowest sole vertex over the
// planted frames is at z = 0. A foot is planted in a frame when the horizontal speed of its
// sole vertices' centroid (central differences) is below planted_speed. If no frame is planted
// the lowest sole vertex of all frames is used, with a warning. Before the shift, a tilted
// capture floor is levelled (level_floor): a line z = a + b t is fitted by least squares to
// the lowest sole points of the planted feet, t their coordinate along the main horizontal
// direction u of those points, and the whole clip is turned by atan(b) about the horizontal
// axis z x u through their centroid (body::move_rigidly), when the points spread over at
// least level_min_extent along u and the tilt is at most level_max_tilt. (The CMU example
// walk's floor rises ~5 cm over its 3.7 m: ~0.8 deg.) The planted flags are recomputed after
// the turn. Then the clip is shifted so the lowest planted sole vertex is at z = 0, and a
// second pass (contact_weight > 0) refits every frame from its first-pass pose with one more
// residual per planted foot, contact_weight * z of its lowest sole vertex (vertex Jacobian),
// to the targets moved like the clip; the shift is then recomputed over the same planted set
// (the final shift puts the lowest planted sole vertex at z = 0 again). The source's pelvis
// height and leg lengths rarely agree with the model's to the centimetre through a stance,
// which the first pass alone leaves as feet floating or sinking by a few centimetres.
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
  double body_scale = 0.0;  ///< s above; 0 = measured from the legs
  bool joint_limits = true;
  bool floor = true;            ///< shift to the floor (needs sole vertices)
  double planted_speed = 0.3;   ///< m/s
  bool level_floor = true;      ///< remove a tilt of the capture floor (see above)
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
