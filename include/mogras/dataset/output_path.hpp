#pragma once
// The run's output path, checked and claimed before any work (docs/robustness.md):
// - refused at once (ConfigError on every rank): an empty path, a directory, a character or
//   block device, a FIFO or socket, a path under a regular file, the configuration file
//   itself, a folder where the lock file cannot be created (read-only, no permission), and an
//   existing file when run.overwrite = false;
// - claimed with the lock file `<output>.lock`, created with O_CREAT | O_EXCL by rank 0 and
//   held (removed) until the claim ends: a second run to the same path fails at its start
//   instead of one result being silently lost. A lock left by a dead process on this host
//   (kill(pid, 0) fails with ESRCH) is stale and taken over;
// - temporary files `<output>.tmp-<pid>` left by dead runs (ranks killed during the write)
//   and scene stores `<output>.store-<pid>/` (scene_store.hpp) of runs killed before it are
//   removed at the start and reported;
// - the final rename (publish_output) does not replace anything when overwrite = false
//   (renameat2 RENAME_NOREPLACE, or link + unlink where the file system lacks it), and never
//   replaces something other than a regular file.
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

class OutputClaim {
 public:
  /// Collective. `config_file` is the configuration's path (may be empty).
  OutputClaim(const std::filesystem::path& output, const std::string& config_file, bool overwrite,
              const parallel::Comm& comm);
  ~OutputClaim();
  OutputClaim(const OutputClaim&) = delete;
  OutputClaim& operator=(const OutputClaim&) = delete;

  const std::filesystem::path& lock_path() const { return lock_; }
  /// Temporary files of dead runs removed at the claim (rank 0; empty elsewhere).
  const std::vector<std::string>& stale_removed() const { return stale_removed_; }

 private:
  std::filesystem::path lock_;
  bool held_ = false;
  std::vector<std::string> stale_removed_;
};

/// Checks that `output` may be written (see above); throws ConfigError naming the path and
/// the problem. Not collective: rank 0 calls it. Exposed for tests.
void check_output_path(const std::filesystem::path& output, const std::string& config_file,
                       bool overwrite);

/// Renames the complete temporary file to `output`: with overwrite, replacing a regular file
/// only; without, failing (Error) if `output` exists. Not collective (rank 0).
void publish_output(const std::filesystem::path& tmp, const std::filesystem::path& output,
                    bool overwrite);

}  // namespace mogras::dataset
