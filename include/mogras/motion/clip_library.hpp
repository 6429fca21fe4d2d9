#pragma once
// The run's walking clips from every source, with stable ids and a deterministic choice.
//
// Sources and ids:
// - procedural walks i = 0 .. procedural_count - 1: "procedural/%04d"; speed, step length,
//   arm swing, turning rate, duration and phase drawn (uniform, in that order) from
//   Rng({seed, hash_string("walk"), i}) within the ranges below; other gait options from
//   `gait` (its betas are the walker's shape; fps = target_fps).
// - AMASS files: "amass/<file stem>" (load_amass_clip at target_fps).
// - BABEL files: "babel/<babel_sid>/<piece>" (load_babel_walks under amass_root).
// - BVH files: "bvh/<file stem>" (load_bvh_clip onto the body model at target_fps).
// A second clip with an id already taken gets "~2", "~3", ... appended (in input order).
//
// Durations: a clip longer than max_duration is cut to its last max_duration seconds
// (last_seconds: the end of the walk is what alignment places at the receptacle); a clip
// shorter than min_duration is not used and recorded in `failures`. Betas: AMASS/BABEL betas
// beyond the body model's shape space are dropped (the model cannot use them).
//
// Failures: a source that cannot be read (missing file, bad data, BVH retarget error, a
// BABEL entry) is recorded as (file, reason) and the library is built from the rest.
// Clips are sorted by id (byte order), so the library is the same for the same inputs
// whatever order the files are listed in (except the "~n" suffixes).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/motion/amass.hpp"
#include "mogras/motion/babel.hpp"
#include "mogras/motion/bvh_clip.hpp"
#include "mogras/motion/clip.hpp"
#include "mogras/motion/gait.hpp"

namespace mogras::motion {

struct ClipLibraryOptions {
  std::uint64_t seed = 0;
  int procedural_count = 12;
  std::array<double, 2> speed{0.9, 1.5};          ///< m/s
  std::array<double, 2> step_length{0.55, 0.75};  ///< m
  std::array<double, 2> arm_swing{0.15, 0.4};     ///< rad
  std::array<double, 2> turn_rate{-0.4, 0.4};     ///< rad/s
  std::array<double, 2> duration{1.5, 4.0};       ///< s
  GaitOptions gait;  ///< the rest of the procedural walks' options (and their betas)

  std::vector<std::string> amass_files;
  std::vector<std::string> babel_files;
  std::string amass_root;  ///< BABEL feat_p paths are relative to it
  std::vector<std::string> bvh_files;
  BvhClipOptions bvh;  ///< its target_fps is replaced by target_fps

  double min_duration = 1.0;  ///< s
  double max_duration = 4.0;  ///< s
  double target_fps = 30.0;
};

/// Throws mogras::ConfigError naming the first bad option.
void validate(const ClipLibraryOptions& options);

struct ClipLibrary {
  std::vector<Clip> clips;  ///< sorted by id
  std::vector<ClipFailure> failures;
  /// Index of a clip id, or -1.
  int find(const std::string& id) const;
};

ClipLibrary build_clip_library(const body::BodyModel& model, const ClipLibraryOptions& options);

/// Uniform choice: index rng.uniform_int(0, n - 1). Throws mogras::Error for an empty library.
int pick_clip_index(const ClipLibrary& library, Rng& rng);
const Clip& pick_clip(const ClipLibrary& library, Rng& rng);

}  // namespace mogras::motion
