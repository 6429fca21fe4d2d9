#include "mogras/scene/floor_table.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace mogras::scene {

FloorTable floor_table(std::span<const FloorStats> scenes) {
  FloorTable t;
  double sum_z = 0, sum_abs = 0;
  for (const auto& s : scenes) {
    if (s.n == 0) continue;
    ++t.scenes;
    t.vertices += s.n;
    t.average_mean_z += s.mean_z;
    t.average_mean_abs_z += s.mean_abs_z;
    t.average_std += s.std_z;
    sum_z += s.mean_z * static_cast<double>(s.n);
    sum_abs += s.mean_abs_z * static_cast<double>(s.n);
  }
  if (t.scenes == 0) return t;
  const auto ns = static_cast<double>(t.scenes), nv = static_cast<double>(t.vertices);
  t.average_mean_z /= ns;
  t.average_mean_abs_z /= ns;
  t.average_std /= ns;
  t.global_mean_z = sum_z / nv;
  t.global_mean_abs_z = sum_abs / nv;
  // Pooled variance: within-scene plus between-scene parts.
  double m2 = 0;
  for (const auto& s : scenes) {
    if (s.n == 0) continue;
    const double d = s.mean_z - t.global_mean_z;
    m2 += static_cast<double>(s.n) * (s.std_z * s.std_z + d * d);
  }
  t.global_std = std::sqrt(m2 / nv);
  return t;
}

std::string format_floor_table(const FloorTable& b, const FloorTable& a) {
  std::string out;
  char line[160];
  std::snprintf(line, sizeof line, "Floor-vertex z over %zu scenes (%zu floor vertices), metres\n",
                a.scenes, a.vertices);
  out += line;
  std::snprintf(line, sizeof line, "%-32s %12s %12s\n", "statistic", "before", "after");
  out += line;
  const auto row = [&](const char* name, double x, double y) {
    std::snprintf(line, sizeof line, "%-32s %12.5f %12.5f\n", name, x, y);
    out += line;
  };
  row("Average Mean (of |z|)", b.average_mean_abs_z, a.average_mean_abs_z);
  row("Average Mean (of z)", b.average_mean_z, a.average_mean_z);
  row("Average Standard Deviation", b.average_std, a.average_std);
  row("Global Mean (of |z|)", b.global_mean_abs_z, a.global_mean_abs_z);
  row("Global Mean (of z)", b.global_mean_z, a.global_mean_z);
  row("Global Standard Deviation", b.global_std, a.global_std);
  return out;
}

namespace {
nlohmann::json stats_json(const FloorStats& s) {
  return {{"floor_vertices", s.n},
          {"mean_z", s.mean_z},
          {"std_z", s.std_z},
          {"mean_abs_z", s.mean_abs_z}};
}
}  // namespace

std::string floor_report_json(const std::string& scene_id, const FloorRefineOptions& o,
                              const FloorRefineResult& r) {
  nlohmann::json j;
  j["scene_id"] = scene_id;
  j["units"] = "metres, radians, seconds";
  j["options"] = {{"window_size", o.window_size},
                  {"window_stride", o.window_stride},
                  {"min_floor_vertices", o.min_floor_vertices},
                  {"max_window_growth", o.max_window_growth},
                  {"area_weights", o.area_weights},
                  {"start_quantile", o.start_quantile},
                  {"lower_scale", o.lower_scale},
                  {"safeguard", o.safeguard},
                  {"safeguard_tolerance", o.safeguard_tolerance},
                  {"max_iterations", o.max_iterations},
                  {"tolerance", o.tolerance},
                  {"robust_loss", to_string(o.robust_loss)},
                  {"robust_scale", o.robust_scale},
                  {"max_tilt", o.max_tilt},
                  {"coarse_alignment", o.coarse_alignment},
                  {"blend", to_string(o.blend)}};
  j["applied"] = r.applied;
  if (!r.applied) j["skip_reason"] = r.skip_reason;
  j["before"] = stats_json(r.before);
  j["after"] = stats_json(r.after);
  nlohmann::json rot = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    rot.push_back({r.coarse_rotation(i, 0), r.coarse_rotation(i, 1), r.coarse_rotation(i, 2)});
  j["coarse"] = {{"applied", r.coarse_applied},
                 {"tilt", r.coarse_tilt},
                 {"offset", r.coarse_offset},
                 {"iterations", r.coarse_iterations},
                 {"rotation", rot},
                 {"translation",
                  {r.coarse_translation.x(), r.coarse_translation.y(), r.coarse_translation.z()}}};
  j["grid"] = {r.grid_nx, r.grid_ny};
  j["interpolated_windows"] = r.interpolated_windows;
  j["safeguard"] = {{"checked_regions", r.checked_regions},
                    {"rounds", r.safeguard_rounds},
                    {"interpolated_windows", r.safeguard_interpolated},
                    {"uncorrected_windows", r.safeguard_uncorrected},
                    {"worst_region_change", r.worst_region_change}};
  j["seconds"] = r.seconds;
  j["seconds_windows"] = r.seconds_windows;
  nlohmann::json ws = nlohmann::json::array();
  for (const auto& w : r.windows)
    ws.push_back({{"center", {w.center.x(), w.center.y()}},
                  {"half_size", w.half_size},
                  {"floor_vertices", w.floor_vertices},
                  {"tz", w.tz},
                  {"rx", w.rx},
                  {"ry", w.ry},
                  {"iterations", w.iterations},
                  {"converged", w.converged},
                  {"interpolated", w.interpolated},
                  {"uncorrected", w.uncorrected},
                  {"rms_before", w.rms_before},
                  {"rms_after", w.rms_after},
                  {"inlier_fraction", w.inlier_fraction}});
  j["windows"] = ws;
  return j.dump(1);
}

}  // namespace mogras::scene
