#pragma once
// The alignment stage of one receptacle: each drawn clip is aligned to it (motion::align_clip),
// the searches' outcomes are counted by reason, and the alignments kept are taken round-robin
// over the clips in draw order (the first alignment of every clip, then the second, ...) up to
// max_per_receptacle (all when 0). A kept alignment becomes an approach row and its frames.
// Rules of the whole approach stage: docs/approaches.md.
#include <cstdint>
#include <span>
#include <vector>

#include "mogras/dataset/scene_record.hpp"
#include "mogras/motion/alignment.hpp"

namespace mogras::dataset {

/// Adds one (receptacle, clip) search to the scene's counts: candidates evaluated and the
/// rejections by reason (the subset and all-vertex checks each merge depth and inside).
void add_alignment_stats(const motion::AlignmentStats& stats, AlignmentCounts& counts);

/// Aligns `clips` (indices into `prepared`, in draw order) to receptacle `receptacle` of
/// `scene`; counts each pair in counts.pairs and add_alignment_stats.
std::vector<motion::PairAlignment> align_receptacle(
    const motion::AlignmentScene& scene, int receptacle, std::span<const int> clips,
    const std::vector<motion::PreparedClip>& prepared, const motion::AlignmentOptions& options,
    AlignmentCounts& counts);

/// The kept alignments (pointers into `pairs`): round-robin over the pairs, at most
/// max_per_receptacle of them (no limit when <= 0).
std::vector<const motion::Alignment*> keep_round_robin(
    const std::vector<motion::PairAlignment>& pairs, std::int64_t max_per_receptacle);

/// The approach row of a kept alignment to receptacle `receptacle` (its index in the scene);
/// no object yet (object = -1) and no frames.
ApproachRow approach_row(const motion::Alignment& a, std::int32_t receptacle);

/// Appends the moved clip's frames to `frames` and records where they are in `row`.
void append_approach_frames(const motion::Clip& moved, ApproachRow& row,
                            std::vector<ApproachFrame>& frames);

}  // namespace mogras::dataset
