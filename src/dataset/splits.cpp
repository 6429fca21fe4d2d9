#include "mogras/dataset/splits.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>

#include "mogras/core/bytes.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/file_read.hpp"
#include "mogras/core/rng.hpp"

namespace mogras::dataset {

const std::array<std::string, kNumSplits>& split_names() {
  static const std::array<std::string, kNumSplits> names = {"train", "val", "test"};
  return names;
}

namespace {

const char* const kSceneKeys[kNumSplits] = {"train", "val", "test"};
const char* const kObjectKeys[kNumSplits] = {"object_train", "object_val", "object_test"};
const char* const kListKeys[kNumSplits] = {"train_list", "val_list", "test_list"};

void check_weights(const std::array<double, kNumSplits>& w, const char* const keys[]) {
  double sum = 0;
  for (int s = 0; s < kNumSplits; ++s) {
    const double v = w[static_cast<std::size_t>(s)];
    if (!std::isfinite(v) || v < 0) {
      std::ostringstream m;
      m << "splits option " << keys[s] << " = " << v << ": expected a finite weight >= 0";
      throw ConfigError(m.str());
    }
    sum += v;
  }
  if (!(sum > 0))
    throw ConfigError(std::string("splits options ") + keys[0] + ", " + keys[1] + ", " + keys[2] +
                      ": expected a positive sum of the weights, got 0");
}

std::array<double, kNumSplits> normalised(const std::array<double, kNumSplits>& w) {
  const double sum = w[0] + w[1] + w[2];
  return {w[0] / sum, w[1] / sum, w[2] / sum};
}

}  // namespace

void validate(const SplitOptions& o) {
  check_weights(o.scene_weights, kSceneKeys);
  check_weights(o.object_weights, kObjectKeys);
  for (int a = 0; a < kNumSplits; ++a)
    for (int b = a + 1; b < kNumSplits; ++b) {
      const auto& la = o.lists[static_cast<std::size_t>(a)];
      if (!la.empty() && la == o.lists[static_cast<std::size_t>(b)])
        throw ConfigError(std::string("splits option ") + kListKeys[b] + " = \"" + la +
                          "\": expected a file other than " + kListKeys[a]);
    }
}

std::array<std::size_t, kNumSplits> split_counts(std::size_t n,
                                                 const std::array<double, kNumSplits>& weights) {
  const auto p = normalised(weights);
  std::array<std::size_t, kNumSplits> c{};
  std::array<double, kNumSplits> rem{};
  std::size_t used = 0;
  for (std::size_t s = 0; s < kNumSplits; ++s) {
    const double exact = static_cast<double>(n) * p[s];
    c[s] = static_cast<std::size_t>(std::floor(exact));
    rem[s] = exact - static_cast<double>(c[s]);
    used += c[s];
  }
  std::array<std::size_t, kNumSplits> order{0, 1, 2};
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return rem[a] > rem[b]; });
  for (std::size_t i = 0; used < n; i = (i + 1) % kNumSplits, ++used) ++c[order[i]];
  return c;
}

std::vector<std::uint8_t> assign_by_hash(const std::vector<std::string>& ids,
                                         const std::array<double, kNumSplits>& weights,
                                         std::uint64_t seed, std::uint64_t salt) {
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed;
  keyed.reserve(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i)
    keyed.emplace_back(Rng({seed, hash_string("split"), salt, hash_string(ids[i])}).next_u64(), i);
  std::sort(keyed.begin(), keyed.end(), [&](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : ids[a.second] < ids[b.second];
  });
  const auto counts = split_counts(ids.size(), weights);
  std::vector<std::uint8_t> out(ids.size(), 0);
  std::size_t pos = 0;
  for (std::size_t s = 0; s < kNumSplits; ++s)
    for (std::size_t j = 0; j < counts[s]; ++j, ++pos)
      out[keyed[pos].second] = static_cast<std::uint8_t>(s);
  return out;
}

std::vector<std::string> read_scene_list(const std::filesystem::path& path) {
  // A list of ScanNet's 1,513 scene ids is about 20 KiB; 64 MiB is far beyond any real list.
  std::istringstream in(read_text_file(path, 64ull << 20, "a scene list"));
  std::vector<std::string> ids;
  std::map<std::string, int> seen;
  std::string line;
  for (int no = 1; std::getline(in, line); ++no) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string id, extra;
    if (!(words >> id)) continue;
    const std::string where = "line " + std::to_string(no);
    if (words >> extra)
      throw InputError(path.string(), where,
                       "expected one scene id per line, got \"" + id + "\" then \"" + extra + "\"");
    for (const char ch : id)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.' || ch == '-'))
        throw InputError(
            path.string(), where,
            "expected a scene id of letters, digits, '_', '.', '-', got \"" + id + "\"");
    if (const auto it = seen.find(id); it != seen.end())
      throw InputError(
          path.string(), where,
          "scene " + id + " is listed twice (first on line " + std::to_string(it->second) + ")");
    seen.emplace(id, no);
    ids.push_back(id);
  }
  if (in.bad()) throw InputError(path.string(), "", "read error");
  return ids;
}

std::vector<std::uint8_t> assign_object_splits(const std::vector<std::string>& object_ids,
                                               const SplitOptions& o) {
  if (!o.enabled) return std::vector<std::uint8_t>(object_ids.size(), 0);
  return assign_by_hash(object_ids, o.object_weights, o.seed, hash_string("objects"));
}

