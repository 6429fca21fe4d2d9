#pragma once
// `mogras info OUTPUT.h5`: a summary of a mogras output file (docs/output-info.md) - versions,
// configuration, rows per table, kept / dropped sequences, quality figures, splits - and the
// consistency problems found (missing tables, columns of unequal length, broken CSR offsets,
// row indices out of range). The file is read serially through io/h5; the layout it expects
// is docs/output-format.md.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/dataset/output_file.hpp"
#include "mogras/dataset/statistics.hpp"

namespace mogras::dataset {

struct TableSummary {
  std::string name;          ///< group name without the leading '/'
  bool present = false;      ///< the group exists
  std::int64_t rows = 0;     ///< rows of its first column (0 if none)
  std::int64_t columns = 0;  ///< datasets in the group
};

/// min / median / max of one metric column over the kept sequences (NaNs skipped).
struct ColumnStats {
  std::string name, units;
  std::int64_t count = 0;  ///< finite values summarised
  double min = 0, median = 0, max = 0;
};

struct SplitSummary {
  std::string name;
  double proportion = 0;  ///< the configured proportion (0 if not stored)
  std::int64_t scenes = 0, sequences_kept = 0, frames = 0, objects = 0;
};

struct OutputInfo {
  std::string file;
  std::int64_t schema_version = 0;
  std::optional<std::int64_t> sequences_version;  ///< /sequences attribute `version`
  std::string mogras_version, mogras_commit, scene_source, body_model, config;
  std::int64_t config_keys = 0;
  std::optional<std::int64_t> ranks, threads;
  std::optional<double> wall_seconds;
  std::vector<TableSummary> tables;  ///< the documented tables, then any others, in order
  std::int64_t sequences = 0, sequences_kept = 0, sequence_frames = 0;
  std::int64_t grasps = 0, grasp_successes = 0;
  std::vector<std::pair<std::string, std::int64_t>> drop_reasons;  ///< reason -> count, sorted
  std::vector<ColumnStats> quality;  ///< every 1-D float column of /sequences, kept rows
  bool has_splits = false;
  std::string split_source;
  std::vector<SplitSummary> splits;
  /// The statistics per split recomputed from the tables (statistics.hpp), when they have the
  /// columns needed; a stored /statistics table that differs from them is a problem.
  std::optional<DatasetStatistics> statistics;
  bool statistics_stored = false;     ///< the file has /statistics
  std::vector<std::string> problems;  ///< empty for a consistent file
};

/// Reads and checks `path`. Throws NotOutputError for a missing file, a directory, a file that
/// HDF5 cannot open and an HDF5 file without the root attributes `schema_version` and
/// `mogras_version`; every other defect is a line in `problems`.
OutputInfo read_output_info(const std::filesystem::path& path);
/// The same of a file already opened by open_output_file (`name` names it in messages).
OutputInfo read_output_info(const io::h5::File& file, const std::string& name);

/// The human-readable summary; `full_config` prints the whole configuration TOML.
std::string format_output_info(const OutputInfo& info, bool full_config);
/// The same as one JSON object (the configuration always in full).
std::string output_info_json(const OutputInfo& info);

// The consistency checks, on plain arrays (`what` names the columns in the message).

/// CSR offsets: rows with first < 0 must have count 0 (no rows); the others must not be
/// negative, must start where the previous one ended (monotone, no gap, no overlap) and the
/// last must end at `target_rows`. Returns the first violation found, or nothing.
std::optional<std::string> check_csr(std::span<const std::int64_t> first,
                                     std::span<const std::int64_t> count, std::int64_t target_rows,
                                     const std::string& what);
/// Every value in [lo, rows) (lo = -1 allows the "none" marker). Returns the first violation
/// and how many values are out of range.
std::optional<std::string> check_index(std::span<const std::int64_t> values, std::int64_t lo,
                                       std::int64_t rows, const std::string& what);
/// The columns of one table: (name, rows). All must have the same rows.
std::optional<std::string> check_column_lengths(
    const std::string& table, const std::vector<std::pair<std::string, std::int64_t>>& columns);
/// Keys (`name = value` lines outside comments) in a TOML text.
std::int64_t count_toml_keys(const std::string& toml);
/// min / median (the mean of the two middle values for an even count) / max of the finite
/// values; count 0 and zeros when there are none.
ColumnStats summarise(std::string name, std::string units, std::vector<double> values);

}  // namespace mogras::dataset
