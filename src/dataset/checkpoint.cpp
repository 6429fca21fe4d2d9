#include "mogras/dataset/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <sstream>

#include "mogras/core/bytes.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/file_read.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/rng.hpp"

namespace mogras::dataset {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "mogras-checkpoint 1";

std::string hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

void fsync_path(const fs::path& p, int flags) {
  const int fd = ::open(p.c_str(), flags | O_CLOEXEC);
  if (fd < 0) throw Error(p.string() + ": cannot open to sync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw Error(p.string() + ": fsync failed: " + std::strerror(err));
}

/// Replaces `file` by `text` atomically and durably.
void write_atomic(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(tmp.string() + ": cannot create: " + std::strerror(errno));
  std::size_t done = 0;
  bool ok = true;
  while (ok && done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  ok = ok && ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  if (!ok) {
    ::unlink(tmp.c_str());
    throw Error(tmp.string() + ": cannot write: " + std::strerror(err));
  }
  if (::rename(tmp.c_str(), file.c_str()) != 0)
    throw Error(file.string() + ": cannot replace: " + std::strerror(errno));
  fsync_path(file.parent_path().empty() ? fs::path(".") : file.parent_path(), O_RDONLY);
}

struct Manifest {
  std::string format, version, commit, inputs;
  int attempts = 0;
};

std::string manifest_text(const CheckpointIdentity& id, int attempts) {
  std::ostringstream os;
  os << kFormat << "\nversion " << id.version << "\ncommit " << id.commit << "\ninputs "
     << hex(id.inputs) << "\nattempts " << attempts << "\n";
  return os.str();
}

Manifest parse_manifest(const std::string& text) {
  Manifest m;
  std::istringstream is(text);
  std::getline(is, m.format);
  std::string line;
  while (std::getline(is, line)) {
    const auto sp = line.find(' ');
    const std::string key = line.substr(0, sp),
                      value = sp == std::string::npos ? "" : line.substr(sp + 1);
    if (key == "version") m.version = value;
    if (key == "commit") m.commit = value;
    if (key == "inputs") m.inputs = value;
    if (key == "attempts") m.attempts = std::atoi(value.c_str());
  }
  return m;
}

/// "key = value" lines as a map.
std::map<std::string, std::string> config_lines(const std::string& text) {
  std::map<std::string, std::string> out;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) out[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return out;
}

bool is_store_name(const std::string& name) {
  return name.rfind("attempt-", 0) == 0 && name.size() > 4 &&
         name.compare(name.size() - 4, 4, ".bin") == 0;
}
bool is_own_name(const std::string& name) {
  return name == "manifest.txt" || name == "config.toml" || name == "manifest.txt.tmp" ||
         name == "config.toml.tmp" || is_store_name(name);
}

/// Rank 0's part: returns the committed units and the attempt; throws ConfigError.
struct Opened {
  std::vector<CommittedUnit> committed;
  int attempt = 1, torn = 0;
};

Opened open_on_root(const fs::path& dir, const CheckpointIdentity& id, const std::string& restart,
                    std::size_t catalogue_size) {
  Opened o;
  const std::string where = "checkpoint " + dir.string();
  std::error_code ec;
  const bool exists = fs::exists(fs::symlink_status(dir, ec));
  if (exists && !fs::is_directory(fs::symlink_status(dir, ec)))
    throw ConfigError(where +
                      ": exists and is not a folder; remove it or choose another run.output");
  if (exists) {
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (!is_own_name(e.path().filename().string()))
        throw ConfigError(where + ": holds " + e.path().filename().string() +
                          ", so it is not a mogras checkpoint; remove it or choose another "
                          "run.output");
    if (ec) throw ConfigError(where + ": cannot list the folder: " + ec.message());
  }
  const bool has_manifest = exists && fs::exists(dir / "manifest.txt");
  if (restart == "never" && exists) {
    log::info("run.restart = never: discarding ", where);
    fs::remove_all(dir, ec);
    if (ec) throw ConfigError(where + ": cannot remove it: " + ec.message());
  } else if (exists && !has_manifest) {
    // Created by a run that stopped before it stored anything: nothing to continue.
    fs::remove_all(dir, ec);
  } else if (has_manifest) {
    std::string text, config;
    try {
      text = read_text_file(dir / "manifest.txt", 1 << 20, "a checkpoint manifest");
      config = read_text_file(dir / "config.toml", 64 << 20, "a checkpoint configuration");
    } catch (const Error& e) {
      throw ConfigError(where + ": " + e.what());
    }
    const Manifest m = parse_manifest(text);
    const std::string fix =
        "; continue it with the same configuration and build, or discard it with "
        "`mogras run --fresh` (run.restart = \"never\")";
    if (m.format != kFormat)
      throw ConfigError(where + ": unknown manifest format '" + m.format + "'" + fix);
    if (m.version != id.version || m.commit != id.commit)
      throw ConfigError(where + ": made by mogras " + m.version + " (commit " + m.commit +
                        "), this is " + id.version + " (commit " + id.commit + ")" + fix);
    if (config != id.config) {
      const auto a = config_lines(config), b = config_lines(id.config);
      std::string diff;
      int shown = 0, count = 0;
      for (const auto& [k, v] : b) {
        const auto it = a.find(k);
        const std::string old = it == a.end() ? "(absent)" : it->second;
        if (old == v) continue;
        ++count;
        if (shown++ < 5)
          diff += (diff.empty() ? "" : ", ") + k + " (checkpoint " + old + ", now " + v + ")";
      }
      for (const auto& [k, v] : a)
        if (!b.count(k) && ++count && shown++ < 5)
          diff += (diff.empty() ? "" : ", ") + k + " (only in the checkpoint)";
      throw ConfigError(where + ": made by another configuration: " + std::to_string(count) +
                        " key(s) differ: " + diff + fix);
    }
    if (m.inputs != hex(id.inputs))
      throw ConfigError(where +
                        ": made from other inputs (the scene catalogue, objects, clips "
                        "or body changed since)" +
                        fix);
    o.attempt = m.attempts + 1;
    // Every store, in (attempt, rank) order; the first record of an index wins (a record is
    // a pure function of the configuration, so duplicates are equal).
    try {
      o.committed = collect_units(checkpoint_stores(dir), catalogue_size, where, &o.torn);
    } catch (const ConfigError& e) {
      throw ConfigError(e.what() + fix);
    } catch (const Error& e) {
      throw ConfigError(where + ": " + e.what());
    }
  }
  if (restart == "require" && !has_manifest)
    throw ConfigError(where +
                      ": no checkpoint to restart from (mogras run --restart); run "
                      "without --restart to start a new one");
  fs::create_directories(dir, ec);
  if (ec) throw ConfigError(where + ": cannot create the folder: " + ec.message());
  try {
    write_atomic(dir / "config.toml", id.config);
    write_atomic(dir / "manifest.txt", manifest_text(id, o.attempt));
  } catch (const Error& e) {
    throw ConfigError(where + ": " + e.what());
  }
  return o;
}

}  // namespace

std::vector<fs::path> checkpoint_stores(const fs::path& dir) {
  std::vector<std::pair<std::pair<long, long>, fs::path>> stores;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!is_store_name(name)) continue;
    long a = 0, r = 0;
    if (std::sscanf(name.c_str(), "attempt-%ld-rank-%ld.bin", &a, &r) != 2) continue;
    stores.push_back({{a, r}, e.path()});
  }
  if (ec) throw Error(dir.string() + ": cannot list the checkpoint folder: " + ec.message());
  std::sort(stores.begin(), stores.end());
  std::vector<fs::path> out;
  for (auto& s : stores) out.push_back(std::move(s.second));
  return out;
}

