#include "mogras/dataset/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>

#include "mogras/core/base64.hpp"
#include "mogras/core/bytes.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/dataset/output_info.hpp"
#include "mogras/dataset/preview.hpp"
#include "mogras/dataset/scene_record.hpp"
#include "mogras/dataset/statistics.hpp"
#include "mogras/eval/benchmark.hpp"
#include "mogras/io/h5/error.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/group.hpp"
#include "mogras/io/h5/read.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/viz/png.hpp"

namespace mogras::dataset {

namespace fs = std::filesystem;
namespace h5 = io::h5;

void validate(const ReportOptions& o) {
  OptionCheck check("report");
  check.require(o.previews >= 0 && o.previews <= 12, "previews", o.previews, "0 .. 12");
  check.require(o.width >= 32 && o.width <= 4096, "width", o.width, "32 .. 4096");
  check.require(o.height >= 32 && o.height <= 4096, "height", o.height, "32 .. 4096");
}

fs::path default_report_path(const fs::path& output) {
  fs::path p = output;
  p.replace_extension(".report.html");
  return p;
}

namespace {

std::string esc(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string num(double v, const char* f = "%.3g") {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string pct(std::int64_t part, std::int64_t whole) {
  return whole > 0 ? num(100.0 * double(part) / double(whole), "%.1f") + " %" : "-";
}

// ---- what the page shows, read from the file ----

struct Timing {
  std::vector<std::string> stages;           ///< the stage columns present, in file order
  std::vector<std::vector<double>> seconds;  ///< per stage, per row
  std::vector<double> total;
  std::vector<std::int64_t> rank, threads, index;
};

struct PreviewItem {
  std::string kind;
  std::int64_t row = 0;
};

struct PreviewResult {
  std::string caption, error;
  std::vector<std::uint8_t> png;
  int width = 0, height = 0;
};

struct Data {
  OutputInfo info;
  std::vector<std::vector<double>> quality;  ///< per quality figure, the kept rows' finite values
  std::array<std::int64_t, 5> limit_failures{};  ///< grasps failing each limit bit
  Timing timing;
  std::map<std::int64_t, std::string> scene_id;  ///< catalogue index -> id (processed, skipped)
  std::vector<PreviewItem> previews;
};

template <class T>
std::vector<T> column(const h5::Group& root, const std::string& path) {
  if (!root.has_dataset(path)) return {};
  return h5::read_all<T>(root.open_dataset(path)).values;
}

Data read_data(const fs::path& path, const ReportOptions& opt) {
  Data d;
  // NotOutputError for what is not an output; the file is opened once for all that is read.
  const h5::File file = open_output_file(path, {"schema_version", "mogras_version"});
  d.info = read_output_info(file, path.string());
  const auto& root = file.root();
  const auto kept = column<std::int64_t>(root, "sequences/kept");
  d.quality.resize(quality_figures().size());
  for (std::size_t f = 0; f < quality_figures().size(); ++f) {
    const auto v = column<double>(root, std::string("sequences/") + quality_figures()[f].column);
    for (std::size_t k = 0; k < v.size() && k < kept.size(); ++k)
      if (kept[k] != 0 && std::isfinite(v[k])) d.quality[f].push_back(v[k]);
  }
  const auto failed = column<std::int64_t>(root, "grasps/failed_limits");
  for (const auto m : failed)
    for (std::size_t b = 0; b < d.limit_failures.size(); ++b)
      if (m > 0 && (m >> b) & 1) ++d.limit_failures[b];

  static const char* kStages[] = {"load",      "floor", "collision", "receptacles", "alignment",
                                  "placement", "grasp", "infill",    "contacts",    "augmentation"};
  Timing& t = d.timing;
  t.total = column<double>(root, "timing/total");
  t.rank = column<std::int64_t>(root, "timing/rank");
  t.threads = column<std::int64_t>(root, "timing/threads");
  t.index = column<std::int64_t>(root, "timing/index");
  for (const char* s : kStages) {
    auto v = column<double>(root, std::string("timing/") + s);
    if (v.size() != t.total.size() || v.empty()) continue;
    t.stages.emplace_back(s);
    t.seconds.push_back(std::move(v));
  }
  if (t.rank.size() != t.total.size() || t.index.size() != t.total.size()) t = Timing{};
  for (const char* table : {"scenes", "skipped"}) {
    if (!root.has_dataset(std::string(table) + "/id")) continue;
    const auto ids = h5::read_strings(root.open_dataset(std::string(table) + "/id"));
    const auto idx = column<std::int64_t>(root, std::string(table) + "/index");
    for (std::size_t k = 0; k < ids.size() && k < idx.size(); ++k) d.scene_id[idx[k]] = ids[k];
  }

  // Previews: the first kept sequence as a strip, then successful grasps, a scene each first.
  const int want = opt.previews;
  for (std::size_t k = 0; k < kept.size() && want > 0; ++k)
    if (kept[k] != 0) {
      d.previews.push_back({"sequence", static_cast<std::int64_t>(k)});
      break;
    }
  const auto success = column<std::int64_t>(root, "grasps/success");
  const auto scene_row = column<std::int64_t>(root, "grasps/scene_row");
  std::vector<std::int64_t> seen;
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t k = 0; k < success.size() && k < scene_row.size(); ++k) {
      if (static_cast<int>(d.previews.size()) >= want) break;
      if (success[k] == 0) continue;
      const bool new_scene = std::find(seen.begin(), seen.end(), scene_row[k]) == seen.end();
      const bool taken = std::any_of(d.previews.begin(), d.previews.end(), [&](const auto& p) {
        return p.kind == "grasp" && p.row == static_cast<std::int64_t>(k);
      });
      if (taken || (pass == 0 && !new_scene)) continue;
      seen.push_back(scene_row[k]);
      d.previews.push_back({"grasp", static_cast<std::int64_t>(k)});
    }
  if (d.previews.empty() && want > 0 && d.info.sequences == 0 && root.has_dataset("scenes/id") &&
      root.open_dataset("scenes/id").rows() > 0)
    d.previews.push_back({"scene", 0});
  return d;
}

// ---- SVG charts ----

/// A histogram of `v` in `bins` bins from its min to its max.
std::string histogram(const std::vector<double>& v, const std::string& units) {
  if (v.empty()) return "<p class=\"note\">no kept samples</p>";
  const double lo = *std::min_element(v.begin(), v.end()),
               hi = *std::max_element(v.begin(), v.end());
  constexpr int kBins = 20, W = 300, H = 90, L = 4, B = 18;
  std::array<std::int64_t, kBins> n{};
  for (const double x : v) {
    int b = hi > lo ? static_cast<int>((x - lo) / (hi - lo) * kBins) : 0;
    n[static_cast<std::size_t>(std::clamp(b, 0, kBins - 1))]++;
  }
  const std::int64_t top = *std::max_element(n.begin(), n.end());
  std::ostringstream s;
  s << "<svg class=\"hist\" width=\"" << W + 2 * L << "\" height=\"" << H + B
    << "\" role=\"img\"><title>" << v.size() << " values from " << num(lo) << " to " << num(hi)
    << " " << esc(units) << "</title>";
  const double bw = double(W) / kBins;
  for (int b = 0; b < kBins; ++b) {
    const double h = top > 0 ? double(H - 4) * double(n[std::size_t(b)]) / double(top) : 0;
    s << "<rect x=\"" << num(L + b * bw, "%.1f") << "\" y=\"" << num(H - h, "%.1f") << "\" width=\""
      << num(bw - 1, "%.1f") << "\" height=\"" << num(h, "%.1f") << "\"><title>"
      << n[std::size_t(b)] << "</title></rect>";
  }
  s << "<line x1=\"" << L << "\" y1=\"" << H << "\" x2=\"" << W + L << "\" y2=\"" << H
    << "\" class=\"axis\"/>"
    << "<text x=\"" << L << "\" y=\"" << H + 14 << "\">" << num(lo) << "</text>"
    << "<text x=\"" << W + L << "\" y=\"" << H + 14 << "\" text-anchor=\"end\">" << num(hi) << " "
    << esc(units) << "</text></svg>";
  return s.str();
}

/// Horizontal bars, one per label, scaled to the largest value.
std::string bars(const std::vector<std::pair<std::string, double>>& rows, const std::string& unit) {
  double top = 0;
  for (const auto& r : rows) top = std::max(top, r.second);
  constexpr int W = 260, H = 16;
  std::ostringstream s;
  s << "<table class=\"bars\">";
  for (const auto& [label, value] : rows) {
    const double w = top > 0 ? W * value / top : 0;
    s << "<tr><td>" << esc(label) << "</td><td><svg width=\"" << W << "\" height=\"" << H
      << "\"><rect width=\"" << num(w, "%.1f") << "\" height=\"" << H - 2
      << "\"/></svg></td><td class=\"n\">" << num(value, "%.4g") << esc(unit) << "</td></tr>";
  }
  s << "</table>";
  return s.str();
}

/// Seconds per rank, stacked by stage.
std::string rank_chart(const Timing& t) {
  std::int64_t ranks = 0;
  for (const auto r : t.rank) ranks = std::max(ranks, r + 1);
  if (ranks == 0) return "";
  std::vector<std::vector<double>> per(static_cast<std::size_t>(ranks),
                                       std::vector<double>(t.stages.size(), 0.0));
  std::vector<double> total(static_cast<std::size_t>(ranks), 0.0);
  std::vector<std::int64_t> scenes(static_cast<std::size_t>(ranks), 0);
  for (std::size_t k = 0; k < t.total.size(); ++k) {
    if (t.rank[k] < 0) continue;
    const auto r = static_cast<std::size_t>(t.rank[k]);
    total[r] += t.total[k];
    ++scenes[r];
    for (std::size_t s = 0; s < t.stages.size(); ++s) per[r][s] += t.seconds[s][k];
  }
  const double top = *std::max_element(total.begin(), total.end());
  constexpr int W = 420, H = 18;
  std::ostringstream s;
  s << "<table class=\"bars\"><tr><th>rank</th><th>seconds by stage</th><th>scenes</th>"
       "<th>busy</th></tr>";
  for (std::size_t r = 0; r < per.size(); ++r) {
    s << "<tr><td>" << r << "</td><td><svg width=\"" << W << "\" height=\"" << H << "\">";
    double x = 0;
    for (std::size_t st = 0; st < t.stages.size(); ++st) {
      const double w = top > 0 ? W * per[r][st] / top : 0;
      s << "<rect class=\"s" << st << "\" x=\"" << num(x, "%.2f") << "\" width=\"" << num(w, "%.2f")
        << "\" height=\"" << H - 2 << "\"><title>" << t.stages[st] << ": " << num(per[r][st])
        << " s</title></rect>";
      x += w;
    }
    s << "</svg></td><td class=\"n\">" << scenes[r] << "</td><td class=\"n\">"
      << num(total[r], "%.1f") << " s</td></tr>";
  }
  s << "</table><p class=\"legend\">";
  for (std::size_t st = 0; st < t.stages.size(); ++st)
    s << "<span><svg width=\"10\" height=\"10\"><rect class=\"s" << st
      << "\" width=\"10\" height=\"10\"/></svg> " << t.stages[st] << "</span> ";
  s << "</p>";
  return s.str();
}

// ---- the page ----

constexpr const char* kStyle = R"css(
body { font-family: sans-serif; margin: 1.5em auto; max-width: 70em; color: #222; padding: 0 1em; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.5em 0; }
td, th { padding: 0.15em 0.6em; text-align: left; } td.n, th.n { text-align: right; }
table.grid td, table.grid th { border: 1px solid #ddd; } table.grid th { background: #f2f2f2; }
.problems { background: #fde8e8; border: 1px solid #c33; padding: 0.5em 1em; }
.note { color: #777; } .legend span { margin-right: 1em; font-size: 0.9em; }
.figs { display: flex; flex-wrap: wrap; gap: 1em; }
.fig { border: 1px solid #ddd; padding: 0.5em; } .fig h3 { font-size: 0.95em; margin: 0 0 0.3em; }
.fig p { font-size: 0.85em; margin: 0.2em 0; color: #555; }
svg rect { fill: #4a7ab5; } svg .axis { stroke: #888; } svg text { font-size: 10px; fill: #555; }
.s0 { fill: #4e79a7; } .s1 { fill: #f28e2b; } .s2 { fill: #e15759; } .s3 { fill: #76b7b2; }
.s4 { fill: #59a14f; } .s5 { fill: #edc948; } .s6 { fill: #b07aa1; } .s7 { fill: #ff9da7; }
.s8 { fill: #9c755f; } .s9 { fill: #bab0ac; }
img.preview { max-width: 100%; border: 1px solid #ccc; }
pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
)css";

std::string page(const fs::path& output, const Data& d, const std::vector<PreviewResult>& pics) {
  const OutputInfo& info = d.info;
  std::ostringstream s;
  const std::string name = output.filename().string();
  s << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"generator\" content=\"mogras " << esc(info.mogras_version) << "\">\n"
    << "<title>mogras run report: " << esc(name) << "</title>\n<style>" << kStyle
    << "</style>\n</head>\n<body>\n";
  s << "<h1>mogras run report: " << esc(name) << "</h1>\n<table>";
  const auto row = [&](const std::string& k, const std::string& v) {
    s << "<tr><th>" << esc(k) << "</th><td>" << esc(v) << "</td></tr>";
  };
  row("file", output.string());
  row("mogras", info.mogras_version + " (" + info.mogras_commit + ")");
  row("scenes", info.scene_source);
  row("body model", info.body_model);
  if (info.ranks || info.threads)
    row("ranks x threads", (info.ranks ? std::to_string(*info.ranks) : "?") + " x " +
                               (info.threads ? std::to_string(*info.threads) : "?"));
  if (info.wall_seconds) row("wall time", num(*info.wall_seconds, "%.1f") + " s");
  row("samples kept", std::to_string(info.sequences_kept) + " of " +
                          std::to_string(info.sequences) + " (" +
                          pct(info.sequences_kept, info.sequences) + "), " +
                          std::to_string(info.sequence_frames) + " frames");
  row("grasps meeting every limit", std::to_string(info.grasp_successes) + " of " +
                                        std::to_string(info.grasps) + " (" +
                                        pct(info.grasp_successes, info.grasps) + ")");
  s << "</table>\n";
  if (!info.problems.empty()) {
    s << "<div class=\"problems\"><b>" << info.problems.size()
      << " problems found in the file</b> (<code>mogras info</code>):<ul>";
    for (const auto& p : info.problems) s << "<li>" << esc(p) << "</li>";
    s << "</ul></div>\n";
  }

  // The dataset per split.
  s << "<h2>Dataset</h2>\n";
  if (info.statistics) {
    s << "<table class=\"grid\"><tr><th>split</th><th class=\"n\">scenes</th><th class=\"n\">with "
         "samples</th><th class=\"n\">objects used</th><th class=\"n\">attempted</th><th "
         "class=\"n\">samples</th><th class=\"n\">frames</th><th class=\"n\">mean length</th><th "
         "class=\"n\">grasps ok</th></tr>";
    for (const auto& r : info.statistics->rows)
      s << "<tr><td>" << esc(r.name) << "</td><td class=\"n\">" << r.scenes
        << "</td><td class=\"n\">" << r.scenes_with_samples << "</td><td class=\"n\">"
        << r.objects_used << " / " << r.objects << "</td><td class=\"n\">" << r.attempted
        << "</td><td class=\"n\">" << r.samples << "</td><td class=\"n\">" << r.frames
        << "</td><td class=\"n\">" << num(r.mean_seconds, "%.2f") << " s</td><td class=\"n\">"
        << r.grasp_successes << " / " << r.grasps << "</td></tr>";
    s << "</table>\n";
  } else {
    s << "<p class=\"note\">The file has no split columns to compute the statistics from.</p>\n";
  }

  // Where the samples were lost.
  s << "<h2>Where samples were lost</h2>\n";
  std::vector<std::pair<std::string, double>> drops;
  if (info.statistics) {
    const auto& all = info.statistics->rows.back();
    for (int k = 0; k < kNumSequenceDrops; ++k)
      drops.emplace_back(sequence_drop_name(static_cast<SequenceDrop>(k)),
                         double(all.drops[static_cast<std::size_t>(k)]));
  } else {
    for (const auto& [reason, n] : info.drop_reasons) drops.emplace_back(reason, double(n));
  }
  s << "<div class=\"figs\"><div class=\"fig\"><h3>samples by outcome (/sequences "
       "drop_reason)</h3>"
    << bars(drops, "") << "</div>";
  std::vector<std::pair<std::string, double>> limits;
  for (std::size_t b = 0; b < d.limit_failures.size(); ++b)
    limits.emplace_back(eval::failed_limit_names(1u << b), double(d.limit_failures[b]));
  s << "<div class=\"fig\"><h3>grasps failing each hard limit (/grasps failed_limits)</h3>"
    << bars(limits, "") << "</div></div>\n";

  // Quality of the kept samples.
  s << "<h2>Quality of the kept samples</h2>\n<div class=\"figs\">";
  for (std::size_t f = 0; f < quality_figures().size(); ++f) {
    const auto& q = quality_figures()[f];
    const ColumnStats st = summarise(q.column, q.units, d.quality[f]);
    std::string summary = "no values";
    if (st.count > 0)
      summary = std::to_string(st.count) + " samples: min " + num(st.min) + ", median " +
                num(st.median) + ", max " + num(st.max) + " " + q.units;
    s << "<div class=\"fig\"><h3>" << esc(q.column) << "</h3><p>" << esc(q.description) << "</p>"
      << histogram(d.quality[f], q.units) << "<p>" << esc(summary) << "</p></div>";
  }
  s << "</div>\n";

  // Time.
  const Timing& t = d.timing;
  s << "<h2>Time</h2>\n";
  if (t.total.empty()) {
    s << "<p class=\"note\">no /timing table</p>\n";
  } else {
    std::vector<std::pair<std::string, double>> stage;
    for (std::size_t st = 0; st < t.stages.size(); ++st) {
      double sum = 0;
      for (const double x : t.seconds[st]) sum += x;
      stage.emplace_back(t.stages[st], sum);
    }
    s << "<div class=\"figs\"><div class=\"fig\"><h3>seconds per stage, all scenes</h3>"
      << bars(stage, " s") << "</div><div class=\"fig\"><h3>seconds per rank</h3>" << rank_chart(t)
      << "</div></div>\n";
    std::vector<std::size_t> order(t.total.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return t.total[a] > t.total[b]; });
    order.resize(std::min<std::size_t>(order.size(), 8));
    s << "<h3>slowest scenes</h3><table class=\"grid\"><tr><th>scene</th><th "
         "class=\"n\">rank</th><th class=\"n\">threads</th><th class=\"n\">seconds</th></tr>";
    for (const auto k : order) {
      const auto it = d.scene_id.find(t.index[k]);
      s << "<tr><td>" << esc(it != d.scene_id.end() ? it->second : std::to_string(t.index[k]))
        << "</td><td class=\"n\">" << t.rank[k] << "</td><td class=\"n\">"
        << (k < t.threads.size() ? std::to_string(t.threads[k]) : "?") << "</td><td class=\"n\">"
        << num(t.total[k], "%.2f") << "</td></tr>";
    }
    s << "</table>\n";
  }

  // Previews.
  s << "<h2>Previews</h2>\n";
  if (pics.empty()) s << "<p class=\"note\">none (no kept samples, or previews = 0)</p>\n";
  for (std::size_t k = 0; k < pics.size(); ++k) {
    const auto& p = pics[k];
    const std::string what = d.previews[k].kind + " " + std::to_string(d.previews[k].row);
    if (!p.error.empty()) {
      s << "<p class=\"problems\">" << esc(what) << ": not rendered: " << esc(p.error) << "</p>\n";
      continue;
    }
    s << "<figure><img class=\"preview\" alt=\"" << esc(what) << "\" width=\"" << p.width
      << "\" height=\"" << p.height << "\" src=\"data:image/png;base64," << base64_encode(p.png)
      << "\"><figcaption>" << esc(p.caption) << " (<code>mogras render " << esc(name) << " --"
      << esc(d.previews[k].kind) << " " << d.previews[k].row << "</code>)</figcaption></figure>\n";
  }

  s << "<h2>Configuration</h2>\n<details><summary>" << info.config_keys
    << " keys (the run's stored configuration, <code>mogras info --config</code>)</summary><pre>"
    << esc(info.config) << "</pre></details>\n";
  s << "<p class=\"note\">Written by <code>mogras report</code> from " << esc(name)
    << " alone; docs/pictures.md.</p>\n</body>\n</html>\n";
  return s.str();
}

std::vector<std::uint8_t> pack(const std::vector<PreviewItem>& items) {
  ByteWriter w;
  w.put(static_cast<std::uint64_t>(items.size()));
  for (const auto& p : items) {
    w.put(p.kind);
    w.put(p.row);
  }
  return std::move(w.bytes());
}

std::vector<PreviewItem> unpack_items(const std::vector<std::uint8_t>& b) {
  ByteReader r(b);
  std::vector<PreviewItem> items(static_cast<std::size_t>(r.get<std::uint64_t>()));
  for (auto& p : items) {
    r.get(p.kind);
    p.row = r.get<std::int64_t>();
  }
  return items;
}

}  // namespace

ReportInfo write_report(const fs::path& output, const fs::path& html, const ReportOptions& opt,
                        const parallel::Comm& comm, const body::BodyModel* given) {
  validate(opt);
  // Rank 0 reads; a file that is not an output is refused on every rank.
  // Any failure there is raised on every rank (the others would wait for the previews).
  std::optional<Data> data;
  std::string refusal;
  std::int32_t not_output = 0;
  std::vector<std::uint8_t> items;
  if (comm.is_root()) {
    try {
      data.emplace(read_data(output, opt));
      items = pack(data->previews);
    } catch (const NotOutputError& e) {
      refusal = e.what();
      not_output = 1;
    } catch (const std::exception& e) {
      refusal = output.string() + ": cannot be read for the report: " + e.what();
    }
  }
  comm.broadcast(refusal);
  comm.broadcast(not_output);
  if (!refusal.empty()) {
    if (not_output) throw NotOutputError(refusal);
    throw Error(refusal);
  }
  comm.broadcast_bytes(items);
  const std::vector<PreviewItem> previews = unpack_items(items);

  // This rank's previews (the body model built once per rank, when a preview needs it).
  ByteWriter mine;
  std::optional<body::BodyModel> body;
  for (std::size_t k = static_cast<std::size_t>(comm.rank()); k < previews.size();
       k += static_cast<std::size_t>(comm.size())) {
    PreviewOptions po;
    po.kind = previews[k].kind;
    po.row = previews[k].row;
    po.width = opt.width;
    po.height = opt.height;
    po.frames = 4;
    PreviewResult r;
    try {
      PreviewInfo pi;
      if (!given && !body && po.kind != "scene") body.emplace(preview_body(output));
      const viz::Image img =
          render_preview(output, po, &pi, given ? given : (body ? &*body : nullptr));
      r.png = viz::encode_png(img);
      r.width = img.width();
      r.height = img.height();
      r.caption = pi.scene_id + ": " + pi.caption;
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    mine.put(static_cast<std::uint64_t>(k));
    mine.put(r.caption);
    mine.put(r.error);
    mine.put(r.png);
    mine.put(static_cast<std::int32_t>(r.width));
    mine.put(static_cast<std::int32_t>(r.height));
  }
  const std::vector<std::uint8_t> bytes = std::move(mine.bytes());
  const auto all = comm.gatherv_bytes(bytes);
  ReportInfo info;
  if (!comm.is_root()) return info;
  std::vector<PreviewResult> pics(previews.size());
  for (const auto& b : all) {
    ByteReader r(b);
    while (!r.done()) {
      const auto k = static_cast<std::size_t>(r.get<std::uint64_t>());
      MOGRAS_CHECK(k < pics.size(), "report: preview index out of range");
      r.get(pics[k].caption);
      r.get(pics[k].error);
      r.get(pics[k].png);
      pics[k].width = r.get<std::int32_t>();
      pics[k].height = r.get<std::int32_t>();
    }
  }
  for (std::size_t k = 0; k < pics.size(); ++k) {
    if (pics[k].error.empty())
      ++info.previews;
    else
      info.preview_errors.push_back(previews[k].kind + " " + std::to_string(previews[k].row) +
                                    ": " + pics[k].error);
  }
  const std::string text = page(output, *data, pics);
  if (html.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(html.parent_path(), ec);  // a failure shows in the write's error
  }
  io::write_file_atomic(html, text);
  info.bytes = text.size();
  return info;
}

}  // namespace mogras::dataset
