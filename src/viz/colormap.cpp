#include "mogras/viz/colormap.hpp"

#include <algorithm>
#include <cmath>

namespace mogras::viz {

Rgb diverging(double t) {
  if (std::isnan(t)) return kMissing;
  // RdBu (reversed: negative blue), 7 classes.
  static constexpr double kStops[7][3] = {{33, 102, 172},  {103, 169, 207}, {209, 229, 240},
                                          {247, 247, 247}, {253, 219, 199}, {239, 138, 98},
                                          {178, 24, 43}};
  const double u = (std::clamp(t, -1.0, 1.0) + 1.0) * 3.0;  // [0, 6]
  const int i = std::min(static_cast<int>(u), 5);
  const double f = u - i;
  const auto mix = [&](int k) {
    return static_cast<std::uint8_t>(
        std::lround(kStops[i][k] + f * (kStops[i + 1][k] - kStops[i][k])));
  };
  return {mix(0), mix(1), mix(2)};
}

}  // namespace mogras::viz
