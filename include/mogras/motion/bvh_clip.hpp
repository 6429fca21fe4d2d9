#pragma once
// A BVH file as a walking clip: parsed by io::read_bvh, mapped onto the SMPL-X body joints by a
// joint-name preset (cmu, mixamo, humanik, upperleg, smplx; "auto" picks the best) or, when no
// preset maps the legs, by the skeleton's topology, and options.joint_map, converted to a Z-up
// world in metres (up axis and unit detected from the rest pose when not given), and
// retargeted onto the body model frame by frame (motion/retarget.hpp), then resampled to
// target_fps. Any skeleton, units and channel layout.
// Details: docs/motion-bvh.md; the steps in full at the top of motion/bvh_clip.cpp.
#include <map>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/io/bvh.hpp"
#include "mogras/motion/clip.hpp"
#include "mogras/motion/retarget.hpp"

namespace mogras::motion {

struct BvhClipOptions {
  /// Joint map: a name preset "cmu", "mixamo" (alias "static_root"), "humanik", "upperleg",
  /// "smplx"; "topology" (from the rest pose); or "auto": the name preset mapping the most
  /// joints, the topology map when none maps the pelvis, hips, knees and ankles
  /// (docs/motion-bvh.md).
  std::string preset = "auto";
  /// BVH joint name -> SMPL-X joint name; entries override the preset's. The value "" or
  /// "none" unmaps the BVH joint.
  std::map<std::string, std::string> joint_map;
  /// Metres per BVH unit; 0 = detect from the rest pose height (with a warning).
  double unit_scale = 0.0;
  /// "y", "z" or "auto" (detected from the rest pose, with a warning).
  std::string up_axis = "auto";
  double target_fps = 30.0;    ///< resampled by stride (resample_by_stride)
  int max_iterations = 30;     ///< per frame, Levenberg-Marquardt
  double pose_prior = 1e-4;    ///< weight keeping undetermined rotations near zero
  double body_scale = 0.0;     ///< trajectory scale (model / BVH leg length); 0 = measured
  bool floor = true;           ///< shift so the planted soles touch z = 0
  double planted_speed = 0.3;  ///< m/s, sole centroid speed below which a foot is planted
  bool level_floor = true;     ///< level a tilted capture floor (retarget.hpp)
  std::vector<double> betas;   ///< body shape to fit with (stored in the clip); empty = mean
  /// Drop frame 0 when it is a reference pose: its mean pelvis-relative joint change to frame
  /// 1 exceeds 5 times the median frame-to-frame change and 2 cm (cgspeed's CMU files start
  /// with a T-pose frame at frame 1's root position).
  bool drop_reference_frame = true;
};

/// Throws mogras::ConfigError naming the first bad option: preset and up_axis one of their
/// names, unit_scale >= 0, target_fps > 0, max_iterations >= 1, pose_prior >= 0,
/// body_scale >= 0, planted_speed > 0 (joint_map entries are checked against the file).
void validate(const BvhClipOptions& options);

struct RetargetReport {
  int frames = 0;                    ///< source frames fitted
  bool dropped_first_frame = false;  ///< a leading reference pose was dropped
  int mapped_joints = 0;             ///< model joints with a BVH target (pelvis included)
  std::string preset;                ///< used ("cmu", ..., "topology")
  /// One line: which map was used and why ("joint map: preset cmu (auto; ...), 19 joints
  /// mapped"); logged as info, or as a warning (in `warnings`) for the topology map.
  std::string map_choice;
  std::vector<std::pair<std::string, std::string>> joint_map;  ///< BVH -> SMPL-X, used
  double unit_scale = 0.0;                                     ///< used, m per BVH unit
  char up_axis = 'y';                                          ///< used
  double stature_estimate = 0.0;  ///< m, from the rest pelvis height (0.55 of the stature)
  double source_fps = 0.0;
  double body_scale = 1.0;   ///< used (model / BVH leg length)
  double floor_shift = 0.0;  ///< m added to transl.z
  double floor_tilt = 0.0;   ///< degrees the clip was turned to level a tilted capture floor
  double mean_error = 0.0, max_error = 0.0;  ///< m, fitted joints vs scaled BVH joints
  double mean_direction_error = 0.0, max_direction_error = 0.0;  ///< degrees, per segment
  double mean_iterations = 0.0;
  int planted_frames = 0;
  std::vector<std::array<double, 2>> sole_height;  ///< per source frame, [side], after the shift
  std::vector<std::array<bool, 2>> planted;        ///< per source frame, [side]
  std::vector<std::string> warnings;
};

/// Phase 1 alone: the joint map bvh_to_clip would use (same errors, no fit).
struct BvhJointMap {
  std::string preset;                                          ///< as RetargetReport::preset
  std::string map_choice;                                      ///< as RetargetReport::map_choice
  std::vector<std::pair<std::string, std::string>> joint_map;  ///< BVH -> SMPL-X
};
BvhJointMap map_bvh_joints(const io::Bvh& bvh, const BvhClipOptions& options = {});

/// Throws mogras::InputError naming the file and the place for a malformed BVH, and
/// mogras::ConfigError for a bad option (unknown preset, map naming unknown joints).
Clip load_bvh_clip(const std::string& path, const body::BodyModel& model,
                   const BvhClipOptions& options = {}, RetargetReport* report = nullptr);
/// The same with the model's vertex groups already made (make_vertex_groups takes ~0.1 s).
Clip load_bvh_clip(const std::string& path, const body::BodyModel& model,
                   const body::VertexGroups& groups, const BvhClipOptions& options = {},
                   RetargetReport* report = nullptr);
/// A parsed BVH (its `source` names the file in errors and becomes the clip's file).
Clip bvh_to_clip(const io::Bvh& bvh, const body::BodyModel& model, const body::VertexGroups& groups,
                 const BvhClipOptions& options = {}, RetargetReport* report = nullptr);

}  // namespace mogras::motion
