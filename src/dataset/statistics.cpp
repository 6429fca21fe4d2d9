#include "mogras/dataset/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "mogras/core/bytes.hpp"
#include "mogras/core/error.hpp"

namespace mogras::dataset {

const std::array<QualityFigure, kNumQualityFigures>& quality_figures() {
  static const std::array<QualityFigure, kNumQualityFigures> figures{{
      {"scene_depth", "m", "deepest body vertex inside the scene, infill frames"},
      {"inside_fraction", "1", "largest per-frame fraction of body vertices in occupied voxels"},
      {"object_depth", "m", "deepest body vertex inside the object, infill frames"},
      {"surface_depth", "m", "deepest foot vertex below the local floor surface, all frames"},
      {"surface_fraction", "1", "fraction of foot vertex-frames below the floor surface"},
      {"sole_gap", "m", "largest height of the lower sole above the floor surface"},
      {"walk_skating", "m/s", "fastest planted sole vertex in the walk frames"},
      {"infill_skating", "m/s", "fastest planted sole vertex in the infill"},
      {"max_velocity_jump", "m/s", "largest joint velocity change, infill and both ends"},
      {"max_acceleration_jump", "m/s^2", "largest joint acceleration change, infill"},
      {"ik_error", "m", "largest miss of a planted ankle target"},
  }};
  return figures;
}

std::array<double, kNumQualityFigures> quality_values(const SequenceRow& q) {
  return {q.scene_depth,           q.inside_fraction,  q.object_depth,
          q.surface_depth,         q.surface_fraction, q.sole_gap,
          q.walk_skating,          q.infill_skating,   q.max_velocity_jump,
          q.max_acceleration_jump, q.ik_error};
}

DatasetStatistics compute_statistics(const StatisticsInput& in) {
  DatasetStatistics out;
  constexpr int all = kNumSplits;
  for (int k = 0; k < kNumSplits; ++k)
    out.rows[static_cast<std::size_t>(k)].name = split_names()[static_cast<std::size_t>(k)];
  out.rows[all].name = "all";
  const auto rows_of = [&](std::uint8_t split, auto&& f) {
    if (split < kNumSplits) f(out.rows[split]);
    f(out.rows[all]);
  };
  for (std::uint8_t s : in.scene_split) rows_of(s, [](SplitStatistics& r) { ++r.scenes; });
  for (std::uint8_t s : in.object_split) rows_of(s, [](SplitStatistics& r) { ++r.objects; });
  for (const GraspRecord& g : in.grasps)
    rows_of(g.split, [&](SplitStatistics& r) {
      ++r.grasps;
      r.grasp_successes += g.success ? 1 : 0;
    });
  std::array<std::set<std::int64_t>, kNumSplits + 1> used, scenes_used;
  std::array<double, kNumSplits + 1> seconds{};
  for (const SampleRecord& q : in.samples) {
    const bool kept = q.drop == 0;
    const std::size_t d = q.drop >= 0 && q.drop < kNumSequenceDrops
                              ? static_cast<std::size_t>(q.drop)
                              : static_cast<std::size_t>(kNumSequenceDrops);
    const auto add = [&](std::size_t row) {
      SplitStatistics& r = out.rows[row];
      ++r.attempted;
      if (d < static_cast<std::size_t>(kNumSequenceDrops)) ++r.drops[d];
      if (!kept) return;
      ++r.samples;
      r.frames += q.frames;
      if (q.fps > 0) seconds[row] += static_cast<double>(q.frames) / q.fps;
      if (q.object >= 0) used[row].insert(q.object);
      scenes_used[row].insert(q.scene_row);
      for (std::size_t f = 0; f < static_cast<std::size_t>(kNumQualityFigures); ++f) {
        const double v = q.quality[f];
        if (!std::isfinite(v)) continue;
        r.quality_max[f] = r.quality_count[f] == 0 ? v : std::max(r.quality_max[f], v);
        r.quality_mean[f] += v;  // the sum, divided below
        ++r.quality_count[f];
      }
    };
    if (q.split < kNumSplits) add(q.split);
    add(all);
  }
  for (std::size_t row = 0; row < out.rows.size(); ++row) {
    SplitStatistics& r = out.rows[row];
    r.objects_used = static_cast<std::int64_t>(used[row].size());
    r.scenes_with_samples = static_cast<std::int64_t>(scenes_used[row].size());
    if (r.samples > 0) {
      r.mean_frames = static_cast<double>(r.frames) / static_cast<double>(r.samples);
      r.mean_seconds = seconds[row] / static_cast<double>(r.samples);
    }
    for (std::size_t f = 0; f < static_cast<std::size_t>(kNumQualityFigures); ++f)
      if (r.quality_count[f] > 0) r.quality_mean[f] /= static_cast<double>(r.quality_count[f]);
  }
  return out;
}

namespace {

/// This rank's rows of the statistics input, from its output block.
struct LocalInput {
  std::vector<std::uint8_t> scene_split;
  std::vector<SampleRecord> samples;
  std::vector<GraspRecord> grasps;
};

LocalInput local_input(const std::vector<SceneResult>& block) {
  LocalInput in;
  for (const SceneResult& r : block) {
    if (r.skipped) continue;
    in.scene_split.push_back(r.split);
    for (const GraspRow& g : r.grasps) in.grasps.push_back({r.split, g.success});
    for (const SequenceRow& q : r.sequences) {
      SampleRecord s;
      s.split = r.split;
      s.scene_row = static_cast<std::int64_t>(in.scene_split.size()) - 1;  // local row
      s.object = r.approaches[static_cast<std::size_t>(q.approach)].object;
      s.drop = q.drop;
      s.frames = q.num_frames;
      s.fps = q.fps;
      s.quality = quality_values(q);
      in.samples.push_back(s);
    }
  }
  return in;
}

void put_figures(ByteWriter& w, const std::array<double, kNumQualityFigures>& a) {
  for (double v : a) w.put(v);
}

}  // namespace

DatasetStatistics gather_statistics(const parallel::Comm& comm,
                                    const std::vector<SceneResult>& block,
                                    const std::vector<std::uint8_t>& object_split) {
  const LocalInput mine = local_input(block);
  ByteWriter w;
  w.put(mine.scene_split);
  w.put(mine.samples);
  w.put(mine.grasps);
  const auto parts = comm.gatherv_bytes(w.bytes());
  std::vector<std::uint8_t> bytes;
  if (comm.is_root()) {
    StatisticsInput in;
    in.object_split = object_split;
    for (const auto& p : parts) {
      ByteReader r(p);
      LocalInput part;
      r.get(part.scene_split);
      r.get(part.samples);
      r.get(part.grasps);
      MOGRAS_CHECK(r.done(), "statistics: trailing bytes");
      const auto first_row = static_cast<std::int64_t>(in.scene_split.size());
      in.scene_split.insert(in.scene_split.end(), part.scene_split.begin(), part.scene_split.end());
      for (SampleRecord& q : part.samples) q.scene_row += first_row;  // rows of the file
      in.samples.insert(in.samples.end(), part.samples.begin(), part.samples.end());
      in.grasps.insert(in.grasps.end(), part.grasps.begin(), part.grasps.end());
    }
    bytes = serialize(compute_statistics(in));
  }
  comm.broadcast_bytes(bytes);
  return deserialize_statistics(bytes);
}

std::string format_statistics(const DatasetStatistics& s) {
  std::string out;
  char line[256];
  const auto add = [&](const char* f, auto... a) {
    std::snprintf(line, sizeof line, f, a...);
    out += line;
  };
  add("%-6s %9s %10s %8s %8s %8s %12s %9s\n", "split", "samples", "frames", "scenes", "objects",
      "used", "mean frames", "mean s");
  for (const SplitStatistics& r : s.rows)
    add("%-6s %9lld %10lld %8lld %8lld %8lld %12.1f %9.2f\n", r.name.c_str(),
        static_cast<long long>(r.samples), static_cast<long long>(r.frames),
        static_cast<long long>(r.scenes), static_cast<long long>(r.objects),
        static_cast<long long>(r.objects_used), r.mean_frames, r.mean_seconds);
  out += "samples tried and dropped by reason (% of tried):\n";
  add("%-6s %7s %7s", "split", "tried", "kept");
  std::vector<int> reasons;  // the reasons that occur anywhere
  for (int d = 1; d < kNumSequenceDrops; ++d)
    if (s.rows[kNumSplits].drops[static_cast<std::size_t>(d)] > 0) reasons.push_back(d);
  for (int d : reasons) add(" %19s", sequence_drop_name(static_cast<SequenceDrop>(d)));
  out += "\n";
  for (const SplitStatistics& r : s.rows) {
    add("%-6s %7lld %7lld", r.name.c_str(), static_cast<long long>(r.attempted),
        static_cast<long long>(r.samples));
    for (int d : reasons) {
      const auto n = r.drops[static_cast<std::size_t>(d)];
      add(" %10lld (%5.1f%%)", static_cast<long long>(n),
          r.attempted > 0 ? 100.0 * static_cast<double>(n) / static_cast<double>(r.attempted)
                          : 0.0);
    }
    out += "\n";
  }
  if (reasons.empty()) out += "(no sample was dropped)\n";
  out += "grasps meeting every hard limit:";
  for (const SplitStatistics& r : s.rows)
    add(" %s %lld of %lld;", r.name.c_str(), static_cast<long long>(r.grasp_successes),
        static_cast<long long>(r.grasps));
  out.back() = '\n';
  out += "quality of the kept samples, mean / max:\n";
  add("%-22s %-6s", "figure", "units");
  for (const SplitStatistics& r : s.rows) add(" %21s", r.name.c_str());
  out += "\n";
  for (std::size_t f = 0; f < static_cast<std::size_t>(kNumQualityFigures); ++f) {
    add("%-22s %-6s", quality_figures()[f].column, quality_figures()[f].units);
    for (const SplitStatistics& r : s.rows) {
      if (r.quality_count[f] == 0)
        add(" %21s", "-");
      else
        add(" %10.3g /%9.3g", r.quality_mean[f], r.quality_max[f]);
    }
    out += "\n";
  }
  return out;
}

std::vector<std::uint8_t> serialize(const DatasetStatistics& s) {
  ByteWriter w;
  for (const SplitStatistics& r : s.rows) {
    w.put(r.name);
    for (std::int64_t v : {r.scenes, r.scenes_with_samples, r.objects, r.objects_used, r.attempted,
                           r.samples, r.frames, r.grasps, r.grasp_successes})
      w.put(v);
    w.put(r.mean_frames);
    w.put(r.mean_seconds);
    for (std::int64_t v : r.drops) w.put(v);
    put_figures(w, r.quality_mean);
    put_figures(w, r.quality_max);
    for (std::int64_t v : r.quality_count) w.put(v);
  }
  return std::move(w.bytes());
}

DatasetStatistics deserialize_statistics(const std::vector<std::uint8_t>& bytes) {
  DatasetStatistics s;
  ByteReader rd(bytes);
  for (SplitStatistics& r : s.rows) {
    rd.get(r.name);
    for (std::int64_t* v : {&r.scenes, &r.scenes_with_samples, &r.objects, &r.objects_used,
                            &r.attempted, &r.samples, &r.frames, &r.grasps, &r.grasp_successes})
      *v = rd.get<std::int64_t>();
    r.mean_frames = rd.get<double>();
    r.mean_seconds = rd.get<double>();
    for (std::int64_t& v : r.drops) v = rd.get<std::int64_t>();
    for (double& v : r.quality_mean) v = rd.get<double>();
    for (double& v : r.quality_max) v = rd.get<double>();
    for (std::int64_t& v : r.quality_count) v = rd.get<std::int64_t>();
  }
  MOGRAS_CHECK(rd.done(), "statistics: trailing bytes");
  return s;
}

}  // namespace mogras::dataset
