#include "mogras/geometry/height_map.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "mogras/core/error.hpp"

namespace mogras::geometry {

HeightMap::HeightMap(const Vec2d& origin, double cell, int nx, int ny, std::vector<float> samples)
    : origin_(origin),
      h_(cell),
      inv_h_(1.0 / cell),
      nx_(nx),
      ny_(ny),
      samples_(std::move(samples)) {
  MOGRAS_CHECK(cell > 0 && std::isfinite(cell), "HeightMap: the cell size must be positive");
  MOGRAS_CHECK(nx >= 0 && ny >= 0, "HeightMap: negative dimensions");
  MOGRAS_CHECK(samples_.size() == std::size_t(nx) * std::size_t(ny),
               "HeightMap: " << samples_.size() << " samples for " << nx << " x " << ny);
  for (float s : samples_) {
    known_samples += std::isnan(s) ? 0 : 1;
    if (s > max_height_) max_height_ = s;  // (false for NaN)
  }
  if (samples_.empty()) return;
  const std::size_t w = std::size_t(nx) + 2;
  padded_.assign(w * (std::size_t(ny) + 2), 0.0f);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const float s = samples_[std::size_t(i) + std::size_t(nx) * std::size_t(j)];
      padded_[std::size_t(i + 1) + w * std::size_t(j + 1)] = std::isnan(s) ? 0.0f : s;
    }
}

float HeightMap::sample(int i, int j) const {
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return std::nanf("");
  return samples_[std::size_t(i) + std::size_t(nx_) * std::size_t(j)];
}

double HeightMap::height(double x, double y, Vec2d& gradient) const {
  gradient.setZero();
  if (samples_.empty()) return 0.0;
  int i, j;
  double u, v;
  locate(x, y, i, j, u, v);
  double a, b, c, d;
  corners(i, j, a, b, c, d);
  gradient.x() = ((b - a) * (1 - v) + (d - c) * v) * inv_h_;
  gradient.y() = ((c - a) * (1 - u) + (d - b) * u) * inv_h_;
  return (a * (1 - u) + b * u) * (1 - v) + (c * (1 - u) + d * u) * v;
}

bool HeightMap::known(double x, double y) const {
  if (samples_.empty()) return false;
  int i, j;
  double u, v;
  locate(x, y, i, j, u, v);
  return !std::isnan(sample(i, j)) && !std::isnan(sample(i + 1, j)) &&
         !std::isnan(sample(i, j + 1)) && !std::isnan(sample(i + 1, j + 1));
}

}  // namespace mogras::geometry
