#include "mogras/io/npz.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <limits>

#include "mogras/core/error.hpp"
#include "mogras/io/mesh_io.hpp"

namespace mogras::io {

namespace {

constexpr std::uint32_t kLocalSig = 0x04034B50;
constexpr std::uint32_t kCentralSig = 0x02014B50;
constexpr std::uint32_t kEndSig = 0x06054B50;
constexpr std::uint32_t kEnd64Sig = 0x06064B50;
constexpr std::uint32_t kEnd64LocatorSig = 0x07064B50;
constexpr std::uint32_t k32 = 0xFFFFFFFFu;
constexpr std::uint16_t k16 = 0xFFFFu;
constexpr std::uint16_t kDosDate = (0 << 9) | (1 << 5) | 1;  // 1980-01-01, deterministic
constexpr std::size_t kZChunk = std::size_t{1} << 30;        // zlib counts are 32-bit

std::uint16_t le16(const std::uint8_t* p) {
  return std::uint16_t(p[0] | p[1] << 8);
}
std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}
std::uint64_t le64(const std::uint8_t* p) {
  return std::uint64_t(le32(p)) | std::uint64_t(le32(p + 4)) << 32;
}

std::string member_where(const std::string& name) {
  return "member " + name;
}

/// A read-only regular file (RegularFile: FIFOs, devices and directories are refused) with
/// positioned reads of ranges that must lie inside the file.
class InFile {
 public:
  explicit InFile(const std::filesystem::path& path) : f_(path) {}

  std::uint64_t size() const { return f_.size(); }
  /// Reads [offset, offset + n); InputError naming `where` if the file is shorter.
  std::vector<std::uint8_t> read(std::uint64_t offset, std::uint64_t n,
                                 const std::string& where) const {
    const std::uint64_t size = f_.size();
    if (offset > size || n > size - offset)
      throw InputError(f_.name(), where,
                       "truncated archive: " + std::to_string(n) + " bytes at offset " +
                           std::to_string(offset) + " extend past the end of the file (" +
                           std::to_string(size) + " bytes)");
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(n));
    f_.read_at(offset, buf.data(), buf.size(), where);
    return buf;
  }

 private:
  RegularFile f_;
};

std::uint32_t crc32_of(const std::uint8_t* p, std::size_t n) {
  uLong c = ::crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const std::size_t k = std::min(n, kZChunk);
    c = ::crc32(c, p, static_cast<uInt>(k));
    p += k;
    n -= k;
  }
  return static_cast<std::uint32_t>(c);
}

/// Inflates a raw deflate stream that the directory states is `out_size` bytes long. The output
/// buffer grows with what the stream really produces (no allocation of the claimed size up
/// front), and the stream is stopped as soon as it goes past `out_size`: a zip bomb costs at
/// most the size its directory states, which the reader has bounded (kMaxNpzMemberBytes).
std::vector<std::uint8_t> inflate_raw(const std::vector<std::uint8_t>& in, std::uint64_t out_size,
                                      const std::string& file, const std::string& where) {
  std::vector<std::uint8_t> out;
  out.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(out_size, 4 * in.size() + 4096)));
  z_stream zs{};
  if (::inflateInit2(&zs, -MAX_WBITS) != Z_OK)
    throw InputError(file, where, "cannot initialise zlib inflate");
  struct End {
    z_stream* z;
    ~End() { ::inflateEnd(z); }
  } end{&zs};
  std::vector<std::uint8_t> chunk(std::size_t{1} << 18);
  std::size_t in_pos = 0;
  for (;;) {
    if (zs.avail_in == 0 && in_pos < in.size()) {
      const std::size_t k = std::min(in.size() - in_pos, kZChunk);
      zs.next_in = const_cast<Bytef*>(in.data() + in_pos);
      zs.avail_in = static_cast<uInt>(k);
      in_pos += k;
    }
    zs.next_out = chunk.data();
    zs.avail_out = static_cast<uInt>(chunk.size());
    const int ret = ::inflate(&zs, Z_NO_FLUSH);
    const std::size_t got = chunk.size() - zs.avail_out;
    if (out.size() + got > out_size)
      throw InputError(
          file, where,
          "deflated data inflates to more than the stated " + std::to_string(out_size) + " bytes");
    out.insert(out.end(), chunk.data(), chunk.data() + got);
    if (ret == Z_STREAM_END) break;
    if (ret == Z_BUF_ERROR) {
      if (zs.avail_in == 0 && in_pos == in.size())
        throw InputError(file, where, "truncated deflate stream");
      continue;
    }
    if (ret != Z_OK)
      throw InputError(file, where,
                       std::string("corrupt deflate data: ") + (zs.msg ? zs.msg : "zlib error"));
  }
  if (out.size() != out_size)
    throw InputError(file, where,
                     "deflated data inflates to " + std::to_string(out.size()) +
                         " bytes, the directory states " + std::to_string(out_size));
  return out;
}

