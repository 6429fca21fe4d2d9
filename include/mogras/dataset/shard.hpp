#pragma once
// A run split into shards, for job arrays (docs/cluster.md, "Job arrays"):
// `mogras run CONFIG --shard I/N` computes only the scenes of shard I of N and writes them to
// the shard file `<output>.shard-I-of-N`; `mogras merge OUTPUT SHARD...` writes from the N
// shard files the dataset a single run of the configuration writes, value by value.
//
// A scene's result is a pure function of the configuration, the inputs and its catalogue
// index, so the shards can run at once, on any ranks and threads, and each restarts from its
// own checkpoint. The shards are balanced by estimated cost (shard_scenes).
//
// Shard file: the magic "MGRSHRD1", the header's size and its FNV-1a 64 hash (little-endian
// uint64s), the header (ShardHeader, host layout: the file is for the machines of one
// cluster), then one scene_store record per scene of the shard, by increasing catalogue index.
// Written under a temporary name, fsync'd and renamed, like the dataset.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/dataset/checkpoint.hpp"
#include "mogras/dataset/scene_catalog.hpp"

namespace mogras::dataset {

struct ShardSpec {
  int index = 0, count = 0;  ///< shard `index` of `count`; count 0: not sharded
  bool enabled() const { return count > 0; }
};
/// run.shard: "" -> not sharded, "I/N" -> {I, N}; ConfigError for anything else.
ShardSpec parse_shard_spec(const std::string& text);
/// `<output>.shard-I-of-N`.
std::filesystem::path shard_path(const std::string& output, ShardSpec s);

/// The catalogue indices of shard `s`, increasing: the scenes, longest first by estimated cost
/// (ties by index), each go to the shard with the least estimated cost so far (ties: the lowest
/// shard). Depends on the catalogue only; every index is in exactly one shard.
std::vector<std::size_t> shard_scenes(const SceneCatalog& cat, ShardSpec s);

struct ShardHeader {
  CheckpointIdentity identity;   ///< of the run that made it (checkpoint.hpp)
  std::string effective_config;  ///< config::RunConfig::effective_toml of that run
  ShardSpec shard;
  std::int64_t catalogue_size = 0;
  std::vector<std::int64_t> scenes;  ///< catalogue indices, increasing (shard_scenes)
};

/// Writes the shard file from `units` (exactly the header's scenes, in its order; the records
/// are copied with their hashes checked). Not collective (rank 0). Temporary file
/// `<path>.tmp-<pid>`, fsync, publish_output(overwrite). Throws Error naming the file.
void write_shard_file(const std::filesystem::path& path, const ShardHeader& header,
                      const std::vector<CommittedUnit>& units, bool overwrite);

struct ShardFile {
  std::string path;
  ShardHeader header;
  std::vector<CommittedUnit> units;  ///< its records, one per header scene
};
/// Reads a shard file's header and record index (each record's small payload checked; the
/// large ones are checked when the merge reads them). InputError naming the file for anything
/// that is not a complete shard file.
ShardFile read_shard_file(const std::filesystem::path& path);

/// Whether `path` is a regular file that starts like a shard file (its magic); no other check.
bool looks_like_shard_file(const std::filesystem::path& path);
/// A few lines on a shard file for `mogras info`: the shard, its scenes, the build.
std::string format_shard_info(const ShardFile& f);

/// The units of a set of shard files that make one run: the same identity, configuration and
/// shard count, each shard exactly once, their scenes covering the catalogue. ConfigError
/// naming the files and what does not fit (another configuration, build or inputs, a shard
/// given twice, the missing shards). Returned by increasing catalogue index.
std::vector<CommittedUnit> merge_units(const std::vector<ShardFile>& shards);

}  // namespace mogras::dataset
