#pragma once
// A walking clip: SMPL-X body parameters per frame in the world frame of its source, which is
// Z-up and metres for every clip mogras holds (AMASS's convention; BVH and procedural clips
// are converted on load). Only the root and the 21 body joints move; hands, jaw and eyes are
// left at zero (relaxed). Frames are evenly spaced at `fps`.
//
// Facing: the body's forward direction in SMPL-X's canonical frame is +Z; a frame's forward
// direction in the world is global_orient applied to +Z, projected onto the x-y plane.
// Moving a clip rigidly uses body::move_rigidly (rotation about the rest pelvis, docs/body.md).
#include <array>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/skeleton.hpp"
#include "mogras/core/types.hpp"

namespace mogras::motion {

struct ClipFrame {
  Vec3d transl = Vec3d::Zero();
  Vec3d global_orient = Vec3d::Zero();
  std::array<Vec3d, body::kNumBodyJoints> body;  ///< body_pose, joints 1..21
  ClipFrame() { body.fill(Vec3d::Zero()); }
};

struct Clip {
  std::string id;             ///< stable and unique in a library, e.g. "procedural/0003"
  std::string source;         ///< "procedural", "amass" or "bvh"
  std::string file;           ///< the file it came from (empty for procedural clips)
  std::string gender;         ///< as the source states it ("male", "female", "neutral"), or empty
  double fps = 30.0;          ///< frames per second
  std::vector<double> betas;  ///< body shape the clip was made for (may be empty: mean shape)
  std::vector<ClipFrame> frames;

  int num_frames() const { return static_cast<int>(frames.size()); }
  /// (num_frames - 1) / fps: the time from the first to the last frame, seconds.
  double duration() const;
};

/// SMPL-X parameters of frame `f` (hands relaxed at zero), with the clip's betas.
body::BodyPose frame_pose(const Clip& clip, int f);
/// The same as a model-independent pose (55 rotations).
body::FullPose frame_full_pose(const ClipFrame& frame);

/// Unit forward direction of a frame in the x-y plane (global_orient applied to +Z).
/// Returns +X when the body looks straight up or down.
Vec2d forward_direction(const ClipFrame& frame);

/// The clip moved by the rigid motion x -> R x + t (R a rotation), with `rest_pelvis` the
/// shaped rest pelvis of the body the clip is posed with (body::rest_pelvis).
Clip moved_rigidly(const Clip& clip, const Vec3d& rest_pelvis, const Mat3d& R, const Vec3d& t);

/// Frames [first, last] (inclusive); throws mogras::Error for an empty or out-of-range span.
Clip sub_clip(const Clip& clip, int first, int last);

/// The last frames of the clip spanning at most `seconds`: frames [n - 1 - m, n - 1] with
/// m = floor(seconds fps + 1e-9) (the whole clip if it is shorter). The end of a walk is what
/// the alignment uses (it stands at the receptacle), so long clips keep their end.
Clip last_seconds(const Clip& clip, double seconds);

/// HUMANISE's resampling: keep every stride-th frame, stride = max(1, int(fps / target_fps));
/// the new rate is fps / stride. Throws mogras::Error for non-positive rates.
Clip resample_by_stride(const Clip& clip, double target_fps);

/// Checks a clip: at least one frame, positive finite fps, finite parameters. Throws
/// mogras::InputError naming clip.file (or clip.id) and the first bad frame.
void validate(const Clip& clip);

}  // namespace mogras::motion