std::vector<std::uint8_t> deflate_raw(const std::vector<std::uint8_t>& in) {
  z_stream zs{};
  MOGRAS_CHECK(::deflateInit2(&zs, 6, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) == Z_OK,
               "cannot initialise zlib deflate");
  struct End {
    z_stream* z;
    ~End() { ::deflateEnd(z); }
  } end{&zs};
  std::vector<std::uint8_t> out(::deflateBound(&zs, static_cast<uLong>(in.size())) + 16);
  std::size_t in_pos = 0, out_pos = 0;
  for (;;) {
    if (zs.avail_in == 0 && in_pos < in.size()) {
      const std::size_t k = std::min(in.size() - in_pos, kZChunk);
      zs.next_in = const_cast<Bytef*>(in.data() + in_pos);
      zs.avail_in = static_cast<uInt>(k);
      in_pos += k;
    }
    if (zs.avail_out == 0) {
      if (out_pos == out.size()) out.resize(out.size() + out.size() / 2 + 64);
      const std::size_t k = std::min(out.size() - out_pos, kZChunk);
      zs.next_out = out.data() + out_pos;
      zs.avail_out = static_cast<uInt>(k);
      out_pos += k;
    }
    const int flush = (in_pos == in.size()) ? Z_FINISH : Z_NO_FLUSH;
    const int ret = ::deflate(&zs, flush);
    if (ret == Z_STREAM_END) break;
    MOGRAS_CHECK(ret == Z_OK || ret == Z_BUF_ERROR, "zlib deflate failed (" << ret << ")");
  }
  out.resize(static_cast<std::size_t>(zs.total_out));
  return out;
}

