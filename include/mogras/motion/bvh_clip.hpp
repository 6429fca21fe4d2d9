#pragma once
// A BVH file as a walking clip: parsed by io::read_bvh, converted to a Z-up world in metres,
// and retargeted onto the body model by fitting the model's joints to the BVH joint positions
// frame by frame (motion/retarget.hpp). Any skeleton, units and channel layout.
#include <map>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/motion/clip.hpp"

namespace mogras::motion {

struct BvhClipOptions {
  /// Joint-name map preset: "cmu" (Hips root, LHipJoint/LeftUpLeg/...), "static_root" (a
  /// static root above the hips), or "auto" (chosen from the joint names).
  std::string preset = "auto";
  /// BVH joint name -> SMPL-X joint name; entries override the preset's.
  std::map<std::string, std::string> joint_map;
  /// Metres per BVH unit; 0 = detect from the rest pose height (with a warning).
  double unit_scale = 0.0;
  /// "y", "z" or "auto" (detected from the rest pose, with a warning).
  std::string up_axis = "auto";
  double target_fps = 30.0;  ///< resampled by stride (resample_by_stride)
  int max_iterations = 30;   ///< per frame, Gauss-Newton / LM
  double pose_prior = 1e-3;  ///< weight keeping unmapped joints near zero
};

struct RetargetReport {
  int frames = 0;
  int mapped_joints = 0;
  double unit_scale = 0.0;  ///< used
  char up_axis = 'y';       ///< used
  double mean_error = 0.0, max_error = 0.0;  ///< m, fitted joints vs BVH joints
  std::vector<std::string> warnings;
};

/// Throws mogras::InputError naming the file and the place for a malformed BVH, and
/// mogras::ConfigError for a bad option (unknown preset, map naming unknown joints).
Clip load_bvh_clip(const std::string& path, const body::BodyModel& model,
                   const BvhClipOptions& options = {}, RetargetReport* report = nullptr);

}  // namespace mogras::motion
