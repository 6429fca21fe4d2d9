#pragma once
// Train / validation / test splits of a run's dataset (docs/dataset.md, "Splits"): every scene
// of the catalogue is in exactly one split and every object of the library in at most one, so
// that the object sets of the three splits are disjoint; the placement of a scene only uses the
// objects of the scene's split. The assignment is a pure function of the seed and the set of
// ids: the ids are ordered by a hash of (seed, id) and cut at counts fixed by the proportions
// (largest remainders), so it does not depend on ranks, on the order of the input or on which
// rank reads what. Scenes may instead be given by lists of scene ids, one file per split.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

inline constexpr int kNumSplits = 3;
inline constexpr std::uint8_t kNoSplit = 255;  ///< an object of no split
/// "train", "val", "test": the names of the split codes 0, 1, 2.
const std::array<std::string, kNumSplits>& split_names();

struct SplitOptions {
  bool enabled = true;  ///< false: every scene and object in train
  /// Weights of the scenes per split (normalised; the paper: 427 / 27 / 53 scenes).
  std::array<double, kNumSplits> scene_weights{427, 27, 53};
  /// Weights of the objects per split (the paper: 37 / 4 / 6 objects).
  std::array<double, kNumSplits> object_weights{37, 4, 6};
  std::uint64_t seed = 0;
  /// Optional files of scene ids, one per split ("" = none). When any is given the scenes are
  /// split by the lists (every scene of the run must be in exactly one), the objects still by
  /// object_weights.
  std::array<std::string, kNumSplits> lists;
};

/// Throws ConfigError naming the key: weights finite and >= 0 with a positive sum (scenes and
/// objects each); with lists, no list named twice.
void validate(const SplitOptions& options);

/// Items per split for n items and these weights: floor of n * w / sum, the rest one each to
/// the largest remainders (ties: the lower split). Sums to n.
std::array<std::size_t, kNumSplits> split_counts(std::size_t n,
                                                 const std::array<double, kNumSplits>& weights);

/// Split code (0, 1, 2) of each id, in the order of `ids`: the ids sorted by a 64-bit hash of
/// (seed, salt, id) (ties by id) are cut at split_counts. The result for an id depends on the
/// set of ids, not on their order. Ids must be distinct.
std::vector<std::uint8_t> assign_by_hash(const std::vector<std::string>& ids,
                                         const std::array<double, kNumSplits>& weights,
                                         std::uint64_t seed, std::uint64_t salt);

/// Reads a list of scene ids: one per line; blank lines and `#` comments are skipped,
/// surrounding whitespace is trimmed. Throws InputError naming the file and line for a line
/// with more than one word, a character outside [A-Za-z0-9_.-], or an id listed twice, and
/// for a file that cannot be read.
std::vector<std::string> read_scene_list(const std::filesystem::path& path);

/// Split code of each object id (assign_by_hash with the object weights; all 0 when the splits
/// are disabled). The objects of assign_splits.
std::vector<std::uint8_t> assign_object_splits(const std::vector<std::string>& object_ids,
                                               const SplitOptions& options);

struct SplitAssignment {
  std::string source;  ///< "proportions", "lists" or "none" (splits disabled)
  /// Fraction of the scenes in each split (the normalised weights, or with lists the counts).
  std::array<double, kNumSplits> proportions{};
  std::array<double, kNumSplits> object_proportions{};      ///< normalised object weights
  std::vector<std::uint8_t> scene_split;                    ///< per scene id, 0..2
  std::vector<std::uint8_t> object_split;                   ///< per object id, 0..2 or kNoSplit
  std::array<std::size_t, kNumSplits> scenes{}, objects{};  ///< counts per split
  std::vector<std::string> warnings;  ///< empty splits, splits with scenes but no object
};

/// Splits the scenes and objects of a run. Throws ConfigError for a list that leaves a scene
/// out or names it in two splits (and InputError from read_scene_list). Warns (in the result)
/// for a split without scenes and for a split with scenes but no object; never puts an object
/// in two splits.
SplitAssignment assign_splits(const std::vector<std::string>& scene_ids,
                              const std::vector<std::string>& object_ids,
                              const SplitOptions& options);

/// assign_splits on rank 0 (which alone reads the list files), broadcast to every rank; an
/// error is raised on every rank as a ConfigError carrying its message. The warnings are in
/// the result on every rank.
SplitAssignment assign_splits_collective(const std::vector<std::string>& scene_ids,
                                         const std::vector<std::string>& object_ids,
                                         const SplitOptions& options, const parallel::Comm& comm);

/// Library indices of the objects whose code in `object_split` is `split` (in library order).
std::vector<int> split_objects(const std::vector<std::uint8_t>& object_split, std::uint8_t split);

}  // namespace mogras::dataset
