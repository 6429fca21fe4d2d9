#pragma once
// The SPMD driver of `mogras run`: catalogue -> partition across ranks (longest first by
// estimated cost) -> per-scene stages -> redistribution into catalogue order -> collective
// HDF5 output -> summary (docs/architecture.md, "Data flow of `mogras run`").
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/config/run_config.hpp"
#include "mogras/dataset/scene_record.hpp"
#include "mogras/dataset/statistics.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

struct RunSummary {
  std::int64_t scenes = 0, processed = 0, skipped = 0;
  /// Rows written: aligned approaches, grasps, and grasps meeting every hard limit.
  std::int64_t approaches = 0, grasps = 0, grasp_successes = 0;
  /// Sequences built and kept, and the drops by dataset::SequenceDrop (index 0: kept).
  std::int64_t sequences = 0, sequences_kept = 0;
  std::array<std::int64_t, kNumSequenceDrops> sequence_drops{};
  /// Augmented grasp positions: samples augmented, points kept, their collision-free points
  /// (summed), verified points and those whose grasp met every hard limit, seconds (summed).
  std::int64_t augmentations = 0, augmented_points = 0, augmentation_collision_free = 0;
  std::int64_t verified_points = 0, verified_successes = 0;
  double augmentation_seconds = 0;
  /// Feet on the local floor surface: mean over grasps (successful ones) of the fraction of
  /// foot vertices below it and the deepest (m), and over kept sequences of the fraction of
  /// foot vertex-frames below it and the deepest (m); next to the plane metric (mean fraction
  /// of foot vertices below z = 0 over the same grasps).
  double grasp_surface_fraction = 0, grasp_surface_depth = 0, grasp_plane_fraction = 0;
  double sequence_surface_fraction = 0, sequence_surface_depth = 0;
  double wall_seconds = 0;
  /// Sum over scenes of the per-scene time; and the busiest / least busy rank's share.
  double scene_seconds = 0, max_rank_seconds = 0, min_rank_seconds = 0;
  double scene_phase_seconds = 0;  ///< wall time of the scene phase (the slowest rank)
  int ranks = 1;
  bool shard = false;       ///< a shard run (run.shard): `output` is the shard file, no statistics
  bool report = false;      ///< run.report of the run (false for shards)
  int report_previews = 0;  ///< run.report_previews
  std::shared_ptr<const body::BodyModel> body;  ///< the run's body model (the report's previews)
  std::string output;
  DatasetStatistics statistics;  ///< as stored in /statistics
};

/// Collective over `comm`. With run.shard = "I/N", computes the shard's scenes only and writes
/// the shard file `<output>.shard-I-of-N` (shard.hpp) instead of the dataset.
RunSummary run_pipeline(const config::RunConfig& cfg, const parallel::Comm& comm);

/// Collective: `mogras merge`. Writes `output` from the shard files of one sharded run (all N,
/// any order): the dataset a single run of their configuration writes, value by value, except
/// the run's own attributes (times, ranks, threads). Nothing is computed; the configuration,
/// inputs (catalogue, objects, clips, body) and build must be those of the shards (ConfigError
/// otherwise). `overrides` may set keys that cannot change results only (run.overwrite,
/// output.*).
RunSummary merge_shards(const std::string& output, const std::vector<std::string>& shard_files,
                        const std::vector<std::string>& overrides, const parallel::Comm& comm);

}  // namespace mogras::dataset
