#pragma once
// `mogras evaluate DATASET.h5`: the grasp benchmark of the MOGRAS paper (Table 4) on a split of
// a mogras dataset. Each sample (a kept sequence of the split) is the object placed in its
// scene; a method's grasp for it (SMPL-X parameters: the dataset's own grasp with `self`, or a
// predictions file, dataset/predictions.hpp) is posed on the dataset's body model and scored
// with eval::score_sample against the rebuilt scene, its floor surface, the object and the
// sample's ground-truth contact labels (those of its held grasp frame, the sequence's last
// frame in /sequence_frames and /sequence_contacts). Bad predictions are skipped one by one
// with a reason; the others are still scored. Scenes are shared over ranks in contiguous
// blocks, samples over threads; the scores are gathered on rank 0 in sample order, so the
// report is identical for any rank and thread count. docs/evaluation.md.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/eval/benchmark.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

struct EvaluateOptions {
  std::string split = "test";         ///< train, val, test or all
  bool self = false;                  ///< score the dataset's own grasps (method "dataset")
  std::filesystem::path predictions;  ///< a predictions file (empty: none)
  bool strict = false;                ///< any skipped sample is an error
  /// Bands and limits; unset: the dataset's own (sequences.*_contact_band, grasp.max_* and
  /// grasp.min_fingertips of its configuration).
  std::optional<eval::BenchmarkOptions> benchmark;
  /// A grasp is absurd (skipped) when its root is farther than this from the object, or a
  /// joint rotation or a shape coefficient exceeds the bounds below.
  double max_root_distance = 3.0;  ///< m
  double max_rotation = 12.0;      ///< rad, |axis-angle| of any joint
  double max_beta = 10.0;
  int threads = 0;  ///< OpenMP threads (0: OpenMP's default)
};
/// OptionCheck("evaluate"): split one of the four names, at least one method, positive
/// bounds, validate(benchmark).
void validate(const EvaluateOptions& options);

/// The evaluation cannot run (the dataset has no samples in the split, a scene does not
/// rebuild, or `strict` and a sample was skipped).
class EvaluationError : public mogras::Error {
 public:
  using mogras::Error::Error;
};

struct ScoredSample {
  std::int64_t sequence_row = 0, scene_row = 0;
  std::string scene_id, object_id;
  eval::SampleScore score;
};
struct SkippedSample {
  std::int64_t sequence_row = -1;  ///< -1: a row that names no sample of the split
  std::string reason;
};
struct MethodResult {
  std::string name, description;
  std::vector<ScoredSample> samples;   ///< scored, in sample order
  std::vector<SkippedSample> skipped;  ///< with reasons, in row order
  eval::BenchmarkSummary summary;
};
struct EvaluationReport {
  std::string dataset, split, fingerprint, predictions;
  std::size_t split_samples = 0;  ///< samples of the split
  std::size_t scenes = 0;         ///< scenes rebuilt
  eval::BenchmarkOptions options;
  std::vector<MethodResult> methods;  ///< "dataset" first with self, then the file's by name
  double seconds = 0, setup_seconds = 0, scene_seconds = 0, score_seconds = 0;  ///< wall
  std::size_t scored = 0;  ///< grasps scored, all methods
};

/// Collective. The full report on rank 0; the other ranks return the options, counts and
/// timings only. Throws dataset::NotOutputError for a file that is not a mogras output,
/// PredictionsError for an unusable predictions file, EvaluationError as above (every rank).
EvaluationReport evaluate_grasps(const std::filesystem::path& dataset,
                                 const EvaluateOptions& options, const parallel::Comm& comm);

/// The Table 4 of the paper (percentages for the penetration columns, then precision, recall,
/// F1 of object and floor contacts, micro averages) and a second table of the grid-independent
/// figures and the pass rate, one row per method.
std::string format_table(const EvaluationReport& report);
/// Every summary figure and option, and every skipped sample (JSON).
std::string report_json(const EvaluationReport& report);
/// One row per scored sample and method (CSV with a header row).
std::string report_csv(const EvaluationReport& report);

}  // namespace mogras::dataset