struct Put {
  std::vector<std::uint8_t> b;
  void u16(std::uint64_t v) {
    for (int i = 0; i < 2; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u32(std::uint64_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void bytes(const std::string& s) { b.insert(b.end(), s.begin(), s.end()); }
};

/// Sequential writer of the temporary file.
class OutFile {
 public:
  OutFile(const std::filesystem::path& final_path, const std::filesystem::path& tmp)
      : final_(final_path.string()), tmp_(tmp) {
    f_ = std::fopen(tmp.string().c_str(), "wb");
    if (!f_)
      throw Error("cannot write " + final_ + ": cannot create " + tmp.string() + ": " +
                  std::strerror(errno));
  }
  ~OutFile() {
    if (f_) {
      std::fclose(f_);
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
    }
  }
  OutFile(const OutFile&) = delete;
  OutFile& operator=(const OutFile&) = delete;

  void write(const std::uint8_t* p, std::size_t n) {
    if (n && std::fwrite(p, 1, n, f_) != n) fail("writing");
    pos_ += n;
  }
  void write(const std::vector<std::uint8_t>& v) { write(v.data(), v.size()); }
  std::uint64_t pos() const { return pos_; }
  /// Closes and renames over the final path.
  void commit() {
    const bool ok = std::fflush(f_) == 0;
    const int e = errno;
    const bool closed = std::fclose(f_) == 0;
    f_ = nullptr;
    std::error_code ec;
    if (!ok || !closed) {
      std::filesystem::remove(tmp_, ec);
      throw Error("cannot write " + final_ + ": writing " + tmp_.string() +
                  " failed: " + std::strerror(ok ? errno : e));
    }
    std::filesystem::rename(tmp_, final_, ec);
    if (ec) {
      std::error_code ignored;
      std::filesystem::remove(tmp_, ignored);
      throw Error("cannot write " + final_ + ": renaming " + tmp_.string() +
                  " failed: " + ec.message());
    }
  }

 private:
  [[noreturn]] void fail(const char* what) {
    throw Error("cannot write " + final_ + ": " + what + " " + tmp_.string() +
                " failed: " + std::strerror(errno));
  }
  std::string final_;
  std::filesystem::path tmp_;
  std::FILE* f_ = nullptr;
  std::uint64_t pos_ = 0;
};

}  // namespace

// ---- reading -----------------------------------------------------------------------------

NpzReader::NpzReader(std::filesystem::path path) : path_(std::move(path)) {
  const std::string file = path_.string();
  const InFile in(path_);
  file_size_ = in.size();
  const std::uint64_t size = in.size();

  // End of central directory record: 22 bytes plus a comment of up to 65535 bytes.
  const std::uint64_t tail_len = std::min<std::uint64_t>(size, 22 + 65535);
  const std::uint64_t tail_start = size - tail_len;
  const auto tail = in.read(tail_start, tail_len, "end of central directory");
  std::int64_t eocd = -1, loose = -1;
  for (std::int64_t p = static_cast<std::int64_t>(tail.size()) - 22; p >= 0; --p) {
    const auto* q = tail.data() + p;
    if (le32(q) != kEndSig) continue;
    const std::uint64_t end = static_cast<std::uint64_t>(p) + 22 + le16(q + 20);
    if (end == tail.size()) {
      eocd = p;
      break;
    }
    if (loose < 0 && end <= tail.size()) loose = p;
  }
  if (eocd < 0) eocd = loose;
  if (eocd < 0)
    throw InputError(file, "",
                     "not a zip/.npz archive, or truncated: no end of central directory record");
  const std::uint8_t* e = tail.data() + eocd;
  const std::uint64_t eocd_pos = tail_start + static_cast<std::uint64_t>(eocd);
  std::uint64_t disk = le16(e + 4), cd_disk = le16(e + 6), n_disk = le16(e + 8);
  std::uint64_t n_entries = le16(e + 10), cd_size = le32(e + 12), cd_offset = le32(e + 16);

  // zip64: a locator just before the record points to the zip64 end record.
  std::uint64_t cd_limit = eocd_pos;
  if (eocd_pos >= 20) {
    const auto loc = in.read(eocd_pos - 20, 20, "zip64 end of central directory locator");
    if (le32(loc.data()) == kEnd64LocatorSig) {
      const std::uint64_t z64 = le64(loc.data() + 8);
      if (le32(loc.data() + 4) != 0 || le32(loc.data() + 16) > 1)
        throw InputError(file, "", "multi-disk (split) zip archives are not supported");
      const auto r = in.read(z64, 56, "zip64 end of central directory record");
      if (le32(r.data()) != kEnd64Sig)
        throw InputError(file, "zip64 end of central directory record",
                         "bad signature at offset " + std::to_string(z64));
      disk = le32(r.data() + 16);
      cd_disk = le32(r.data() + 20);
      n_disk = le64(r.data() + 24);
      n_entries = le64(r.data() + 32);
      cd_size = le64(r.data() + 40);
      cd_offset = le64(r.data() + 48);
      cd_limit = z64;
    }
  }
  if (disk != 0 || cd_disk != 0 || n_disk != n_entries)
    throw InputError(file, "", "multi-disk (split) zip archives are not supported");
  if (cd_offset > cd_limit || cd_size > cd_limit - cd_offset)
    throw InputError(file, "central directory",
                     "truncated or corrupt archive: the directory (" + std::to_string(cd_size) +
                         " bytes at offset " + std::to_string(cd_offset) +
                         ") does not fit before its end record at offset " +
                         std::to_string(cd_limit));
  if (n_entries > cd_size / 46)
    throw InputError(
        file, "central directory",
        std::to_string(n_entries) + " entries cannot fit in " + std::to_string(cd_size) + " bytes");
  const auto cd = in.read(cd_offset, cd_size, "central directory");

  std::size_t p = 0;
  for (std::uint64_t i = 0; i < n_entries; ++i) {
    const std::string entry_where = "central directory entry " + std::to_string(i);
    if (cd.size() - p < 46 || le32(cd.data() + p) != kCentralSig)
      throw InputError(file, entry_where, "bad or truncated central directory entry");
    const std::uint8_t* c = cd.data() + p;
    const std::uint16_t flags = le16(c + 8), method = le16(c + 10);
    const std::size_t name_len = le16(c + 28), extra_len = le16(c + 30), comment_len = le16(c + 32);
    if (cd.size() - p - 46 < name_len + extra_len + comment_len)
      throw InputError(file, entry_where, "truncated central directory entry");
    const std::string name(reinterpret_cast<const char*>(c + 46), name_len);
    const std::string where = member_where(name);
    NpzMember m;
    m.method = method;
    m.crc32 = le32(c + 16);
    m.compressed_size = le32(c + 20);
    m.uncompressed_size = le32(c + 24);
    std::uint64_t disk_start = le16(c + 34);
    m.local_header_offset = le32(c + 42);
    // zip64 extended information: the 64-bit values of the fields set to all ones, in order.
    const std::uint8_t* x = c + 46 + name_len;
    for (std::size_t q = 0; q + 4 <= extra_len;) {
      const std::uint16_t id = le16(x + q), len = le16(x + q + 2);
      if (q + 4 + len > extra_len) throw InputError(file, where, "truncated extra field");
      if (id == 0x0001) {
        const std::uint8_t* v = x + q + 4;
        std::size_t off = 0;
        auto take64 = [&](std::uint64_t& field) {
          if (off + 8 > len) throw InputError(file, where, "truncated zip64 extra field");
          field = le64(v + off);
          off += 8;
        };
        if (m.uncompressed_size == k32) take64(m.uncompressed_size);
        if (m.compressed_size == k32) take64(m.compressed_size);
        if (m.local_header_offset == k32) take64(m.local_header_offset);
        if (disk_start == k16) {
          if (off + 4 > len) throw InputError(file, where, "truncated zip64 extra field");
          disk_start = le32(v + off);
        }
      }
      q += 4 + len;
    }
    if (disk_start != 0) throw InputError(file, where, "multi-disk zip archives are not supported");
    if ((flags & 0x0001) || (flags & 0x0040) || method == 99)
      throw InputError(file, where, "encrypted members are not supported");
    if (method != 0 && method != 8)
      throw InputError(file, where,
                       "unsupported compression method " + std::to_string(method) +
                           " (expected 0 = stored or 8 = deflated)");
    if (name.size() < 5 || name.compare(name.size() - 4, 4, ".npy") != 0)
      throw InputError(file, where, "not a .npy array (members of an .npz must be <key>.npy)");
    m.key = name.substr(0, name.size() - 4);
    if (method == 0 && m.compressed_size != m.uncompressed_size)
      throw InputError(file, where,
                       "stored member with compressed size " + std::to_string(m.compressed_size) +
                           " != uncompressed size " + std::to_string(m.uncompressed_size));
    if (m.uncompressed_size > kMaxNpzMemberBytes)
      throw InputError(file, where,
                       "implausible size: the directory states " +
                           std::to_string(m.uncompressed_size) + " bytes for one array; at most " +
                           std::to_string(kMaxNpzMemberBytes) +
                           " bytes are read (the largest array of a body model is ~130 MB)");
    // Deflate cannot exceed a ratio of about 1032:1; larger claims are corrupt headers.
    if (method == 8 && m.uncompressed_size / 1032 > m.compressed_size + 64)
      throw InputError(file, where,
                       "implausible sizes: " + std::to_string(m.compressed_size) +
                           " deflated bytes cannot hold " + std::to_string(m.uncompressed_size));
    if (m.local_header_offset >= cd_offset || m.compressed_size > cd_offset - m.local_header_offset)
      throw InputError(file, where,
                       "truncated or corrupt archive: member data at offset " +
                           std::to_string(m.local_header_offset) +
                           " overlaps the central directory");
    // A hash of the keys, not a search of the members: a directory of 100,000 entries took
    // a minute to check (found while writing the fuzz targets, tests/fuzz/).
    if (!index_.emplace(m.key, members_.size()).second)
      throw InputError(file, where, "duplicate member name");
    members_.push_back(std::move(m));
    p += 46 + name_len + extra_len + comment_len;
  }
}

std::vector<std::string> NpzReader::keys() const {
  std::vector<std::string> k;
  k.reserve(members_.size());
  for (const auto& m : members_) k.push_back(m.key);
  return k;
}

bool NpzReader::has(const std::string& key) const {
  return index_.count(key) != 0;
}

const NpzMember& NpzReader::find(const std::string& key) const {
  if (const auto it = index_.find(key); it != index_.end()) return members_[it->second];
  std::string list;
  for (const auto& m : members_) list += (list.empty() ? "" : ", ") + m.key;
  throw InputError(path_.string(), member_where(key + ".npy"),
                   "no such array; the archive holds: " + (list.empty() ? "(nothing)" : list));
}

std::vector<std::uint8_t> NpzReader::member_bytes(const std::string& key) const {
  const NpzMember& m = find(key);
  const std::string file = path_.string();
  const std::string where = member_where(m.key + ".npy");
  const InFile in(path_);
  if (in.size() != file_size_)
    throw InputError(file, where, "the file changed size since its directory was read");
  const auto lh = in.read(m.local_header_offset, 30, where);
  if (le32(lh.data()) != kLocalSig)
    throw InputError(
        file, where,
        "bad local header signature at offset " + std::to_string(m.local_header_offset));
  const std::size_t name_len = le16(lh.data() + 26), extra_len = le16(lh.data() + 28);
  const auto name = in.read(m.local_header_offset + 30, name_len, where);
  if (std::string(name.begin(), name.end()) != m.key + ".npy")
    throw InputError(file, where, "the local header names a different member");
  const std::uint64_t data_off = m.local_header_offset + 30 + name_len + extra_len;
  std::vector<std::uint8_t> data = in.read(data_off, m.compressed_size, where);
  if (m.method == 8) data = inflate_raw(data, m.uncompressed_size, file, where);
  const std::uint32_t crc = crc32_of(data.data(), data.size());
  if (crc != m.crc32) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "CRC-32 mismatch (computed %08x, stored %08x)", crc, m.crc32);
    throw InputError(file, where, buf);
  }
  return data;
}

