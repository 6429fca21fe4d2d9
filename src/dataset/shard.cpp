#include "mogras/dataset/shard.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>

#include "mogras/config/load.hpp"
#include "mogras/core/bytes.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/file_read.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/dataset/output_path.hpp"

namespace mogras::dataset {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'M', 'G', 'R', 'S', 'H', 'R', 'D', '1'};
constexpr const char* kFormat = "mogras-shard 1";
constexpr std::uint64_t kPrefixBytes = 24;  // magic, header size, header hash
constexpr std::uint64_t kMaxHeaderBytes = std::uint64_t{1} << 30;

void put_u64(std::uint8_t* out, std::uint64_t v) {
  for (int b = 0; b < 8; ++b) out[b] = static_cast<std::uint8_t>(v >> (8 * b));
}
std::uint64_t get_u64(const std::uint8_t* in) {
  std::uint64_t v = 0;
  for (int b = 0; b < 8; ++b) v |= static_cast<std::uint64_t>(in[b]) << (8 * b);
  return v;
}
std::uint64_t hash_bytes(const std::vector<std::uint8_t>& b) {
  return hash_string(std::string_view(reinterpret_cast<const char*>(b.data()), b.size()));
}

std::vector<std::uint8_t> encode_header(const ShardHeader& h) {
  ByteWriter w;
  w.put(std::string(kFormat));
  w.put(h.identity.version);
  w.put(h.identity.commit);
  w.put(h.identity.config);
  w.put<std::uint64_t>(h.identity.inputs);
  w.put(h.effective_config);
  w.put<std::int64_t>(h.shard.index);
  w.put<std::int64_t>(h.shard.count);
  w.put<std::int64_t>(h.catalogue_size);
  w.put(h.scenes);
  return std::move(w.bytes());
}

/// Writes all of `n` bytes at the descriptor's position.
bool write_all(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

std::string shard_name(ShardSpec s) {
  return std::to_string(s.index) + "/" + std::to_string(s.count);
}

}  // namespace

ShardSpec parse_shard_spec(const std::string& text) {
  if (text.empty()) return {};
  const auto p = config::parse_shard(text);
  if (!p)
    throw ConfigError("run.shard = \"" + text +
                      "\": expected I/N with whole numbers 0 <= I < N <= 100000, e.g. \"0/4\"");
  return {p->first, p->second};
}

fs::path shard_path(const std::string& output, ShardSpec s) {
  return fs::path(output + ".shard-" + std::to_string(s.index) + "-of-" + std::to_string(s.count));
}

