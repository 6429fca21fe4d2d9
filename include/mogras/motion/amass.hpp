#pragma once
// AMASS clips (FORMATS.md, "AMASS motion clips") as motion::Clip, read through io::NpzReader.
//
// Layout, detected from the keys:
// - SMPL-X (`*_stageii.npz`): `root_orient` (N, 3), `pose_body` (N, 63), `trans` (N, 3),
//   `betas` (B), rate `mocap_frame_rate`; `poses`, `pose_hand`, `pose_jaw`, `pose_eye` ... are
//   ignored. Chosen when `root_orient` or `pose_body` is present.
// - SMPL+H (`*_poses.npz`): `poses` (N, 156) = root 3 + body 63 + hands 90 (only the first 66
//   columns are read; any width >= 66 is accepted), `trans` (N, 3), `betas` (B), rate
//   `mocap_framerate`. Chosen otherwise.
// - Either: the rate may use either spelling (the layout's own first); `gender` (optional) is
//   a 0-d or one-element str or bytes array, stored in Clip::gender.
// The first 22 joints (root + 21 body joints) are SMPL-X's body joints: global_orient = the
// root's 3 values, body = the next 63. AMASS's world is kept (Z-up, metres). The clip is
// resampled to target_fps by stride (resample_by_stride: stride = max(1, int(fps / target))),
// so frame f of the result is frame f * stride of the file.
//
// Errors (mogras::InputError naming the file and the key): a missing key (listing what the
// layout needs), a wrong shape, N = 0, a non-float dtype for a pose/trans/betas array, a
// non-numeric rate, non-finite values (naming the frame), a non-positive rate, `gender` that is
// not a string.
#include <filesystem>
#include <string>

#include "mogras/motion/clip.hpp"

namespace mogras::motion {

struct AmassOptions {
  double target_fps = 30.0;  ///< resampled by stride; <= 0 keeps the file's rate
  /// Betas kept: -1 all of the file's, 0 none (mean shape), k the first min(k, B).
  int num_betas = -1;
};

/// The clip with id "amass/<file stem>", source "amass", file = path.
Clip load_amass_clip(const std::filesystem::path& path, const AmassOptions& options = {});

}  // namespace mogras::motion
