#pragma once
// Signed distance field sampled at voxel centres, with trilinear interpolation and the exact
// gradient of the interpolant; built from an occupancy grid by the exact EDT
// (distance_transform.hpp). The value and sampling conventions are stated at DistanceField.
// See docs/scenes.md, "Collision fields".
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "mogras/core/types.hpp"
#include "mogras/geometry/large_buffer.hpp"
#include "mogras/geometry/voxel_grid.hpp"

namespace mogras::geometry {

/// Values (metres), from an occupancy grid with voxel size h, by the exact EDT between voxel
/// centres (distance_transform.hpp), with a half-voxel shift:
///   free voxel:     +h * (d_occ  - 1/2), d_occ  = distance (voxels) to the nearest occupied centre
///   occupied voxel: -h * (d_free - 1/2), d_free = distance (voxels) to the nearest free centre
/// so a free and an occupied voxel that share a face get +h/2 and -h/2, and the interpolated
/// zero level set passes through their shared face: it approximates the boundary of the union
/// of occupied voxel boxes (error below one voxel). Space outside the grid is not a site. With
/// no occupied voxel every value is +h * |dims| (farther than anything in the grid); with no
/// free voxel every value is -h * |dims|.
///
/// Sampling: p maps to continuous centre coordinates u = (p - origin) / h - 1/2 (voxel
/// (i, j, k)'s centre at u = (i, j, k)) and the value is the trilinear interpolant of the 8
/// surrounding centres. Outside the box spanned by the centres, p is clamped to it, c = clamp(p),
/// and value(p) = value(c) + |p - c| (the field keeps growing like a distance away from the
/// grid); its gradient there is the interpolant's gradient along the unclamped axes plus
/// (p - c) / |p - c|. The gradient is that of the interpolant (piecewise, discontinuous across
/// cell faces, where the right-hand cell is used).
class DistanceField {
 public:
  DistanceField() = default;
  /// Values per voxel centre, x fastest; values.size() must equal the voxel count.
  DistanceField(const Vec3d& origin, double voxel_size, const std::array<int, 3>& dims,
                LargeVector<float> values);
  DistanceField(const Vec3d& origin, double voxel_size, const std::array<int, 3>& dims,
                const std::vector<float>& values)
      : DistanceField(origin, voxel_size, dims, LargeVector<float>(values.begin(), values.end())) {}

  bool empty() const { return values_.empty(); }
  const Vec3d& origin() const { return origin_; }
  double voxel_size() const { return h_; }
  const std::array<int, 3>& dims() const { return dims_; }
  std::span<const float> values() const { return values_; }
  /// Value at voxel (i, j, k)'s centre; must be inside the grid.
  float at(int i, int j, int k) const {
    return values_[std::size_t(i) +
                   std::size_t(dims_[0]) * (std::size_t(j) + std::size_t(dims_[1]) * k)];
  }

  /// Interpolated value at p (metres). The field must not be empty.
  double value(const Vec3d& p) const;
  /// Value and gradient (dimensionless, d value / d p) at p.
  double value_and_gradient(const Vec3d& p, Vec3d& gradient) const;
  /// Batch in float: values[n] = value(points[n]); gradients[n] = its gradient when
  /// `gradients` is not empty. Sizes must match points.size(). OpenMP-free (call it from
  /// inside parallel code).
  void sample(std::span<const Vec3f> points, std::span<float> values,
              std::span<Vec3f> gradients = {}) const;

 private:
  template <typename T>
  T eval(const Eigen::Matrix<T, 3, 1>& p, Eigen::Matrix<T, 3, 1>* grad) const;

  Vec3d origin_ = Vec3d::Zero();
  double h_ = 0.02;
  std::array<int, 3> dims_{0, 0, 0};
  LargeVector<float> values_;
};

/// The signed distance field of an occupancy grid (convention at DistanceField). OpenMP inside.
DistanceField signed_distance_field(const VoxelGrid& occupancy);

/// Reference: the same field from squared_distance_transform_ref (small grids, tests).
DistanceField signed_distance_field_ref(const VoxelGrid& occupancy);

}  // namespace mogras::geometry