std::vector<std::size_t> shard_scenes(const SceneCatalog& cat, ShardSpec s) {
  MOGRAS_CHECK(s.enabled() && s.index >= 0 && s.index < s.count,
               "shard_scenes: shard " << s.index << "/" << s.count);
  const std::size_t n = cat.scenes.size();
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  const auto cost = [&](std::size_t i) { return std::max(cat.scenes[i].cost, 1.0); };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return cost(a) > cost(b); });
  std::vector<double> load(static_cast<std::size_t>(s.count), 0.0);
  std::vector<std::size_t> out;
  for (const std::size_t i : order) {
    const auto least = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
    load[static_cast<std::size_t>(least)] += cost(i);
    if (least == s.index) out.push_back(i);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void write_shard_file(const fs::path& path, const ShardHeader& header,
                      const std::vector<CommittedUnit>& units, bool overwrite) {
  MOGRAS_CHECK(
      units.size() == header.scenes.size(),
      "write_shard_file: " << units.size() << " units for " << header.scenes.size() << " scenes");
  for (std::size_t k = 0; k < units.size(); ++k)
    MOGRAS_CHECK(units[k].record.index == header.scenes[k],
                 "write_shard_file: unit " << k << " is not scene " << header.scenes[k]);
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(tmp.string() + ": cannot create the shard file: " + std::strerror(errno));
  struct Cleanup {
    int fd;
    const fs::path& tmp;
    bool keep = false;
    ~Cleanup() {
      if (fd >= 0) ::close(fd);
      if (!keep) ::unlink(tmp.c_str());
    }
  } cleanup{fd, tmp};
  const auto fail = [&](const std::string& what) {
    throw Error(tmp.string() + ": cannot write the shard file (" + what +
                "): " + std::strerror(errno));
  };
  const std::vector<std::uint8_t> head = encode_header(header);
  std::uint8_t prefix[kPrefixBytes];
  std::memcpy(prefix, kMagic, 8);
  put_u64(prefix + 8, head.size());
  put_u64(prefix + 16, hash_bytes(head));
  if (!write_all(fd, prefix, sizeof prefix) || !write_all(fd, head.data(), head.size()))
    fail("its header");
  for (const CommittedUnit& u : units) {
    const std::vector<std::uint8_t> rec = record_bytes(u.file, u.record);
    if (!write_all(fd, rec.data(), rec.size()))
      fail("the record of catalogue entry " + std::to_string(u.record.index));
  }
  if (::fsync(fd) != 0) fail("fsync");
  ::close(cleanup.fd);
  cleanup.fd = -1;
  publish_output(tmp, path, overwrite);
  cleanup.keep = true;  // renamed
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
}

ShardFile read_shard_file(const fs::path& path) {
  ShardFile out;
  out.path = path.string();
  const RegularFile f(path, kNoSizeLimit, "a mogras shard file");
  const auto bad = [&](const std::string& where, const std::string& what) {
    return InputError(path.string(), where, what);
  };
  if (f.size() < kPrefixBytes)
    throw bad("its start", "expected a mogras shard file (`mogras run --shard`), got " +
                               std::to_string(f.size()) + " bytes");
  std::uint8_t prefix[kPrefixBytes];
  f.read_at(0, prefix, sizeof prefix, "its start");
  if (std::memcmp(prefix, kMagic, 8) != 0)
    throw bad("its start", "expected a mogras shard file (`mogras run --shard`, magic MGRSHRD1)");
  const std::uint64_t size = get_u64(prefix + 8), hash = get_u64(prefix + 16);
  if (size > kMaxHeaderBytes || size > f.size() - kPrefixBytes)
    throw bad("its header", "the header claims " + std::to_string(size) +
                                " bytes, more than the file holds (a truncated file?)");
  std::vector<std::uint8_t> head(static_cast<std::size_t>(size));
  f.read_at(kPrefixBytes, head.data(), head.size(), "its header");
  if (hash_bytes(head) != hash) throw bad("its header", "the header is damaged (hash mismatch)");
  ShardHeader& h = out.header;
  std::string format;
  try {
    ByteReader r(head);
    r.get(format);
    if (format != kFormat) throw bad("its header", "unknown shard format '" + format + "'");
    r.get(h.identity.version);
    r.get(h.identity.commit);
    r.get(h.identity.config);
    h.identity.inputs = r.get<std::uint64_t>();
    r.get(h.effective_config);
    h.shard.index = static_cast<int>(r.get<std::int64_t>());
    h.shard.count = static_cast<int>(r.get<std::int64_t>());
    h.catalogue_size = r.get<std::int64_t>();
    r.get(h.scenes);
    if (!r.done()) throw bad("its header", "bytes left after the header's fields");
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw bad("its header", std::string("cannot be read: ") + e.what());
  }
  if (h.shard.count < 1 || h.shard.index < 0 || h.shard.index >= h.shard.count ||
      h.catalogue_size < 0)
    throw bad("its header", "shard " + shard_name(h.shard) + " of a catalogue of " +
                                std::to_string(h.catalogue_size) + " scenes is not a shard");
  bool torn = false;
  const auto recs = scan_store(path, &torn, static_cast<std::int64_t>(kPrefixBytes + size));
  if (torn)
    throw bad("after record " + std::to_string(recs.size()),
              "a damaged or incomplete record (the file was cut short or altered)");
  if (recs.size() != h.scenes.size())
    throw bad("its records", std::to_string(recs.size()) + " scene records, the header lists " +
                                 std::to_string(h.scenes.size()));
  for (std::size_t k = 0; k < recs.size(); ++k) {
    if (recs[k].index != h.scenes[k] || recs[k].index >= h.catalogue_size ||
        (k > 0 && h.scenes[k] <= h.scenes[k - 1]))
      throw bad("record " + std::to_string(k),
                "catalogue entry " + std::to_string(recs[k].index) + ", the header lists " +
                    std::to_string(h.scenes[k]) + " (entries increasing, below " +
                    std::to_string(h.catalogue_size) + ")");
    out.units.push_back({out.path, recs[k]});
  }
  return out;
}

bool looks_like_shard_file(const fs::path& path) {
  try {
    const RegularFile f(path, kNoSizeLimit, "a mogras shard file");
    std::uint8_t magic[8];
    if (f.size() < sizeof magic) return false;
    f.read_at(0, magic, sizeof magic, "its start");
    return std::memcmp(magic, kMagic, 8) == 0;
  } catch (const Error&) {
    return false;
  }
}

std::string format_shard_info(const ShardFile& f) {
  const ShardHeader& h = f.header;
  std::int64_t bytes = 0;
  for (const auto& u : f.units) bytes += u.record.bytes + u.record.small_bytes;
  return f.path + ": a mogras shard file (`mogras run --shard`), not a dataset\n" +
         "  shard:     " + shard_name(h.shard) + " (" + std::to_string(h.scenes.size()) +
         " of the catalogue's " + std::to_string(h.catalogue_size) + " scenes, " +
         std::to_string(bytes >> 10) + " KiB of records)\n" + "  made by:   mogras " +
         h.identity.version + " (commit " + h.identity.commit + ")\n" +
         "  merge:     mogras merge OUTPUT <output>.shard-*-of-" + std::to_string(h.shard.count) +
         " (docs/cluster.md)\n";
}

std::vector<CommittedUnit> merge_units(const std::vector<ShardFile>& shards) {
  if (shards.empty()) throw ConfigError("mogras merge: no shard files given");
  const ShardFile& first = shards.front();
  const ShardHeader& a = first.header;
  const std::string fix = "; merge the shards of one `mogras run --shard` configuration and build";
  std::map<int, std::string> seen;
  for (const ShardFile& s : shards) {
    const ShardHeader& b = s.header;
    const auto differ = [&](const std::string& what) {
      return ConfigError(s.path + " and " + first.path + " were made by different " + what + fix);
    };
    if (b.identity.version != a.identity.version || b.identity.commit != a.identity.commit)
      throw differ("builds of mogras (" + b.identity.version + " commit " + b.identity.commit +
                   " vs " + a.identity.version + " commit " + a.identity.commit + ")");
    if (b.identity.config != a.identity.config) throw differ("configurations");
    if (b.identity.inputs != a.identity.inputs || b.catalogue_size != a.catalogue_size)
      throw differ("inputs (scene catalogue, objects, clips or body)");
    if (b.shard.count != a.shard.count)
      throw ConfigError(s.path + " is shard " + shard_name(b.shard) + " but " + first.path +
                        " is shard " + shard_name(a.shard) + fix);
    const auto [it, fresh] = seen.emplace(b.shard.index, s.path);
    if (!fresh)
      throw ConfigError("shard " + shard_name(b.shard) + " is given twice: " + it->second +
                        " and " + s.path);
  }
  if (static_cast<int>(seen.size()) != a.shard.count) {
    std::string missing;
    int shown = 0;
    for (int i = 0; i < a.shard.count; ++i)
      if (!seen.count(i) && shown++ < 10)
        missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    throw ConfigError(
        "mogras merge: " + std::to_string(a.shard.count - static_cast<int>(seen.size())) +
        " of the " + std::to_string(a.shard.count) + " shards are missing (shard " + missing +
        (a.shard.count - static_cast<int>(seen.size()) > 10 ? ", ..." : "") +
        "); give every `<output>.shard-I-of-" + std::to_string(a.shard.count) + "` file");
  }
  std::vector<CommittedUnit> units;
  std::vector<char> covered(static_cast<std::size_t>(a.catalogue_size), 0);
  for (const ShardFile& s : shards)
    for (const CommittedUnit& u : s.units) {
      auto& c = covered[static_cast<std::size_t>(u.record.index)];
      if (c)
        throw ConfigError(s.path + ": catalogue entry " + std::to_string(u.record.index) +
                          " is also in another shard (the shards overlap)" + fix);
      c = 1;
      units.push_back(u);
    }
  const auto missing = std::count(covered.begin(), covered.end(), 0);
  if (missing > 0)
    throw ConfigError("mogras merge: the shards hold " + std::to_string(units.size()) + " of the " +
                      std::to_string(a.catalogue_size) + " scenes (" + std::to_string(missing) +
                      " missing)" + fix);
  std::sort(units.begin(), units.end(), [](const CommittedUnit& x, const CommittedUnit& y) {
    return x.record.index < y.record.index;
  });
  return units;
}

}  // namespace mogras::dataset
