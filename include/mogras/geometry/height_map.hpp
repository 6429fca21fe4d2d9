#pragma once
// A height field z = h(x, y) on a regular 2-D grid of samples at cell centres: the local floor
// surface of a scene (scene/floor_surface.hpp builds it from the floor-labelled faces). World
// frame: +Z up, metres. Samples may be unknown (NaN); queries never return NaN: an unknown
// sample (and any point outside the grid) takes the fallback height 0, the plane the refined
// floor is aligned to, and known() tells whether a query used only known samples.
// Details: docs/scenes.md, "Floor surface".
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "mogras/core/types.hpp"

namespace mogras::geometry {

class HeightMap {
 public:
  /// Empty map: the plane z = 0 everywhere (the behaviour before floor surfaces).
  HeightMap() = default;
  /// nx x ny samples (x fastest) at origin + cell (i + 1/2, j + 1/2); NaN = unknown. Throws
  /// mogras::Error for a non-positive cell, negative dimensions or a size mismatch.
  HeightMap(const Vec2d& origin, double cell, int nx, int ny, std::vector<float> samples);

  bool empty() const { return samples_.empty(); }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double cell_size() const { return h_; }
  const Vec2d& origin() const { return origin_; }
  const std::vector<float>& samples() const { return samples_; }
  /// Sample (i, j) (NaN when unknown or outside).
  float sample(int i, int j) const;
  Vec2d sample_point(int i, int j) const { return origin_ + h_ * Vec2d(i + 0.5, j + 0.5); }

  /// Height at (x, y): bilinear in the four samples around the point (cell-centre lattice),
  /// unknown or missing samples counting as 0. Continuous everywhere, exact at sample points.
  /// Inline: the alignment and the sequence metrics call it for every sole vertex of every
  /// frame of every candidate.
  double height(double x, double y) const {
    if (samples_.empty()) return 0.0;
    int i, j;
    double u, v;
    locate(x, y, i, j, u, v);
    double a, b, c, d;
    corners(i, j, a, b, c, d);
    return (a * (1 - u) + b * u) * (1 - v) + (c * (1 - u) + d * u) * v;
  }
  /// Height and its gradient (dh/dx, dh/dy) of the bilinear patch (one-sided on patch edges).
  double height(double x, double y, Vec2d& gradient) const;
  /// True when every sample the bilinear query at (x, y) uses is known (false on an empty map).
  bool known(double x, double y) const;

  /// No height() exceeds this by more than 1e-12 (1 + |max_height()|) (the bilinear weights'
  /// rounding): the largest known sample, or 0 (the height of unknown samples and of points
  /// outside) when that is larger. 0 for an empty map.
  double max_height() const { return max_height_; }

  std::size_t known_samples = 0;  ///< samples that are not NaN

 private:
  // Lower-left lattice index and fractions of (x, y) (lattice of sample points).
  void locate(double x, double y, int& i, int& j, double& u, double& v) const {
    const double gx = (x - origin_.x()) * inv_h_ - 0.5, gy = (y - origin_.y()) * inv_h_ - 0.5;
    const double fx = std::floor(gx), fy = std::floor(gy);
    // Far outside: clamp the index (every sample used is missing, the value is 0 anyway).
    const double lim = 1e9;
    i = int(std::max(-lim, std::min(lim, fx)));
    j = int(std::max(-lim, std::min(lim, fy)));
    u = gx - fx;
    v = gy - fy;
  }
  // The samples (i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1), unknown or outside ones 0: from
  // the padded copy, one bounds test for all four.
  void corners(int i, int j, double& a, double& b, double& c, double& d) const {
    a = b = c = d = 0.0;
    if (i < -1 || j < -1 || i >= nx_ || j >= ny_) return;
    const std::size_t w = std::size_t(nx_) + 2;
    const float* p = &padded_[std::size_t(i + 1) + w * std::size_t(j + 1)];
    a = p[0];
    b = p[1];
    c = p[w];
    d = p[w + 1];
  }

  Vec2d origin_ = Vec2d::Zero();
  double h_ = 1.0, inv_h_ = 1.0;
  int nx_ = 0, ny_ = 0;
  std::vector<float> samples_;
  double max_height_ = 0.0;
  /// (nx + 2) x (ny + 2): the samples with unknown ones 0 and a border of zeros.
  std::vector<float> padded_;
};

}  // namespace mogras::geometry