NpyArray NpzReader::get(const std::string& key) const {
  const auto bytes = member_bytes(key);
  return parse_npy(bytes, path_.string(), key);
}

std::map<std::string, NpyArray> read_npz(const std::filesystem::path& path) {
  const NpzReader r(path);
  std::map<std::string, NpyArray> out;
  for (const auto& m : r.members()) out.emplace(m.key, r.get(m.key));
  return out;
}

NpyArray read_npz_member(const std::filesystem::path& path, const std::string& key) {
  return NpzReader(path).get(key);
}

// ---- writing -----------------------------------------------------------------------------

void write_npz(const std::filesystem::path& path, const std::map<std::string, NpyArray>& arrays,
               bool compress) {
  detail::write_npz_impl(path, arrays, compress, false);
}

namespace detail {

void write_npz_impl(const std::filesystem::path& path,
                    const std::map<std::string, NpyArray>& arrays, bool compress,
                    bool force_zip64) {
  for (const auto& [key, a] : arrays) {
    MOGRAS_CHECK(!key.empty(), "write_npz " << path.string() << ": empty array key");
    MOGRAS_CHECK(key.find('\0') == std::string::npos && key.size() + 4 <= 65535,
                 "write_npz " << path.string() << ": invalid array key");
  }
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  OutFile out(path, tmp);
  Put central;
  const std::uint16_t method = compress ? 8 : 0;
  for (const auto& [key, array] : arrays) {
    const std::string name = key + ".npy";
    const bool utf8 = std::any_of(name.begin(), name.end(),
                                  [](char ch) { return static_cast<unsigned char>(ch) >= 0x80; });
    const std::uint16_t flags = utf8 ? (1u << 11) : 0;
    const std::vector<std::uint8_t> npy = encode_npy(array);
    const std::uint32_t crc = crc32_of(npy.data(), npy.size());
    std::vector<std::uint8_t> packed;
    if (compress) packed = deflate_raw(npy);
    const std::vector<std::uint8_t>& data = compress ? packed : npy;
    const std::uint64_t usize = npy.size(), csize = data.size(), offset = out.pos();
    const bool big_sizes = force_zip64 || usize >= k32 || csize >= k32;
    const bool big_offset = force_zip64 || offset >= k32;
    const std::uint16_t version = (big_sizes || big_offset) ? 45 : (compress ? 20 : 10);

    Put local;
    local.u32(kLocalSig);
    local.u16(version);
    local.u16(flags);
    local.u16(method);
    local.u16(0);  // time 00:00:00
    local.u16(kDosDate);
    local.u32(crc);
    local.u32(big_sizes ? k32 : csize);
    local.u32(big_sizes ? k32 : usize);
    local.u16(name.size());
    local.u16(big_sizes ? 20 : 0);
    local.bytes(name);
    if (big_sizes) {
      local.u16(0x0001);
      local.u16(16);
      local.u64(usize);
      local.u64(csize);
    }
    out.write(local.b);
    out.write(data);

    const std::size_t cd_extra = (big_sizes ? 16 : 0) + (big_offset ? 8 : 0);
    central.u32(kCentralSig);
    central.u16(version | (3u << 8));  // made by: Unix
    central.u16(version);
    central.u16(flags);
    central.u16(method);
    central.u16(0);
    central.u16(kDosDate);
    central.u32(crc);
    central.u32(big_sizes ? k32 : csize);
    central.u32(big_sizes ? k32 : usize);
    central.u16(name.size());
    central.u16(cd_extra ? cd_extra + 4 : 0);
    central.u16(0);                             // comment
    central.u16(0);                             // disk
    central.u16(0);                             // internal attributes
    central.u32(std::uint32_t{0100644} << 16);  // external: regular file, rw-r--r--
    central.u32(big_offset ? k32 : offset);
    central.bytes(name);
    if (cd_extra) {
      central.u16(0x0001);
      central.u16(cd_extra);
      if (big_sizes) {
        central.u64(usize);
        central.u64(csize);
      }
      if (big_offset) central.u64(offset);
    }
  }
  const std::uint64_t n = arrays.size();
  const std::uint64_t cd_offset = out.pos(), cd_size = central.b.size();
  out.write(central.b);
  Put end;
  const bool z64 = force_zip64 || n >= k16 || cd_offset >= k32 || cd_size >= k32;
  if (z64) {
    const std::uint64_t z64_offset = out.pos();
    end.u32(kEnd64Sig);
    end.u64(44);
    end.u16(45 | (3u << 8));
    end.u16(45);
    end.u32(0);
    end.u32(0);
    end.u64(n);
    end.u64(n);
    end.u64(cd_size);
    end.u64(cd_offset);
    end.u32(kEnd64LocatorSig);
    end.u32(0);
    end.u64(z64_offset);
    end.u32(1);
  }
  end.u32(kEndSig);
  end.u16(0);
  end.u16(0);
  end.u16(z64 ? k16 : n);
  end.u16(z64 ? k16 : n);
  end.u32(z64 ? k32 : cd_size);
  end.u32(z64 ? k32 : cd_offset);
  end.u16(0);
  out.write(end.b);
  out.commit();
}

}  // namespace detail

}  // namespace mogras::io