std::vector<CommittedUnit> collect_units(const std::vector<fs::path>& stores,
                                         std::size_t catalogue_size, const std::string& where,
                                         int* torn) {
  std::vector<CommittedUnit> out;
  std::vector<char> seen(catalogue_size, 0);
  for (const auto& path : stores) {
    bool t = false;
    const std::vector<StoredRecord> recs = scan_store(path, &t);
    if (torn) *torn += t ? 1 : 0;
    for (const StoredRecord& r : recs) {
      if (r.index < 0 || static_cast<std::size_t>(r.index) >= catalogue_size)
        throw ConfigError(where + ": " + path.filename().string() + " holds catalogue entry " +
                          std::to_string(r.index) + " of a catalogue of " +
                          std::to_string(catalogue_size));
      if (seen[static_cast<std::size_t>(r.index)]) continue;
      seen[static_cast<std::size_t>(r.index)] = 1;
      out.push_back({path.string(), r});
    }
  }
  std::sort(out.begin(), out.end(), [](const CommittedUnit& x, const CommittedUnit& y) {
    return x.record.index < y.record.index;
  });
  return out;
}

std::uint64_t inputs_fingerprint(const SceneCatalog& cat, const RunResources& res) {
  std::string s = cat.source;
  const auto num = [&](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "|%.17g", v);
    s += buf;
  };
  for (const auto& r : cat.scenes) {
    s += "|" + r.id + "|" + r.location;
    num(r.cost);
  }
  for (const auto& c : res.clips.clips) {
    s += "|clip " + c.id;
    num(static_cast<double>(c.num_frames()));
  }
  for (const auto& o : res.objects) {
    s += "|object " + o.id;
    num(static_cast<double>(o.mesh.num_vertices()));
    num(static_cast<double>(o.mesh.num_faces()));
    num(o.volume);
  }
  if (res.body) {
    s += "|body " + res.body->source;
    num(static_cast<double>(res.body->num_vertices()));
    num(static_cast<double>(res.body->num_joints()));
    num(static_cast<double>(res.body->num_betas()));
  }
  return hash_string(s);
}

