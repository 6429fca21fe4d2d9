#pragma once
// NumPy .npz archives: zip files whose members `<key>.npy` are .npy arrays (np.savez and
// np.savez_compressed). Reads the central directory (with zip64 extra fields and the zip64
// end record), stored (method 0) and deflated (method 8) members, checking every CRC-32.
// Writes stored or deflated archives atomically (temporary name, then rename).
//
// Real SMPL-X files may contain pickled object arrays next to the numeric ones: open them
// with NpzReader and get() only the keys you need; get() refuses pickled members with
// "unsupported array encoding (object/pickled array): <key>" and never unpickles.
// Key layouts read from them: docs/body.md (SMPL-X models), docs/motion.md (AMASS clips).
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "mogras/io/npy.hpp"

namespace mogras::io {

/// The largest array (uncompressed .npy member) an .npz may hold: a directory that states more
/// is refused before anything is allocated (the largest array of an SMPL-X model, posedirs in
/// float64, is about 130 MB). See docs/robustness.md.
inline constexpr std::uint64_t kMaxNpzMemberBytes = std::uint64_t{1} << 30;

/// One archive member as listed by the central directory.
struct NpzMember {
  std::string key;           ///< member name without ".npy"
  std::uint16_t method = 0;  ///< 0 stored, 8 deflated
  std::uint32_t crc32 = 0;   ///< from the central directory
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint64_t local_header_offset = 0;
};

/// Lazy reader: the constructor reads and checks the central directory only; get() reads,
/// inflates, CRC-checks and decodes one member. InputError (naming the file and the member)
/// on a missing or truncated directory, multi-disk archives, encrypted members, compression
/// methods other than stored/deflated, members not named `*.npy`, duplicate names, and on
/// get(): truncated data, CRC mismatch, an inflate error or a bad .npy image.
class NpzReader {
 public:
  explicit NpzReader(std::filesystem::path path);

  const std::filesystem::path& path() const { return path_; }
  /// Keys in archive order.
  std::vector<std::string> keys() const;
  bool has(const std::string& key) const;
  const std::vector<NpzMember>& members() const { return members_; }
  /// Decodes one member; InputError if the key is absent (listing the keys that exist).
  NpyArray get(const std::string& key) const;
  /// The member's decompressed, CRC-checked .npy bytes.
  std::vector<std::uint8_t> member_bytes(const std::string& key) const;

 private:
  const NpzMember& find(const std::string& key) const;
  std::filesystem::path path_;
  std::uint64_t file_size_ = 0;
  std::vector<NpzMember> members_;
  std::unordered_map<std::string, std::size_t> index_;  ///< key -> members_ index
};

/// Every member of the archive (InputError if any member is unsupported, e.g. pickled).
std::map<std::string, NpyArray> read_npz(const std::filesystem::path& path);
/// One member.
NpyArray read_npz_member(const std::filesystem::path& path, const std::string& key);

/// Writes the arrays as members `<key>.npy` (in key order), deflated if `compress`, else
/// stored, with zip64 records where sizes or offsets need them. Writes `<path>.tmp` and
/// renames it. Throws Error on an empty key or a write failure.
void write_npz(const std::filesystem::path& path, const std::map<std::string, NpyArray>& arrays,
               bool compress);

namespace detail {
/// write_npz with zip64 records forced on every member and the end record (for tests).
void write_npz_impl(const std::filesystem::path& path,
                    const std::map<std::string, NpyArray>& arrays, bool compress, bool force_zip64);
}  // namespace detail

}  // namespace mogras::io
