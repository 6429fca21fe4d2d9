#pragma once
// Reporting of floor refinement. The statistics of the paper's Table 1 over a set of scenes, from
// each scene's floor-vertex z statistics. "Average" columns are means over scenes of the per-scene
// value; "Global" columns pool all floor vertices of all scenes. Both the mean of z and the mean of
// |z| are given: the paper's text does not say which it reports (centred floors have a mean z near
// 0, so the mean of |z| is the informative one).
// See docs/scenes.md, "Table 1 statistics".
#include <span>
#include <string>

#include "mogras/scene/floor_refine.hpp"

namespace mogras::scene {

struct FloorTable {
  std::size_t scenes = 0, vertices = 0;
  double average_mean_z = 0, average_mean_abs_z = 0, average_std = 0;
  double global_mean_z = 0, global_mean_abs_z = 0, global_std = 0;
};

/// Scenes with no floor vertex (n = 0) are left out.
FloorTable floor_table(std::span<const FloorStats> scenes);
/// A plain-text table with a row per statistic and the columns before / after (metres).
std::string format_floor_table(const FloorTable& before, const FloorTable& after);
/// The per-scene report written by `mogras refine-floor` (<id>.floor_report.json): options,
/// statistics before/after, the coarse alignment and every window.
std::string floor_report_json(const std::string& scene_id, const FloorRefineOptions& options,
                              const FloorRefineResult& result);

}  // namespace mogras::scene
