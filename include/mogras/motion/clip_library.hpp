#pragma once
// The run's walking clips from every source (procedural walks, AMASS, BABEL, BVH), with stable
// ids ("procedural/%04d", "amass/<stem>", "babel/<sid>/<piece>", "bvh/<stem>"), durations
// trimmed to [min_duration, max_duration], failures recorded per source, sorted by id.
// Details: docs/motion.md; the rules in full at the top of motion/clip_library.cpp.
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
