#pragma once
// The dataset's statistics per split (docs/dataset.md, "Statistics"), like the paper's Tables 2
// and 3: motion samples, frames, scenes and objects, the mean sequence length, the drop rate by
// reason and the quality figures of the kept samples. They are a pure function of the rows the
// output file holds (StatisticsInput), summed in file row order, so the same numbers come out of
// a run at any rank count, and `mogras info` can recompute them from the file and compare them
// with the stored /statistics table.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mogras/dataset/scene_record.hpp"
#include "mogras/dataset/splits.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

/// A quality figure: a float column of /sequences summarised over the kept samples of a split.
struct QualityFigure {
  const char* column;  ///< the /sequences column (also a SequenceRow field)
  const char* units;
  const char* description;
};
inline constexpr int kNumQualityFigures = 11;
/// The figures, in table order.
const std::array<QualityFigure, kNumQualityFigures>& quality_figures();
/// The figures' values of one sequence row, in quality_figures() order.
std::array<double, kNumQualityFigures> quality_values(const SequenceRow& q);

/// One /sequences row as the statistics see it.
struct SampleRecord {
  std::uint8_t split = 0;      ///< of its scene
  std::int64_t scene_row = 0;  ///< row of its scene in /scenes
  std::int64_t object = -1;    ///< row in /objects (-1: none)
  std::int8_t drop = 0;        ///< SequenceDrop (0 kept)
  std::int64_t frames = 0;     ///< num_frames (0 for dropped samples)
  double fps = 0;
  std::array<double, kNumQualityFigures> quality{};
};
/// One /grasps row.
struct GraspRecord {
  std::uint8_t split = 0;
  std::int8_t success = 0;
};

/// Everything the statistics are computed from, rows in file order.
struct StatisticsInput {
  std::vector<std::uint8_t> scene_split;   ///< per /scenes row (processed scenes)
  std::vector<std::uint8_t> object_split;  ///< per /objects row (kNoSplit: none)
  std::vector<SampleRecord> samples;       ///< per /sequences row
  std::vector<GraspRecord> grasps;         ///< per /grasps row
};

/// One row of the statistics table: a split, or all of them.
struct SplitStatistics {
  std::string name;                      ///< "train", "val", "test" or "all"
  std::int64_t scenes = 0;               ///< processed scenes of the split
  std::int64_t scenes_with_samples = 0;  ///< of them, those with a kept sample
  std::int64_t objects = 0;              ///< library objects of the split's object set
  std::int64_t objects_used = 0;         ///< distinct objects of its kept samples
  std::int64_t attempted = 0;            ///< samples tried (rows of /sequences)
  std::int64_t samples = 0;              ///< kept motion samples
  std::int64_t frames = 0;               ///< frames of the kept samples
  double mean_frames = 0;                ///< per kept sample (0 when none)
  double mean_seconds = 0;               ///< frames / fps per kept sample
  std::int64_t grasps = 0, grasp_successes = 0;
  std::array<std::int64_t, kNumSequenceDrops> drops{};  ///< by SequenceDrop; [0] = kept
  /// Mean and max of each figure over the kept samples (non-finite values skipped; 0 when none).
  std::array<double, kNumQualityFigures> quality_mean{}, quality_max{};
  std::array<std::int64_t, kNumQualityFigures> quality_count{};  ///< finite values summarised
};

/// Rows train, val, test, then all.
struct DatasetStatistics {
  std::array<SplitStatistics, kNumSplits + 1> rows;
};

/// The statistics of `in`. Sums run over the rows in order, so they are reproducible to the bit
/// for the same rows. Split codes out of range are counted in "all" only.
DatasetStatistics compute_statistics(const StatisticsInput& in);

/// Collective. This rank's part of the input from its output block (results in catalogue index
/// order, blocks in rank order, as redistribute_to_blocks leaves them); the parts are gathered
/// on rank 0, concatenated in rank order (= file row order), computed there and broadcast, so
/// every rank returns the same statistics.
DatasetStatistics gather_statistics(const parallel::Comm& comm,
                                    const std::vector<SceneResult>& block,
                                    const std::vector<std::uint8_t>& object_split);

/// The tables printed at the end of a run and by `mogras info`: samples, frames, scenes and
/// objects per split (Table 2 of the paper), then drop rates by reason and quality figures.
std::string format_statistics(const DatasetStatistics& s);

/// Serialisation (for the broadcast).
std::vector<std::uint8_t> serialize(const DatasetStatistics& s);
DatasetStatistics deserialize_statistics(const std::vector<std::uint8_t>& bytes);

}  // namespace mogras::dataset