SplitAssignment assign_splits(const std::vector<std::string>& scene_ids,
                              const std::vector<std::string>& object_ids, const SplitOptions& o) {
  validate(o);
  SplitAssignment a;
  if (!o.enabled) {
    a.source = "none";
    a.proportions = {1, 0, 0};
    a.object_proportions = {1, 0, 0};
    a.scene_split.assign(scene_ids.size(), 0);
    a.object_split.assign(object_ids.size(), 0);
    a.scenes[0] = scene_ids.size();
    a.objects[0] = object_ids.size();
    return a;
  }
  const bool lists =
      std::any_of(o.lists.begin(), o.lists.end(), [](const auto& l) { return !l.empty(); });
  if (lists) {
    a.source = "lists";
    std::map<std::string, std::pair<int, std::string>> listed;  // id -> (split, file)
    std::size_t unknown = 0;
    std::map<std::string, bool> in_run;
    for (const auto& id : scene_ids) in_run[id] = true;
    for (int s = 0; s < kNumSplits; ++s) {
      const auto& file = o.lists[static_cast<std::size_t>(s)];
      if (file.empty()) continue;
      for (const auto& id : read_scene_list(file)) {
        if (const auto it = listed.find(id); it != listed.end())
          throw ConfigError("splits: scene " + id + " is in " + kListKeys[it->second.first] + " (" +
                            it->second.second + ") and in " + kListKeys[s] + " (" + file + ")");
        listed.emplace(id, std::make_pair(s, file));
        if (!in_run.count(id)) ++unknown;
      }
    }
    std::vector<std::string> missing;
    for (const auto& id : scene_ids) {
      const auto it = listed.find(id);
      if (it == listed.end()) {
        missing.push_back(id);
        continue;
      }
      a.scene_split.push_back(static_cast<std::uint8_t>(it->second.first));
    }
    if (!missing.empty()) {
      std::string names;
      for (std::size_t i = 0; i < missing.size() && i < 5; ++i)
        names += (i ? ", " : "") + missing[i];
      if (missing.size() > 5) names += ", ...";
      throw ConfigError("splits: " + std::to_string(missing.size()) + " of " +
                        std::to_string(scene_ids.size()) +
                        " scenes of the run are in none of splits.train_list, val_list, "
                        "test_list: " +
                        names);
    }
    if (unknown > 0)
      a.warnings.push_back("splits: " + std::to_string(unknown) +
                           " listed scene ids are not scenes of this run (ignored)");
  } else {
    a.source = "proportions";
    a.scene_split = assign_by_hash(scene_ids, o.scene_weights, o.seed, hash_string("scenes"));
  }
  a.object_split = assign_object_splits(object_ids, o);
  for (const auto s : a.scene_split) ++a.scenes[s];
  for (const auto s : a.object_split) ++a.objects[s];
  const double n = static_cast<double>(scene_ids.size());
  a.proportions = lists && n > 0 ? std::array<double, kNumSplits>{a.scenes[0] / n, a.scenes[1] / n,
                                                                  a.scenes[2] / n}
                                 : normalised(o.scene_weights);
  a.object_proportions = normalised(o.object_weights);
  for (std::size_t s = 0; s < kNumSplits; ++s) {
    const std::string name = split_names()[s];
    if (a.scenes[s] == 0)
      a.warnings.push_back("splits: split " + name + " is empty: 0 of " +
                           std::to_string(scene_ids.size()) + " scenes");
    else if (a.objects[s] == 0)
      a.warnings.push_back("splits: split " + name + " has " + std::to_string(a.scenes[s]) +
                           " scenes but 0 of " + std::to_string(object_ids.size()) +
                           " objects: no object is placed in its scenes (add objects or "
                           "change splits.object_*)");
  }
  return a;
}

SplitAssignment assign_splits_collective(const std::vector<std::string>& scene_ids,
                                         const std::vector<std::string>& object_ids,
                                         const SplitOptions& options, const parallel::Comm& comm) {
  std::string error;
  ByteWriter w;
  if (comm.is_root()) {
    try {
      const SplitAssignment a = assign_splits(scene_ids, object_ids, options);
      w.put(a.source);
      for (std::size_t s = 0; s < kNumSplits; ++s) {
        w.put(a.proportions[s]);
        w.put(a.object_proportions[s]);
        w.put<std::uint64_t>(a.scenes[s]);
        w.put<std::uint64_t>(a.objects[s]);
      }
      w.put(a.scene_split);
      w.put(a.object_split);
      w.put<std::uint64_t>(a.warnings.size());
      for (const auto& m : a.warnings) w.put(m);
    } catch (const Error& e) {
      error = e.what();
    }
  }
  comm.broadcast(error);
  if (!error.empty()) throw ConfigError(error);
  comm.broadcast_bytes(w.bytes());
  ByteReader rd(w.bytes());
  SplitAssignment a;
  rd.get(a.source);
  for (std::size_t s = 0; s < kNumSplits; ++s) {
    a.proportions[s] = rd.get<double>();
    a.object_proportions[s] = rd.get<double>();
    a.scenes[s] = static_cast<std::size_t>(rd.get<std::uint64_t>());
    a.objects[s] = static_cast<std::size_t>(rd.get<std::uint64_t>());
  }
  rd.get(a.scene_split);
  rd.get(a.object_split);
  a.warnings.resize(rd.get<std::uint64_t>());
  for (auto& m : a.warnings) rd.get(m);
  return a;
}

std::vector<int> split_objects(const std::vector<std::uint8_t>& object_split, std::uint8_t split) {
  std::vector<int> out;
  for (std::size_t i = 0; i < object_split.size(); ++i)
    if (object_split[i] == split) out.push_back(static_cast<int>(i));
  return out;
}

}  // namespace mogras::dataset
