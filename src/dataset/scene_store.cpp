#include "mogras/dataset/scene_store.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <string_view>

#include "mogras/core/error.hpp"
#include "mogras/core/file_read.hpp"
#include "mogras/core/rng.hpp"

namespace mogras::dataset {

namespace {

constexpr char kMagic[8] = {'M', 'G', 'R', 'S', 'R', 'E', 'C', '1'};

std::uint64_t hash_bytes(const std::uint8_t* p, std::size_t n) {
  return hash_string(std::string_view(reinterpret_cast<const char*>(p), n));
}

void put_i64(std::uint8_t* out, std::uint64_t v) {
  for (int b = 0; b < 8; ++b) out[b] = static_cast<std::uint8_t>(v >> (8 * b));
}
std::uint64_t get_u64(const std::uint8_t* in) {
  std::uint64_t v = 0;
  for (int b = 0; b < 8; ++b) v |= static_cast<std::uint64_t>(in[b]) << (8 * b);
  return v;
}

struct Header {
  std::int64_t index = -1, bytes = 0, small_bytes = 0;
  std::uint64_t hash = 0, small_hash = 0;
};

std::array<std::uint8_t, kRecordHeaderBytes> encode(const Header& h) {
  std::array<std::uint8_t, kRecordHeaderBytes> out{};
  std::memcpy(out.data(), kMagic, 8);
  put_i64(out.data() + 8, static_cast<std::uint64_t>(h.index));
  put_i64(out.data() + 16, static_cast<std::uint64_t>(h.bytes));
  put_i64(out.data() + 24, static_cast<std::uint64_t>(h.small_bytes));
  put_i64(out.data() + 32, h.hash);
  put_i64(out.data() + 40, h.small_hash);
  return out;
}
bool decode(const std::uint8_t* in, Header& h) {
  if (std::memcmp(in, kMagic, 8) != 0) return false;
  h.index = static_cast<std::int64_t>(get_u64(in + 8));
  h.bytes = static_cast<std::int64_t>(get_u64(in + 16));
  h.small_bytes = static_cast<std::int64_t>(get_u64(in + 24));
  h.hash = get_u64(in + 32);
  h.small_hash = get_u64(in + 40);
  return h.index >= 0 && h.bytes > 0 && h.small_bytes > 0;
}

}  // namespace

SceneStore::SceneStore(std::filesystem::path file, bool durable)
    : file_(std::move(file)), durable_(durable) {
  fp_ = std::fopen(file_.c_str(), "wb");
  if (!fp_)
    throw Error(file_.string() + ": cannot create the scene store: " + std::strerror(errno));
}

SceneStore::~SceneStore() {
  if (fp_) std::fclose(fp_);
  if (!durable_) {
    std::error_code ec;
    std::filesystem::remove(file_, ec);
  }
}

void SceneStore::put(SceneResult& r) {
  std::vector<std::uint8_t> full, small;
  serialize(r, full);
  const std::int64_t offset = size_ + kRecordHeaderBytes;
  const auto bytes = static_cast<std::int64_t>(full.size());
  strip_rows(r, file_.string(), offset, bytes);
  serialize(r, small);
  Header h;
  h.index = r.index;
  h.bytes = bytes;
  h.small_bytes = static_cast<std::int64_t>(small.size());
  h.hash = hash_bytes(full.data(), full.size());
  h.small_hash = hash_bytes(small.data(), small.size());
  const auto head = encode(h);
  const bool ok = std::fwrite(head.data(), 1, head.size(), fp_) == head.size() &&
                  std::fwrite(full.data(), 1, full.size(), fp_) == full.size() &&
                  std::fwrite(small.data(), 1, small.size(), fp_) == small.size() &&
                  std::fflush(fp_) == 0 && (!durable_ || ::fdatasync(::fileno(fp_)) == 0);
  if (!ok)
    throw Error(file_.string() + ": cannot store the result of scene " + r.id + ": " +
                std::strerror(errno));
  size_ = offset + bytes + h.small_bytes;
  ++records_;
}

void SceneStore::flush() {
  if (std::fflush(fp_) != 0)
    throw Error(file_.string() + ": cannot flush the scene store: " + std::strerror(errno));
}

std::vector<StoredRecord> scan_store(const std::filesystem::path& file, bool* torn,
                                     std::int64_t start) {
  const RegularFile f(file, kNoSizeLimit, "a scene store");
  const auto size = static_cast<std::int64_t>(f.size());
  std::vector<StoredRecord> out;
  std::vector<std::uint8_t> buf;
  std::int64_t at = std::clamp<std::int64_t>(start, 0, size);
  bool bad = false;
  const auto read = [&](std::int64_t offset, std::int64_t n) {
    buf.resize(static_cast<std::size_t>(n));
    f.read_at(static_cast<std::uint64_t>(offset), buf.data(), buf.size(), "a stored record");
  };
  while (at < size) {
    Header h;
    if (size - at < kRecordHeaderBytes) {
      bad = true;
      break;
    }
    read(at, kRecordHeaderBytes);
    if (!decode(buf.data(), h) || h.bytes > size || h.small_bytes > size ||
        at + kRecordHeaderBytes + h.bytes + h.small_bytes > size) {
      bad = true;
      break;
    }
    const std::int64_t offset = at + kRecordHeaderBytes;
    const std::int64_t next = offset + h.bytes + h.small_bytes;
    read(offset + h.bytes, h.small_bytes);
    if (hash_bytes(buf.data(), buf.size()) != h.small_hash) {
      bad = true;
      break;
    }
    if (next == size) {  // the last record: the one a crash could have torn
      read(offset, h.bytes);
      if (hash_bytes(buf.data(), buf.size()) != h.hash) {
        bad = true;
        break;
      }
    }
    out.push_back({h.index, offset, h.bytes, h.small_bytes});
    at = next;
  }
  if (torn) *torn = bad;
  return out;
}

std::vector<std::uint8_t> record_bytes(const std::filesystem::path& file, const StoredRecord& rec) {
  const RegularFile f(file, kNoSizeLimit, "a scene store");
  const std::string where = "the record of catalogue entry " + std::to_string(rec.index);
  if (rec.offset < kRecordHeaderBytes || rec.bytes <= 0 || rec.small_bytes <= 0 ||
      static_cast<std::uint64_t>(rec.offset + rec.bytes + rec.small_bytes) > f.size())
    throw Error(file.string() + ": " + where + " at " + std::to_string(rec.offset) +
                " lies beyond the end of the file");
  std::vector<std::uint8_t> out(
      static_cast<std::size_t>(kRecordHeaderBytes + rec.bytes + rec.small_bytes));
  f.read_at(static_cast<std::uint64_t>(rec.offset - kRecordHeaderBytes), out.data(), out.size(),
            where);
  Header h;
  const std::uint8_t* full = out.data() + kRecordHeaderBytes;
  if (!decode(out.data(), h) || h.index != rec.index || h.bytes != rec.bytes ||
      h.small_bytes != rec.small_bytes ||
      hash_bytes(full, static_cast<std::size_t>(h.bytes)) != h.hash ||
      hash_bytes(full + h.bytes, static_cast<std::size_t>(h.small_bytes)) != h.small_hash)
    throw Error(file.string() + ": " + where + " at " + std::to_string(rec.offset) +
                " is damaged (its header or hashes do not match)");
  return out;
}

SceneResult load_stripped(const std::filesystem::path& file, const StoredRecord& rec) {
  const RegularFile f(file, kNoSizeLimit, "a scene store");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(rec.small_bytes));
  f.read_at(static_cast<std::uint64_t>(rec.offset + rec.bytes), bytes.data(), bytes.size(),
            "the record of catalogue entry " + std::to_string(rec.index));
  auto rs = deserialize_results(bytes);
  if (rs.size() != 1 || rs[0].index != rec.index || !rs[0].stored.stripped)
    throw Error(file.string() + ": the record at " + std::to_string(rec.offset) +
                " is not the stripped result of catalogue entry " + std::to_string(rec.index));
  SceneResult r = std::move(rs[0]);
  r.stored.file = file.string();
  r.stored.offset = rec.offset;
  r.stored.bytes = rec.bytes;
  return r;
}

