#pragma once
// The checkpoint of a run (docs/checkpoint.md): every finished scene is committed durably to
// `<output>.checkpoint/`, so that an interrupted run (a signal, a time limit, a lost node,
// kill -9) continues instead of starting over, with any number of ranks and threads, and ends
// with the dataset an uninterrupted run writes, value by value.
//
// The folder:
//   manifest.txt              what made it: format, mogras version and commit, a hash of the
//                             inputs (catalogue, objects, clips, body), the attempts so far
//   config.toml               the configuration lines that affect results (config::result_toml)
//   attempt-<k>-rank-<r>.bin  durable scene stores (scene_store.hpp), one per rank and attempt
// A scene is committed when its record is on disk (fdatasync) and valid (sizes and hashes);
// a record torn by a crash ends its file's valid part and the scene is computed again. Both
// text files are replaced atomically (temporary file, fsync, rename, fsync of the folder)
// before any scene is stored. Each attempt writes new files, so nothing committed is ever
// rewritten.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_catalog.hpp"
#include "mogras/dataset/scene_store.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

/// What a checkpoint must have been made by to be continued.
struct CheckpointIdentity {
  std::string version, commit;  ///< mogras::version(), mogras::git_commit()
  std::string config;           ///< config::result_toml of the run
  std::uint64_t inputs = 0;     ///< inputs_fingerprint
};
/// Hash of what the run read besides the configuration: the catalogue (ids, locations, costs),
/// the clips (ids, frames), the objects (ids, sizes, volumes) and the body (source, sizes).
std::uint64_t inputs_fingerprint(const SceneCatalog& catalogue, const RunResources& resources);

/// A committed scene: its record in one of the folder's files.
struct CommittedUnit {
  std::string file;  ///< path of the store file (the folder / its name)
  StoredRecord record;
};

/// The store files of a checkpoint folder, in (attempt, rank) order. Not collective.
std::vector<std::filesystem::path> checkpoint_stores(const std::filesystem::path& dir);
/// The valid records of `stores` (scan_store, read in the order given), the first of each
/// catalogue index, sorted by index; `*torn` (if given) counts the stores with a torn tail.
/// ConfigError (prefixed by `where`) for an index outside [0, catalogue_size), Error when a
/// store cannot be read. Not collective.
std::vector<CommittedUnit> collect_units(const std::vector<std::filesystem::path>& stores,
                                         std::size_t catalogue_size, const std::string& where,
                                         int* torn = nullptr);

/// `<output>.checkpoint`.
std::filesystem::path checkpoint_dir(const std::string& output);

class Checkpoint {
 public:
  /// Collective. Rank 0 opens or creates `dir` by `restart` ("auto", "require", "never":
  /// config run.restart), checks an existing manifest against `identity` and scans the
  /// folder's stores; the outcome is broadcast. ConfigError (every rank) for a checkpoint of
  /// another configuration (naming the keys that differ), version or inputs, for a folder
  /// that is not a checkpoint, for "require" without one, and for committed entries beyond
  /// the catalogue. Then every rank creates its store for this attempt.
  Checkpoint(std::filesystem::path dir, const CheckpointIdentity& identity,
             const std::string& restart, std::size_t catalogue_size, const parallel::Comm& comm);
  ~Checkpoint();
  Checkpoint(const Checkpoint&) = delete;
  Checkpoint& operator=(const Checkpoint&) = delete;

  /// The committed scenes, by increasing catalogue index (the first record of an index when
  /// there are several), the same on every rank.
  const std::vector<CommittedUnit>& committed() const { return committed_; }
  /// This attempt's number (1 for a new checkpoint).
  int attempt() const { return attempt_; }
  /// Records found torn (incomplete or failing their hashes) at the end of a store.
  int torn() const { return torn_; }
  const std::filesystem::path& dir() const { return dir_; }
  /// This rank's durable store of this attempt.
  SceneStore& store() { return *store_; }

  /// Collective: closes the stores and removes the folder (rank 0), once the output is
  /// written or nothing is worth keeping.
  void remove(const parallel::Comm& comm);

 private:
  std::filesystem::path dir_;
  std::vector<CommittedUnit> committed_;
  int attempt_ = 0, torn_ = 0;
  std::unique_ptr<SceneStore> store_;
};

}  // namespace mogras::dataset
