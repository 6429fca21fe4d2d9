#pragma once
// The floor map of `mogras refine-floor --plot` (docs/pictures.md): a top view of the floor's
// height before and after refinement, side by side on one diverging colour scale, with a
// colour bar in mm, a scale bar in metres and the refinement's windows (outlines, and their
// centres: fitted dark, interpolated magenta).
#include <array>
#include <string>
#include <vector>

#include "mogras/geometry/mesh.hpp"
#include "mogras/scene/floor_refine.hpp"
#include "mogras/scene/labels.hpp"
#include "mogras/viz/image.hpp"

namespace mogras::viz {

struct FloorMapOptions {
  std::string title;              ///< printed above the panels (e.g. the scene id)
  double pixels_per_metre = 0.0;  ///< 0: the floor's larger side gets 480 pixels
  /// m: the colour scale spans [-range, +range]; 0: the 99th percentile of |z| of the floor
  /// before refinement, at least 5 mm, rounded up to whole mm.
  double range = 0.0;
  bool windows = true;  ///< draw the windows of the refinement on the "after" panel
};

/// Where things are in the picture: world (x, y) of panel pixel (px, py) is
/// (x0 + (px + 0.5) / ppm, y1 - (py + 0.5) / ppm); north (+y) is up.
struct FloorMapLayout {
  double x0 = 0, y1 = 0, ppm = 0, range = 0;
  int panel_width = 0, panel_height = 0;
  std::array<int, 2> panel_left{}, panel_top{};  ///< before, after
  int bar_left = 0, bar_top = 0, bar_width = 0, bar_height = 0;
};

/// Top-view heights over a w x h pixel grid (layout as above): each pixel centre inside the xy
/// projection of a floor face (all three vertices floor-labelled, scene::is_floor) gets that
/// face's height there, the highest of several; NaN where there is none. Row-major, top row
/// first.
std::vector<float> floor_heights(const geometry::TriMesh& mesh,
                                 const std::vector<scene::Label>& labels, double x0, double y1,
                                 double ppm, int w, int h);

/// The floor map of a scene whose floor was refined from `before` to `after` (the same faces
/// and labels, other vertex positions) by `result`. Throws mogras::Error when no floor face
/// exists.
Image floor_map(const geometry::TriMesh& before, const geometry::TriMesh& after,
                const std::vector<scene::Label>& labels, const scene::FloorRefineResult& result,
                const FloorMapOptions& options, FloorMapLayout* layout = nullptr);

}  // namespace mogras::viz
