#pragma once
// Reading, overriding, validating and distributing the run configuration.
// Keys and their ranges: docs/configuration.md; the sequence in a run: docs/architecture.md.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mogras/config/run_config.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::config {

/// Parses TOML text (`origin` names it in errors), applies `section.key=value` overrides in
/// order, validates every key and value, and returns the typed configuration with its
/// canonical effective TOML. Throws ConfigError naming the file, line, key, value and what
/// is allowed; unknown keys suggest the nearest valid one.
RunConfig parse_config(const std::string& toml_text, const std::string& origin,
                       const std::vector<std::string>& overrides = {});
/// Reads the file and calls parse_config. A missing or unreadable file is a ConfigError.
RunConfig load_config_file(const std::filesystem::path& path,
                           const std::vector<std::string>& overrides = {});
/// False for the keys whose values cannot change a run's results (the output path and
/// whether it may replace a file or be empty, progress lines, checkpoint handling, the output
/// file's encoding and batching, the scene export side effect): a checkpoint stays valid when
/// only these differ (dataset/checkpoint.hpp).
bool key_affects_results(const std::string& key);
/// The canonical TOML lines (`section.key = value`, schema order) of every key that affects
/// results: the configuration part of a checkpoint's identity.
std::string result_toml(const RunConfig& cfg);
/// A shard of run.shard, "I/N": {I, N} when the text is exactly two whole numbers with
/// 0 <= I < N <= 100000, else nothing.
std::optional<std::pair<int, int>> parse_shard(const std::string& text);
/// Rank 0 loads and validates; the effective text (or the error) is broadcast and every rank
/// builds the same RunConfig. On error every rank throws the same ConfigError.
RunConfig load_config_collective(const parallel::Comm& comm, const std::filesystem::path& path,
                                 const std::vector<std::string>& overrides = {});

}  // namespace mogras::config
