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
  for (float s : samples_) known_samples += std::isnan(s) ? 0 : 1;
}

float HeightMap::sample(int i, int j) const {
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return std::nanf("");
  return samples_[std::size_t(i) + std::size_t(nx_) * std::size_t(j)];
}

double HeightMap::value(int i, int j) const {
  const float s = sample(i, j);
  return std::isnan(s) ? 0.0 : double(s);
}

void HeightMap::locate(double x, double y, int& i, int& j, double& u, double& v) const {
  const double gx = (x - origin_.x()) * inv_h_ - 0.5, gy = (y - origin_.y()) * inv_h_ - 0.5;
  const double fx = std::floor(gx), fy = std::floor(gy);
  // Far outside: clamp the index (every sample used is missing, the value is 0 anyway).
  const double lim = 1e9;
  i = int(std::max(-lim, std::min(lim, fx)));
  j = int(std::max(-lim, std::min(lim, fy)));
  u = gx - fx;
  v = gy - fy;
}

double HeightMap::height(double x, double y) const {
  Vec2d g;
  return height(x, y, g);
}

double HeightMap::height(double x, double y, Vec2d& gradient) const {
  gradient.setZero();
  if (samples_.empty()) return 0.0;
  int i, j;
  double u, v;
  locate(x, y, i, j, u, v);
  const double a = value(i, j), b = value(i + 1, j), c = value(i, j + 1), d = value(i + 1, j + 1);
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
