#pragma once
// `mogras baseline DATASET.h5 -o PRED.h5`: a scene-agnostic ablation of the dataset's own grasp
// synthesis, as a predictions file for `mogras evaluate` (dataset/predictions.hpp): for each
// sample of the split the same start (the approach's last walking frame, in /approach_frames),
// the same object placement, body shape and solver settings (the dataset's configuration), but
// no body-scene residuals and a selection that does not see the scene (grasp::SceneFieldsView
// empty: no scene distance field, no occupancy, the floor plane z = 0) - the way GOAL and SAGA
// ignore the scene. Samples are shared over ranks in contiguous blocks; the file is identical
// for any rank count. docs/evaluation.md, "Baselines".
#include <cstdint>
#include <filesystem>
#include <string>

#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

struct BaselineOptions {
  std::string split = "test";  ///< train, val, test or all
  bool overwrite = false;
};

struct BaselineSummary {
  std::int64_t grasps = 0;     ///< samples given a grasp
  std::int64_t successes = 0;  ///< grasps meeting the hard limits (without the scene)
  double seconds = 0;
};

/// Collective. Throws NotOutputError, EvaluationError (no sample in the split, an output that
/// exists without `overwrite`, tables that do not fit), ConfigError for a bad split.
BaselineSummary write_scene_agnostic_baseline(const std::filesystem::path& dataset,
                                              const std::filesystem::path& output,
                                              const BaselineOptions& options,
                                              const parallel::Comm& comm);

}  // namespace mogras::dataset
