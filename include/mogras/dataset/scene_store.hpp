#pragma once
// Where a rank's finished scene results wait for the output writer (docs/architecture.md, data
// flow), and what a checkpoint is made of (dataset/checkpoint.hpp). Each result is appended
// to the rank's file as one self-checking record, and only its small part stays in memory
// (strip_rows). The writer reads the large rows back a bounded batch at a time, so a run's
// memory no longer grows with its frames and contacts (about 13 MB per procedural room).
//
// Record: a 48-byte header (magic "MGRSREC1", the catalogue index, the sizes of the two
// payloads, the FNV-1a 64 hash of each, little-endian int64s), then the serialised full
// result, then the serialised stripped result (its StoredRows pointing at the full one).
// A durable store (a checkpoint) fdatasync()s every record before put() returns: a record
// that scan_store() accepts survives a crash of the process or the machine; a record torn by
// a crash fails its sizes or hashes and ends the file's valid part.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/dataset/scene_record.hpp"

namespace mogras::dataset {

inline constexpr std::int64_t kRecordHeaderBytes = 48;

class SceneStore {
 public:
  /// Creates (truncates) `file`; its folder must exist. `durable`: fdatasync per record, and
  /// the file is kept when the store is destroyed (a checkpoint's part); otherwise it is
  /// removed then.
  SceneStore(std::filesystem::path file, bool durable);
  ~SceneStore();
  SceneStore(const SceneStore&) = delete;
  SceneStore& operator=(const SceneStore&) = delete;

  /// Appends `r` as one record (flushed, and on disk when durable) and strips its large rows
  /// (strip_rows). Throws mogras::Error naming the file when the write fails (a full disk);
  /// the file then ends with a torn record that scan_store() ignores.
  void put(SceneResult& r);
  /// Flushes what was appended, so that other processes can read it.
  void flush();
  const std::filesystem::path& file() const { return file_; }
  std::int64_t bytes() const { return size_; }
  std::int64_t records() const { return records_; }

 private:
  std::filesystem::path file_;
  bool durable_ = false;
  std::FILE* fp_ = nullptr;
  std::int64_t size_ = 0, records_ = 0;
};

/// One valid record of a store file.
struct StoredRecord {
  std::int64_t index = -1;       ///< catalogue index of the scene
  std::int64_t offset = 0;       ///< of the full payload (the header precedes it)
  std::int64_t bytes = 0;        ///< full payload
  std::int64_t small_bytes = 0;  ///< the stripped payload, right after the full one
};
/// The records of `file` from byte `start` (0: its start) up to the first that is incomplete or
/// fails its hashes (a torn tail: `*torn` set when non-null), in file order. The full payload's
/// hash is checked for the last record only (the earlier ones were on disk before it was begun; the
/// writer checks each when it reads it back). Throws mogras::Error when the file cannot be
/// read.
std::vector<StoredRecord> scan_store(const std::filesystem::path& file, bool* torn = nullptr,
                                     std::int64_t start = 0);

/// The whole record (header and both payloads) as it lies in `file`, both hashes checked: to
/// copy it into another file (a shard file, shard.hpp), where load_stripped relocates it.
/// Throws mogras::Error naming the file when it cannot be read or is damaged.
std::vector<std::uint8_t> record_bytes(const std::filesystem::path& file, const StoredRecord& rec);

/// The stripped result of a record (its StoredRows set to where the record lies now).
SceneResult load_stripped(const std::filesystem::path& file, const StoredRecord& rec);

/// The full result a stripped one was stored from (the stored record must be its own: same
/// catalogue index; its hash is checked). Throws mogras::Error naming the file when it cannot
/// be read back.
SceneResult load_stored(const SceneResult& stripped);

}  // namespace mogras::dataset