SceneResult load_stored(const SceneResult& stripped) {
  const StoredRows& s = stripped.stored;
  MOGRAS_CHECK(s.stripped, "load_stored: scene " << stripped.id << " was not stored");
  const RegularFile f(s.file, kNoSizeLimit, "a scene store");
  if (s.offset < kRecordHeaderBytes || static_cast<std::uint64_t>(s.offset + s.bytes) > f.size())
    throw Error(s.file + ": cannot read " + std::to_string(s.bytes) + " bytes at " +
                std::to_string(s.offset) + " (the stored result of scene " + stripped.id + ")");
  std::uint8_t head[kRecordHeaderBytes];
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(s.bytes));
  const std::string where = "the stored result of scene " + stripped.id;
  f.read_at(static_cast<std::uint64_t>(s.offset - kRecordHeaderBytes), head, sizeof head, where);
  f.read_at(static_cast<std::uint64_t>(s.offset), bytes.data(), bytes.size(), where);
  Header h;
  if (!decode(head, h) || h.index != stripped.index || h.bytes != s.bytes ||
      hash_bytes(bytes.data(), bytes.size()) != h.hash)
    throw Error(s.file + ": the record at " + std::to_string(s.offset) +
                " is damaged or not the result of scene " + stripped.id);
  auto rs = deserialize_results(bytes);
  if (rs.size() != 1 || rs[0].index != stripped.index)
    throw Error(s.file + ": the record at " + std::to_string(s.offset) +
                " is not the result of scene " + stripped.id);
  return std::move(rs[0]);
}

}  // namespace mogras::dataset
