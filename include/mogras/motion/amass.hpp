#pragma once
// AMASS clips (SMPL+H `*_poses.npz` and SMPL-X `*_stageii.npz`) as motion::Clip, read through
// io::NpzReader and resampled to a target rate.
// Details: docs/motion.md; the layouts in full at the top of motion/amass.cpp.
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
