#pragma once
// Where a rank's finished scene results wait for the output writer (docs/architecture.md, data
// flow): each result is serialised and appended to the rank's file in a folder next to the
// output, and only its small part stays in memory (strip_rows). The writer reads the large rows
// back a bounded batch at a time, so a run's memory no longer grows with its frames and
// contacts (about 13 MB per procedural room). The folder is removed when the store is.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "mogras/dataset/scene_record.hpp"

namespace mogras::dataset {

class SceneStore {
 public:
  /// Creates (truncates) `dir`/rank-<rank>.bin; `dir` must exist.
  SceneStore(const std::filesystem::path& dir, int rank);
  ~SceneStore();
  SceneStore(const SceneStore&) = delete;
  SceneStore& operator=(const SceneStore&) = delete;

  /// Appends the serialised `r`, flushed so that any process can read it back, and strips its
  /// large rows (strip_rows). Throws mogras::Error naming the file when the write fails (a full
  /// disk).
  void put(SceneResult& r);
  /// Flushes what was appended, so that other processes can read it.
  void flush();
  const std::filesystem::path& file() const { return file_; }
  std::int64_t bytes() const { return size_; }

 private:
  std::filesystem::path file_;
  std::FILE* fp_ = nullptr;
  std::int64_t size_ = 0;
};

/// The full result a stripped one was stored from (the stored record must be its own: same
/// catalogue index). Throws mogras::Error naming the file when it cannot be read back.
SceneResult load_stored(const SceneResult& stripped);

}  // namespace mogras::dataset
