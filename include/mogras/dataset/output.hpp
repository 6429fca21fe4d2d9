#pragma once
// The run's HDF5 file (layout: docs/output-format.md). Written collectively by all ranks at
// the end of the run: each rank holds the results of a contiguous block of catalogue indices
// (see redistribute.hpp) and writes them as one hyperslab per dataset, offsets by exscan.
// The file is written under a temporary name and renamed only when complete, so an existing
// output file is never half-overwritten.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_record.hpp"
#include "mogras/dataset/splits.hpp"
#include "mogras/dataset/statistics.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

inline constexpr int kSchemaVersion = 2;

/// A clip of the run's clip library (/clips; rows in library order).
struct ClipInfo {
  std::string id, source, file;
  double fps = 0, duration = 0;
  std::int64_t frames = 0;
  /// The shape its frames are posed with: the clip's own betas, zero-padded to the body
  /// model's count (all zeros: the model's template shape). One row of /clips/betas.
  std::vector<double> betas;
};
/// An object of the run's object library (/objects; rows in library order).
struct ObjectInfo {
  std::string id, source, category;
  std::array<double, 3> extent{};  ///< m, bounding box size in the object frame
  double volume = 0;               ///< m^3
  std::int64_t vertices = 0, faces = 0;
  std::int8_t watertight = 0;
  std::uint8_t split = kNoSplit;  ///< 0 train, 1 val, 2 test, kNoSplit in none
};
/// The run's splits (/splits; splits.hpp).
struct SplitsInfo {
  std::string source = "none";  ///< "proportions", "lists" or "none"
  std::array<double, kNumSplits> proportions{1, 0, 0}, object_proportions{1, 0, 0};
  std::int64_t seed = 0;
};

struct RunInfo {
  std::string config_toml;  ///< effective configuration
  int ranks = 1, threads = 1;
  std::string start_time, end_time;  ///< ISO 8601 UTC
  double wall_seconds = 0;
  std::int64_t catalogue_size = 0;
  std::string scene_source;
  std::string body_source;  ///< body.model, or "built-in"
  std::int64_t body_vertices = 0, body_joints = 0, body_betas = 0;
  std::vector<ClipInfo> clips;                   ///< identical on every rank; rank 0 writes them
  std::vector<ObjectInfo> objects;               ///< identical on every rank; rank 0 writes them
  std::vector<LibraryFailure> library_failures;  ///< clip / object sources not used
  SplitsInfo splits;
  DatasetStatistics statistics;  ///< identical on every rank (gather_statistics)
};

struct OutputOptions {
  int deflate = 4;
  std::int64_t chunk_rows = 1024;
  /// The frame and contact tables are written in batches of about this many bytes of results
  /// per rank (results stored by scene_store.hpp are read back a batch at a time).
  std::int64_t batch_bytes = std::int64_t{256} << 20;
  /// Replace an existing `path` (a regular file only); false: the final rename fails if
  /// `path` exists (renameat2 RENAME_NOREPLACE; see output_path.hpp).
  bool overwrite = true;
  /// Fault injection, for tests only (of this writer, and of checkpoint/restart later): when
  /// set, called on every rank (at the same point, so it may call collectives) with the
  /// temporary file's path at each step of the write:
  /// "created" (the temporary file exists, nothing is written yet) and "written" (complete and
  /// closed, not yet renamed). An exception thrown from it takes the path of a real I/O failure
  /// at that step: the temporary file is removed, `path` is untouched, the exception propagates.
  /// Throw on every rank or on none: a throw on some ranks only is a local failure, which leaves
  /// the others in a collective call (the run then aborts).
  std::function<void(std::string_view step, const std::filesystem::path& tmp)> fault_injection;
};

/// How the datasets were really written (H5Pget_mpio_actual_io_mode of every write).
struct OutputReport {
  int datasets = 0;
  int collective = 0;                       ///< writes HDF5 reports as collective
  std::vector<std::string> not_collective;  ///< "dataset: mode and causes"
};

/// Collective. `local` holds this rank's block of results in increasing catalogue index,
/// blocks in rank order. Writes `<path>.tmp-<stamp>` and renames it to `path` on success; on
/// failure the temporary file is removed and `path` is untouched.
OutputReport write_run_output(const std::filesystem::path& path, const parallel::Comm& comm,
                              const std::vector<SceneResult>& local, const RunInfo& info,
                              const OutputOptions& options);

}  // namespace mogras::dataset
