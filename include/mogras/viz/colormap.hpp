#pragma once
// Colour maps for the pictures: a diverging map for signed quantities (floor heights: blue
// below, near-white at 0, red above; ColorBrewer RdBu control points) and the background and
// line colours the pictures share.
#include "mogras/viz/image.hpp"

namespace mogras::viz {

/// t in [-1, 1] (clamped; NaN gives the `missing` colour): -1 dark blue, 0 near white, +1
/// dark red, piecewise linear between 7 control points.
Rgb diverging(double t);

inline constexpr Rgb kMissing{70, 70, 70};   ///< no data (no floor seen from above)
inline constexpr Rgb kPaper{255, 255, 255};  ///< the page around the panels
inline constexpr Rgb kInk{20, 20, 20};       ///< text, scale bar, frames

}  // namespace mogras::viz
