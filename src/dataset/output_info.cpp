// `mogras info`: reads a mogras output file serially and checks its consistency.
// docs/output-info.md; the layout: docs/output-format.md.
#include "mogras/dataset/output_info.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/dataset.hpp"
#include "mogras/io/h5/error.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/group.hpp"
#include "mogras/io/h5/read.hpp"

namespace mogras::dataset {

namespace {

namespace h5 = io::h5;

// The tables of schema version 2, in the order of docs/output-format.md.
const std::vector<std::string> kTables = {
    "scenes",          "receptacles",       "floor_windows",    "clips",          "objects",
    "approaches",      "approach_frames",   "grasps",           "grasp_contacts", "sequences",
    "sequence_frames", "sequence_contacts", "library_failures", "skipped",        "timing"};
// Tables that schema version 1 (before the approach tables) already had.
const std::vector<std::string> kTablesV1 = {"scenes", "receptacles", "floor_windows", "skipped",
                                            "timing"};

bool is_integer(h5::DType t) {
  return t != h5::DType::f32 && t != h5::DType::f64 && t != h5::DType::string &&
         t != h5::DType::u64;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

class Reader {
 public:
  Reader(const h5::File& file, OutputInfo& info) : root_(file.root()), info_(info) {}

  void problem(std::string s) { info_.problems.push_back(std::move(s)); }

  bool has_table(const std::string& t) const { return root_.has_group(t); }

  /// A 1-D integer column, or nothing (missing, wrong type or shape: a problem is recorded
  /// unless `optional`).
  std::optional<std::vector<std::int64_t>> ints(const std::string& table, const std::string& col,
                                                bool optional = false) {
    return column<std::int64_t>(table, col, optional, "integer", is_integer);
  }

  std::int64_t rows(const std::string& table) const {
    for (const auto& t : info_.tables)
      if (t.name == table) return t.rows;
    return 0;
  }

  void csr(const std::string& table, const std::string& first, const std::string& count,
           const std::string& target) {
    if (!has_table(table) || !has_table(target)) return;
    const auto f = ints(table, first);
    const auto n = ints(table, count);
    if (!f || !n) return;
    if (f->size() != n->size()) return;  // reported by the column length check
    if (auto p = check_csr(*f, *n, rows(target),
                           "/" + table + "/" + first + " + " + count + " -> /" + target))
      problem(*p);
  }

  void index(const std::string& table, const std::string& col, const std::string& target,
             std::int64_t lo = 0) {
    if (!has_table(table) || !has_table(target)) return;
    if (const auto v = ints(table, col))
      if (auto p = check_index(*v, lo, rows(target), "/" + table + "/" + col + " -> /" + target))
        problem(*p);
  }

  /// A 1-D float column (read as double), or nothing (a problem is recorded unless optional).
  std::optional<std::vector<double>> doubles(const std::string& table, const std::string& col,
                                             bool optional = false) {
    return column<double>(table, col, optional, "float",
                          [](h5::DType t) { return t == h5::DType::f64 || t == h5::DType::f32; });
  }

  const h5::Group& root() const { return root_; }

 private:
  /// The column `table/col` read as T when `accept(dtype)` and it is 1-D.
  template <class T, class Accept>
  std::optional<std::vector<T>> column(const std::string& table, const std::string& col,
                                       bool optional, const char* kind, Accept accept) {
    const std::string path = table + "/" + col;
    if (!root_.has_group(table)) return std::nullopt;  // reported as a missing table
    if (!root_.has_dataset(path)) {
      if (!optional) problem("missing column /" + path);
      return std::nullopt;
    }
    try {
      const auto ds = root_.open_dataset(path);
      if (!accept(ds.dtype()) || ds.rank() != 1) {
        problem("/" + path + ": expected a 1-D " + kind + " column, found " +
                std::string(h5::dtype_name(ds.dtype())) + " of rank " + std::to_string(ds.rank()));
        return std::nullopt;
      }
      return h5::read_all<T>(ds).values;
    } catch (const h5::Error& e) {
      problem("/" + path + ": unreadable: " + e.what());
      return std::nullopt;
    }
  }

  const h5::Group& root_;
  OutputInfo& info_;
};

void read_tables(Reader& r, OutputInfo& info) {
  const auto& root = r.root();
  std::vector<std::string> names = kTables;
  for (const auto& c : root.children())
    if (root.has_group(c) && std::find(names.begin(), names.end(), c) == names.end())
      names.push_back(c);
  const auto& required = info.schema_version >= 2 ? kTables : kTablesV1;
  for (const auto& name : names) {
    TableSummary t;
    t.name = name;
    t.present = root.has_group(name);
    if (!t.present) {
      if (std::find(required.begin(), required.end(), name) != required.end())
        r.problem("missing table /" + name);
      info.tables.push_back(t);
      continue;
    }
    const auto g = root.open_group(name);
    std::vector<std::pair<std::string, std::int64_t>> cols;
    for (const auto& c : g.children()) {
      if (!g.has_dataset(c)) continue;
      cols.emplace_back(c, g.open_dataset(c).rows());
    }
    t.columns = static_cast<std::int64_t>(cols.size());
    t.rows = cols.empty() ? 0 : cols.front().second;
    // A table's row count is that of most of its columns (a damaged column is the odd one).
    std::map<std::int64_t, int> votes;
    for (const auto& c : cols) ++votes[c.second];
    for (const auto& [n, v] : votes)
      if (v > votes[t.rows]) t.rows = n;
    if (name != "splits")
      if (auto p = check_column_lengths(name, cols)) r.problem(*p);
    info.tables.push_back(t);
  }
}

void read_sequences(Reader& r, OutputInfo& info) {
  const auto& root = r.root();
  info.sequence_frames = r.rows("sequence_frames");
  if (root.has_group("grasps")) {
    info.grasps = r.rows("grasps");
    if (const auto s = r.ints("grasps", "success"))
      info.grasp_successes = std::count(s->begin(), s->end(), 1);
  }
  if (!root.has_group("sequences")) return;
  const auto g = root.open_group("sequences");
  if (h5::has_attribute(g, "version"))
    info.sequences_version = h5::read_attribute<std::int64_t>(g, "version");
  info.sequences = r.rows("sequences");
  const auto kept = r.ints("sequences", "kept");
  if (kept) info.sequences_kept = std::count(kept->begin(), kept->end(), 1);
  if (g.has_dataset("drop_reason")) {
    try {
      std::map<std::string, std::int64_t> by;
      for (const auto& s : h5::read_strings(g.open_dataset("drop_reason"))) ++by[s];
      info.drop_reasons.assign(by.begin(), by.end());
    } catch (const h5::Error& e) {
      r.problem(std::string("/sequences/drop_reason: unreadable: ") + e.what());
    }
  }
  if (!kept) return;
  for (const auto& c : g.children()) {
    if (!g.has_dataset(c)) continue;
    const auto ds = g.open_dataset(c);
    if ((ds.dtype() != h5::DType::f64 && ds.dtype() != h5::DType::f32) || ds.rank() != 1) continue;
    if (ds.rows() != static_cast<std::int64_t>(kept->size())) continue;  // reported already
    const auto v = h5::read_all<double>(ds).values;
    std::vector<double> sel;
    for (std::size_t i = 0; i < v.size(); ++i)
      if ((*kept)[i] == 1) sel.push_back(v[i]);
    const std::string units =
        h5::has_attribute(ds, "units") ? h5::read_string_attribute(ds, "units") : "";
    info.quality.push_back(summarise(c, units, std::move(sel)));
  }
}

void read_splits(Reader& r, OutputInfo& info) {
  const auto& root = r.root();
  const bool scene_col = root.has_dataset("scenes/split");
  info.has_splits = root.has_group("splits");
  if (!info.has_splits) {
    if (scene_col) r.problem("/scenes/split exists but the group /splits does not");
    return;
  }
  const auto g = root.open_group("splits");
  std::vector<std::string> names;
  if (h5::has_attribute(g, "names")) {
    std::stringstream ss(h5::read_string_attribute(g, "names"));
    for (std::string s; std::getline(ss, s, ',');) names.push_back(s);
  } else {
    r.problem("/splits has no attribute names");
  }
  std::vector<double> prop;
  if (h5::has_attribute(g, "proportions"))
    prop = h5::read_array_attribute<double>(g, "proportions");
  if (h5::has_attribute(g, "source")) info.split_source = h5::read_string_attribute(g, "source");
  if (!prop.empty() && prop.size() != names.size())
    r.problem("/splits: " + std::to_string(prop.size()) + " proportions for " +
              std::to_string(names.size()) + " names");
  for (std::size_t k = 0; k < names.size(); ++k)
    info.splits.push_back({names[k], k < prop.size() ? prop[k] : 0.0, 0, 0, 0, 0});
  const auto n = static_cast<std::int64_t>(names.size());
  const auto ss = r.ints("scenes", "split");
  if (!ss) return;
  if (auto p = check_index(*ss, 0, n, "/scenes/split -> /splits names")) r.problem(*p);
  for (auto s : *ss)
    if (s >= 0 && s < n) ++info.splits[static_cast<std::size_t>(s)].scenes;
  const auto os = r.ints("objects", "split");
  if (os) {
    for (std::size_t i = 0; i < os->size(); ++i) {
      const auto s = (*os)[i];
      if (s >= 0 && s < n)
        ++info.splits[static_cast<std::size_t>(s)].objects;
      else if (s != 255)
        r.problem("/objects/split[" + std::to_string(i) + "] = " + std::to_string(s) +
                  ": neither a split nor 255 (none)");
    }
  }
  const auto kept = r.ints("sequences", "kept", true);
  const auto scene = r.ints("sequences", "scene_row", true);
  const auto frames = r.ints("sequences", "num_frames", true);
  const auto object = r.ints("sequences", "object", true);
  if (!kept || !scene || !frames || kept->size() != scene->size() || kept->size() != frames->size())
    return;
  std::int64_t crossing = 0;
  std::string first_crossing;
  for (std::size_t i = 0; i < kept->size(); ++i) {
    const auto row = (*scene)[i];
    if ((*kept)[i] != 1 || row < 0 || row >= static_cast<std::int64_t>(ss->size())) continue;
    const auto s = (*ss)[static_cast<std::size_t>(row)];
    if (s < 0 || s >= n) continue;
    auto& sp = info.splits[static_cast<std::size_t>(s)];
    ++sp.sequences_kept;
    sp.frames += (*frames)[i];
    if (os && object && object->size() == kept->size()) {
      const auto o = (*object)[i];
      if (o >= 0 && o < static_cast<std::int64_t>(os->size()) &&
          (*os)[static_cast<std::size_t>(o)] != s && (*os)[static_cast<std::size_t>(o)] != 255) {
        if (crossing++ == 0)
          first_crossing = "sequence " + std::to_string(i) + " (split " +
                           names[static_cast<std::size_t>(s)] + ") uses object " +
                           std::to_string(o) + " of split " +
                           std::to_string((*os)[static_cast<std::size_t>(o)]);
      }
    }
  }
  if (crossing > 0)
    r.problem(std::to_string(crossing) +
              " kept sequences use an object of another split; first: " + first_crossing);
}

/// The statistics recomputed from the tables, and the stored /statistics compared with them.
void read_statistics(Reader& r, OutputInfo& info) {
  const auto& root = r.root();
  info.statistics_stored = root.has_group("statistics");
  if (!root.has_group("scenes") || !root.has_group("sequences") || !root.has_group("grasps"))
    return;
  StatisticsInput in;
  const auto scene_split = r.ints("scenes", "split", true);
  const std::int64_t nscenes = r.rows("scenes");
  in.scene_split.assign(static_cast<std::size_t>(nscenes), 0);  // no splits: all in train
  if (scene_split && static_cast<std::int64_t>(scene_split->size()) == nscenes)
    for (std::size_t i = 0; i < in.scene_split.size(); ++i)
      in.scene_split[i] = static_cast<std::uint8_t>((*scene_split)[i]);
  if (const auto os = r.ints("objects", "split", true)) {
    for (auto v : *os) in.object_split.push_back(static_cast<std::uint8_t>(v));
  } else {
    in.object_split.assign(static_cast<std::size_t>(r.rows("objects")), 0);
  }
  const auto split_of = [&](std::int64_t row) -> std::uint8_t {
    return row >= 0 && row < nscenes ? in.scene_split[static_cast<std::size_t>(row)] : kNoSplit;
  };
  const auto gs = r.ints("grasps", "scene_row", true);
  const auto gok = r.ints("grasps", "success", true);
  const auto srow = r.ints("sequences", "scene_row", true);
  const auto obj = r.ints("sequences", "object", true);
  const auto frames = r.ints("sequences", "num_frames", true);
  const auto fps = r.doubles("sequences", "fps", true);
  if (!gs || !gok || !srow || !obj || !frames || !fps) return;
  const std::size_t n = srow->size();
  if (gs->size() != gok->size() || obj->size() != n || frames->size() != n || fps->size() != n)
    return;  // reported by the column length check
  std::vector<std::string> reasons;
  try {
    if (root.has_dataset("sequences/drop_reason"))
      reasons = h5::read_strings(root.open_dataset("sequences/drop_reason"));
  } catch (const h5::Error&) {
    return;  // reported by read_sequences
  }
  if (reasons.size() != n) return;
  std::map<std::string, std::int8_t> code;
  for (int d = 0; d < kNumSequenceDrops; ++d)
    code[sequence_drop_name(static_cast<SequenceDrop>(d))] = static_cast<std::int8_t>(d);
  std::array<std::vector<double>, kNumQualityFigures> q;
  for (std::size_t f = 0; f < q.size(); ++f) {
    auto v = r.doubles("sequences", quality_figures()[f].column, true);
    if (!v || v->size() != n) return;
    q[f] = std::move(*v);
  }
  for (std::size_t i = 0; i < gs->size(); ++i)
    in.grasps.push_back({split_of((*gs)[i]), static_cast<std::int8_t>((*gok)[i] == 1)});
  for (std::size_t i = 0; i < n; ++i) {
    SampleRecord rec;
    rec.scene_row = (*srow)[i];
    rec.split = split_of(rec.scene_row);
    rec.object = (*obj)[i];
    const auto c = code.find(reasons[i]);
    if (c == code.end()) {
      r.problem("/sequences/drop_reason[" + std::to_string(i) + "] = \"" + reasons[i] +
                "\": not a known reason");
      return;
    }
    rec.drop = c->second;
    rec.frames = (*frames)[i];
    rec.fps = (*fps)[i];
    for (std::size_t f = 0; f < q.size(); ++f) rec.quality[f] = q[f][i];
    in.samples.push_back(rec);
  }
  info.statistics = compute_statistics(in);
  if (!info.statistics_stored) return;

  // The stored table against the recomputed one: counts exactly, means and maxima to 1e-9
  // relative (they are summed in the same row order, so they normally agree to the bit).
  const DatasetStatistics& s = *info.statistics;
  const std::size_t nrows = s.rows.size();
  std::vector<std::string> names;
  try {
    names = h5::read_strings(root.open_dataset("statistics/split"));
  } catch (const std::exception& e) {
    r.problem(std::string("/statistics/split: unreadable: ") + e.what());
    return;
  }
  if (names.size() != nrows) {
    r.problem("/statistics has " + std::to_string(names.size()) + " rows, expected " +
              std::to_string(nrows) + " (train, val, test, all)");
    return;
  }
  std::int64_t mismatches = 0;
  std::string first;
  const auto differ = [&](const std::string& what, std::size_t row, double stored, double want) {
    const double tol = 1e-9 * std::max({1.0, std::abs(stored), std::abs(want)});
    if (std::abs(stored - want) <= tol) return;
    if (mismatches++ == 0)
      first = "/statistics/" + what + "[" + s.rows[row].name + "] = " + fmt(stored) +
              ", the tables give " + fmt(want);
  };
  for (std::size_t k = 0; k < nrows; ++k)
    if (names[k] != s.rows[k].name) differ("split", k, 0, 1);
  const auto ints = [&](const std::string& col, auto get) {
    const auto v = r.ints("statistics", col);
    if (!v || v->size() != nrows) return;
    for (std::size_t k = 0; k < nrows; ++k)
      differ(col, k, static_cast<double>((*v)[k]), static_cast<double>(get(s.rows[k])));
  };
  const auto reals = [&](const std::string& col, auto get) {
    const auto v = r.doubles("statistics", col);
    if (!v || v->size() != nrows) return;
    for (std::size_t k = 0; k < nrows; ++k) differ(col, k, (*v)[k], get(s.rows[k]));
  };
  using R = SplitStatistics;
  ints("scenes", [](const R& x) { return x.scenes; });
  ints("scenes_with_samples", [](const R& x) { return x.scenes_with_samples; });
  ints("objects", [](const R& x) { return x.objects; });
  ints("objects_used", [](const R& x) { return x.objects_used; });
  ints("attempted", [](const R& x) { return x.attempted; });
  ints("samples", [](const R& x) { return x.samples; });
  ints("frames", [](const R& x) { return x.frames; });
  ints("grasps", [](const R& x) { return x.grasps; });
  ints("grasp_successes", [](const R& x) { return x.grasp_successes; });
  reals("mean_frames", [](const R& x) { return x.mean_frames; });
  reals("mean_seconds", [](const R& x) { return x.mean_seconds; });
  for (int d = 1; d < kNumSequenceDrops; ++d)
    ints(std::string("drop_") + sequence_drop_name(static_cast<SequenceDrop>(d)),
         [d](const R& x) { return x.drops[static_cast<std::size_t>(d)]; });
  for (std::size_t f = 0; f < static_cast<std::size_t>(kNumQualityFigures); ++f) {
    const std::string c = quality_figures()[f].column;
    reals(c + "_mean", [f](const R& x) { return x.quality_mean[f]; });
    reals(c + "_max", [f](const R& x) { return x.quality_max[f]; });
  }
  if (mismatches > 0)
    r.problem(std::to_string(mismatches) +
              " values of /statistics differ from the statistics of the tables; first: " + first);
}

void check_references(Reader& r) {
  r.csr("scenes", "receptacle_offset", "receptacle_count", "receptacles");
  r.csr("approaches", "first_frame", "num_frames", "approach_frames");
  r.csr("grasps", "first_contact", "num_contacts", "grasp_contacts");
  r.csr("sequences", "first_frame", "num_frames", "sequence_frames");
  // Frames own num_object_contacts + num_floor_contacts contact rows.
  if (r.has_table("sequence_frames") && r.has_table("sequence_contacts")) {
    const auto f = r.ints("sequence_frames", "first_contact");
    const auto a = r.ints("sequence_frames", "num_object_contacts");
    const auto b = r.ints("sequence_frames", "num_floor_contacts");
    if (f && a && b && f->size() == a->size() && a->size() == b->size()) {
      std::vector<std::int64_t> n(a->size());
      for (std::size_t i = 0; i < n.size(); ++i) n[i] = (*a)[i] + (*b)[i];
      if (auto p = check_csr(*f, n, r.rows("sequence_contacts"),
                             "/sequence_frames/first_contact + num_object_contacts + "
                             "num_floor_contacts -> /sequence_contacts"))
        r.problem(*p);
    }
  }
  r.index("receptacles", "scene_row", "scenes");
  r.index("floor_windows", "scene_row", "scenes");
  r.index("approaches", "scene_row", "scenes");
  r.index("approaches", "receptacle_row", "receptacles");
  r.index("approaches", "clip", "clips");
  r.index("approaches", "object", "objects", -1);
  r.index("grasps", "scene_row", "scenes");
  r.index("grasps", "approach_row", "approaches");
  r.index("sequences", "scene_row", "scenes");
  r.index("sequences", "approach_row", "approaches");
  r.index("sequences", "grasp_row", "grasps");
  r.index("sequences", "clip", "clips");
  r.index("sequences", "object", "objects");
  r.index("sequence_frames", "sequence_row", "sequences");
  r.csr("augmentation", "first_point", "num_points", "augmentation_points");
  r.index("augmentation", "scene_row", "scenes");
  r.index("augmentation", "approach_row", "approaches");
  r.index("augmentation", "grasp_row", "grasps");
  r.index("augmentation", "sequence_row", "sequences", -1);
}

}  // namespace

std::optional<std::string> check_csr(std::span<const std::int64_t> first,
                                     std::span<const std::int64_t> count, std::int64_t target_rows,
                                     const std::string& what) {
  if (first.size() != count.size())
    return what + ": " + std::to_string(first.size()) + " offsets but " +
           std::to_string(count.size()) + " counts";
  std::int64_t end = 0;
  for (std::size_t i = 0; i < first.size(); ++i) {
    const std::string at = what + ": row " + std::to_string(i) + ": ";
    if (count[i] < 0) return at + "negative count " + std::to_string(count[i]);
    if (first[i] < 0) {
      if (count[i] != 0)
        return at + "offset " + std::to_string(first[i]) + " with " + std::to_string(count[i]) +
               " rows";
      continue;
    }
    if (first[i] != end)
      return at + "offset " + std::to_string(first[i]) + " where the previous rows end at " +
             std::to_string(end) + (first[i] < end ? " (not monotone)" : " (a gap)");
    end = first[i] + count[i];
    if (end > target_rows)
      return at + "rows up to " + std::to_string(end) + " but the target has " +
             std::to_string(target_rows);
  }
  if (end != target_rows)
    return what + ": the offsets end at " + std::to_string(end) + " but the target has " +
           std::to_string(target_rows) + " rows";
  return std::nullopt;
}

std::optional<std::string> check_index(std::span<const std::int64_t> values, std::int64_t lo,
                                       std::int64_t rows, const std::string& what) {
  std::int64_t bad = 0;
  std::size_t first = 0;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (values[i] < lo || values[i] >= rows)
      if (bad++ == 0) first = i;
  if (bad == 0) return std::nullopt;
  return what + ": " + std::to_string(bad) + " values outside [" + std::to_string(lo) + ", " +
         std::to_string(rows) + "), first row " + std::to_string(first) + " = " +
         std::to_string(values[first]);
}

std::optional<std::string> check_column_lengths(
    const std::string& table, const std::vector<std::pair<std::string, std::int64_t>>& columns) {
  if (columns.empty()) return std::nullopt;
  std::map<std::int64_t, int> votes;
  for (const auto& c : columns) ++votes[c.second];
  if (votes.size() == 1) return std::nullopt;
  std::int64_t rows = columns.front().second;
  for (const auto& [n, v] : votes)
    if (v > votes[rows]) rows = n;
  std::string s =
      "/" + table + ": columns of unequal length (" + std::to_string(rows) + " rows in most):";
  for (const auto& c : columns)
    if (c.second != rows) s += " " + c.first + " has " + std::to_string(c.second) + ";";
  s.pop_back();
  return s;
}

std::int64_t count_toml_keys(const std::string& toml) {
  std::int64_t n = 0;
  std::stringstream ss(toml);
  for (std::string line; std::getline(ss, line);) {
    const auto b = line.find_first_not_of(" \t");
    if (b == std::string::npos || line[b] == '#' || line[b] == '[') continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    ++n;
  }
  return n;
}

ColumnStats summarise(std::string name, std::string units, std::vector<double> values) {
  ColumnStats s;
  s.name = std::move(name);
  s.units = std::move(units);
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  s.count = static_cast<std::int64_t>(values.size());
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const std::size_t m = values.size() / 2;
  s.min = values.front();
  s.max = values.back();
  s.median = values.size() % 2 ? values[m] : 0.5 * (values[m - 1] + values[m]);
  return s;
}

OutputInfo read_output_info(const std::filesystem::path& path) {
  // (info describes outputs whose configuration attribute is damaged: not required here.)
  return read_output_info(open_output_file(path, {"schema_version", "mogras_version"}),
                          path.string());
}

OutputInfo read_output_info(const io::h5::File& file, const std::string& name) {
  OutputInfo info;
  info.file = name;
  const auto& root = file.root();
  try {
    info.schema_version = h5::read_attribute<std::int64_t>(root, "schema_version");
    info.mogras_version = h5::read_string_attribute(root, "mogras_version");
  } catch (const h5::Error& e) {
    throw NotOutputError(name + ": not a mogras output (bad version attributes: " + e.what() + ")");
  }
  Reader r(file, info);
  auto str = [&](const char* a, std::string& out) {
    if (h5::has_attribute(root, a)) {
      out = h5::read_string_attribute(root, a);
    } else {
      r.problem(std::string("missing root attribute ") + a);
    }
  };
  str("mogras_commit", info.mogras_commit);
  str("scene_source", info.scene_source);
  str("body_model", info.body_model);
  str("config", info.config);
  info.config_keys = count_toml_keys(info.config);
  if (h5::has_attribute(root, "ranks"))
    info.ranks = h5::read_attribute<std::int64_t>(root, "ranks");
  if (h5::has_attribute(root, "threads"))
    info.threads = h5::read_attribute<std::int64_t>(root, "threads");
  if (h5::has_attribute(root, "wall_seconds"))
    info.wall_seconds = h5::read_attribute<double>(root, "wall_seconds");

  read_tables(r, info);
  if (h5::has_attribute(root, "scenes_processed") && root.has_group("scenes")) {
    const auto n = h5::read_attribute<std::int64_t>(root, "scenes_processed");
    if (n != r.rows("scenes"))
      r.problem("root attribute scenes_processed = " + std::to_string(n) + " but /scenes has " +
                std::to_string(r.rows("scenes")) + " rows");
  }
  check_references(r);
  read_sequences(r, info);
  read_splits(r, info);
  read_statistics(r, info);
  return info;
}

std::string format_output_info(const OutputInfo& info, bool full_config) {
  std::ostringstream o;
  o << info.file << ": mogras output, schema version " << info.schema_version;
  if (info.sequences_version) o << ", sequence tables version " << *info.sequences_version;
  o << "\n  written by mogras " << info.mogras_version;
  if (!info.mogras_commit.empty()) o << " (commit " << info.mogras_commit << ")";
  if (info.ranks && info.threads)
    o << " on " << *info.ranks << " ranks x " << *info.threads << " threads";
  if (info.wall_seconds) o << " in " << fmt(*info.wall_seconds) << " s";
  o << "\n  scenes: " << info.scene_source << ", body model: " << info.body_model << "\n";
  o << "  configuration: " << info.config_keys << " keys";
  if (full_config)
    o << ":\n" << info.config << (info.config.empty() || info.config.back() == '\n' ? "" : "\n");
  else
    o << " (--config prints them)\n";
  o << "tables (rows, columns):\n";
  for (const auto& t : info.tables) {
    char line[160];
    if (t.present)
      std::snprintf(line, sizeof line, "  %-18s %10lld rows %4lld columns\n", t.name.c_str(),
                    static_cast<long long>(t.rows), static_cast<long long>(t.columns));
    else
      std::snprintf(line, sizeof line, "  %-18s    missing\n", t.name.c_str());
    o << line;
  }
  o << "sequences: " << info.sequences_kept << " kept of " << info.sequences << ", "
    << info.sequence_frames << " frames; grasps: " << info.grasp_successes << " of " << info.grasps
    << " meet every hard limit\n";
  if (!info.drop_reasons.empty()) {
    o << "  by outcome:";
    for (const auto& [reason, n] : info.drop_reasons) o << " " << reason << " " << n << ";";
    o.seekp(-1, std::ios_base::cur);
    o << "\n";
  }
  if (!info.quality.empty()) {
    o << "quality of the kept sequences (min / median / max):\n";
    for (const auto& q : info.quality) {
      char line[200];
      if (q.count == 0)
        std::snprintf(line, sizeof line, "  %-24s (no values)\n", q.name.c_str());
      else
        std::snprintf(line, sizeof line, "  %-24s %10.4g %10.4g %10.4g %s\n", q.name.c_str(), q.min,
                      q.median, q.max, q.units == "1" ? "" : q.units.c_str());
      std::string l(line);  // no trailing blanks when there is no unit
      while (l.size() > 1 && l[l.size() - 2] == ' ') l.erase(l.size() - 2, 1);
      o << l;
    }
  }
  if (!info.has_splits) {
    o << "no splits\n";
  } else {
    o << "splits (" << (info.split_source.empty() ? "source unknown" : info.split_source)
      << "): scenes, kept sequences, frames, objects\n";
    for (const auto& s : info.splits) {
      char line[200];
      std::snprintf(line, sizeof line, "  %-8s %5.3f %8lld %10lld %12lld %6lld\n", s.name.c_str(),
                    s.proportion, static_cast<long long>(s.scenes),
                    static_cast<long long>(s.sequences_kept), static_cast<long long>(s.frames),
                    static_cast<long long>(s.objects));
      o << line;
    }
  }
  if (info.statistics) {
    o << "statistics per split (" << (info.statistics_stored ? "/statistics" : "not stored")
      << ", recomputed from the tables):\n";
    std::istringstream t(format_statistics(*info.statistics));
    for (std::string l; std::getline(t, l);) o << "  " << l << "\n";
  }
  if (info.problems.empty()) {
    o << "no problems found\n";
  } else {
    o << info.problems.size() << " problem" << (info.problems.size() == 1 ? "" : "s")
      << " found:\n";
    for (const auto& p : info.problems) o << "  " << p << "\n";
  }
  return o.str();
}

std::string output_info_json(const OutputInfo& info) {
  nlohmann::ordered_json j;
  j["file"] = info.file;
  j["schema_version"] = info.schema_version;
  j["sequences_version"] =
      info.sequences_version ? nlohmann::ordered_json(*info.sequences_version) : nullptr;
  j["mogras_version"] = info.mogras_version;
  j["mogras_commit"] = info.mogras_commit;
  j["scene_source"] = info.scene_source;
  j["body_model"] = info.body_model;
  j["ranks"] = info.ranks ? nlohmann::ordered_json(*info.ranks) : nullptr;
  j["threads"] = info.threads ? nlohmann::ordered_json(*info.threads) : nullptr;
  j["wall_seconds"] = info.wall_seconds ? nlohmann::ordered_json(*info.wall_seconds) : nullptr;
  j["config_keys"] = info.config_keys;
  j["config"] = info.config;
  auto& tables = j["tables"] = nlohmann::ordered_json::object();
  for (const auto& t : info.tables)
    tables[t.name] = t.present ? nlohmann::ordered_json{{"rows", t.rows}, {"columns", t.columns}}
                               : nlohmann::ordered_json(nullptr);
  j["sequences"] = {
      {"total", info.sequences}, {"kept", info.sequences_kept}, {"frames", info.sequence_frames}};
  auto& by = j["sequences"]["by_outcome"] = nlohmann::ordered_json::object();
  for (const auto& [reason, n] : info.drop_reasons) by[reason] = n;
  j["grasps"] = {{"total", info.grasps}, {"successes", info.grasp_successes}};
  auto& q = j["quality"] = nlohmann::ordered_json::object();
  for (const auto& c : info.quality)
    q[c.name] = {{"units", c.units},
                 {"count", c.count},
                 {"min", c.min},
                 {"median", c.median},
                 {"max", c.max}};
  if (info.has_splits) {
    j["splits"] = {{"source", info.split_source}, {"splits", nlohmann::ordered_json::array()}};
    for (const auto& s : info.splits)
      j["splits"]["splits"].push_back({{"name", s.name},
                                       {"proportion", s.proportion},
                                       {"scenes", s.scenes},
                                       {"sequences_kept", s.sequences_kept},
                                       {"frames", s.frames},
                                       {"objects", s.objects}});
  } else {
    j["splits"] = nullptr;
  }
  if (info.statistics) {
    auto& st = j["statistics"] = nlohmann::ordered_json::array();
    for (const auto& x : info.statistics->rows) {
      nlohmann::ordered_json row = {{"split", x.name},
                                    {"scenes", x.scenes},
                                    {"scenes_with_samples", x.scenes_with_samples},
                                    {"objects", x.objects},
                                    {"objects_used", x.objects_used},
                                    {"attempted", x.attempted},
                                    {"samples", x.samples},
                                    {"frames", x.frames},
                                    {"mean_frames", x.mean_frames},
                                    {"mean_seconds", x.mean_seconds},
                                    {"grasps", x.grasps},
                                    {"grasp_successes", x.grasp_successes}};
      auto& drops = row["drops"] = nlohmann::ordered_json::object();
      for (int d = 1; d < kNumSequenceDrops; ++d)
        drops[sequence_drop_name(static_cast<SequenceDrop>(d))] =
            x.drops[static_cast<std::size_t>(d)];
      auto& qual = row["quality"] = nlohmann::ordered_json::object();
      for (std::size_t f = 0; f < static_cast<std::size_t>(kNumQualityFigures); ++f)
        qual[quality_figures()[f].column] = {
            {"mean", x.quality_mean[f]}, {"max", x.quality_max[f]}, {"count", x.quality_count[f]}};
      st.push_back(row);
    }
  } else {
    j["statistics"] = nullptr;
  }
  j["statistics_stored"] = info.statistics_stored;
  j["problems"] = info.problems;
  return j.dump(2) + "\n";
}

}  // namespace mogras::dataset