fs::path checkpoint_dir(const std::string& output) {
  return fs::path(output + ".checkpoint");
}

Checkpoint::Checkpoint(fs::path dir, const CheckpointIdentity& identity, const std::string& restart,
                       std::size_t catalogue_size, const parallel::Comm& comm)
    : dir_(std::move(dir)) {
  MOGRAS_CHECK(restart == "auto" || restart == "require" || restart == "never",
               "Checkpoint: restart mode " << restart);
  std::string error;
  std::vector<std::uint8_t> bytes;
  Opened o;
  if (comm.is_root()) {
    try {
      o = open_on_root(dir_, identity, restart, catalogue_size);
    } catch (const ConfigError& e) {
      error = e.what();
    } catch (const std::exception& e) {
      error = "checkpoint " + dir_.string() + ": " + e.what();
    }
    ByteWriter w;
    w.put<std::int64_t>(o.attempt);
    w.put<std::int64_t>(o.torn);
    w.put<std::int64_t>(static_cast<std::int64_t>(o.committed.size()));
    for (const auto& u : o.committed) {
      w.put(u.file);
      w.put(u.record);
    }
    bytes = std::move(w.bytes());
  }
  comm.broadcast(error);
  if (!error.empty()) throw ConfigError(error);
  comm.broadcast_bytes(bytes);
  ByteReader r(bytes);
  attempt_ = static_cast<int>(r.get<std::int64_t>());
  torn_ = static_cast<int>(r.get<std::int64_t>());
  committed_.resize(static_cast<std::size_t>(r.get<std::int64_t>()));
  for (auto& u : committed_) {
    r.get(u.file);
    u.record = r.get<StoredRecord>();
  }
  // Each rank's store of this attempt, and its name durable in the folder.
  std::string store_error;
  try {
    store_ = std::make_unique<SceneStore>(dir_ / ("attempt-" + std::to_string(attempt_) + "-rank-" +
                                                  std::to_string(comm.rank()) + ".bin"),
                                          true);
    fsync_path(dir_, O_RDONLY);
  } catch (const Error& e) {
    store_error = e.what();
  }
  const auto failed =
      comm.allreduce(static_cast<std::int64_t>(store_error.empty() ? 0 : 1), parallel::Op::sum);
  if (failed > 0) {
    if (!store_error.empty()) throw ConfigError(store_error);
    throw ConfigError("checkpoint " + dir_.string() + ": another rank cannot create its store");
  }
}

Checkpoint::~Checkpoint() = default;

void Checkpoint::remove(const parallel::Comm& comm) {
  store_.reset();
  comm.barrier();
  if (comm.is_root()) {
    std::error_code ec;
    fs::remove_all(dir_, ec);
    if (ec) log::warn("cannot remove the checkpoint ", dir_.string(), ": ", ec.message());
  }
  comm.barrier();  // gone for every rank when this returns
}

}  // namespace mogras::dataset
