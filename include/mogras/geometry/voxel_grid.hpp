#pragma once
// Occupancy voxel grid: a regular axis-aligned lattice of cubic voxels with one byte per voxel
// (0 = free, 1 = occupied), x fastest. Voxel (i, j, k) is the closed box
// origin + h * ([i, i+1] x [j, j+1] x [k, k+1]); a point p lies in the voxel
// floor((p - origin) / h) (computed in float with the precomputed 1 / h, as the hot path does).
// Points outside the grid read as free unless set_outside_occupied(true).
// See docs/scenes.md, "Collision fields", and docs/performance.md.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "mogras/core/types.hpp"
#include "mogras/geometry/large_buffer.hpp"

namespace mogras::geometry {

/// One byte per voxel rather than one bit: on a 2 cm grid of an 8 x 8 x 3 m room a bit-packed
/// grid is about 1.8x faster for lookups spread over the whole room (fewer cache misses) but
/// no faster for body-sized clusters of points (the pipeline's case), and bytes keep
/// rasterisation, column fill and the distance transform simple (tests/bench/bench_voxel.cpp,
/// BM_Lookup vs BM_LookupBitsAlternative).
class VoxelGrid {
 public:
  /// An empty grid (0 x 0 x 0).
  VoxelGrid() = default;
  /// All voxels free. Throws mogras::Error unless h > 0, finite origin and every dim >= 1.
  VoxelGrid(const Vec3d& origin, double voxel_size, const std::array<int, 3>& dims);
  /// The smallest grid with voxel size h whose min corner is box.lo and that covers box
  /// (dims = max(1, ceil(size / h))).
  static VoxelGrid covering(const Box3d& box, double voxel_size);

  const Vec3d& origin() const { return origin_; }
  double voxel_size() const { return h_; }
  const std::array<int, 3>& dims() const { return dims_; }
  int nx() const { return dims_[0]; }
  int ny() const { return dims_[1]; }
  int nz() const { return dims_[2]; }
  std::size_t num_voxels() const { return data_.size(); }
  bool empty() const { return data_.empty(); }
  /// The box covered by the grid.
  Box3d bounds() const;

  /// Linear index, x fastest: i + nx * (j + ny * k).
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(dims_[0]) *
               (static_cast<std::size_t>(j) +
                static_cast<std::size_t>(dims_[1]) * static_cast<std::size_t>(k));
  }
  bool in_grid(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < dims_[0] && j < dims_[1] && k < dims_[2];
  }
  /// Voxel containing p (may lie outside the grid), with the same float arithmetic as the
  /// lookups.
  Vec3i voxel_of(const Vec3f& p) const;
  /// Continuous voxel coordinates (p - origin) / h, in double (voxel (i,j,k) spans [i, i+1]...).
  Vec3d to_voxel_coords(const Vec3d& p) const { return (p - origin_) / h_; }
  Vec3d voxel_center(int i, int j, int k) const {
    return origin_ + h_ * Vec3d(i + 0.5, j + 0.5, k + 0.5);
  }

  /// Voxel state; (i, j, k) must be inside the grid (debug-checked).
  bool occupied(int i, int j, int k) const;
  void set(int i, int j, int k, bool occ);
  /// State of the voxel containing p; outside the grid: outside_occupied().
  bool occupied(const Vec3f& p) const;
  bool outside_occupied() const { return outside_occupied_; }
  void set_outside_occupied(bool occ) { outside_occupied_ = occ; }

  /// Number of points in occupied voxels (the hot path: branch-free apart from the loop).
  std::size_t count_occupied(std::span<const Vec3f> points) const;
  /// out[n] = 1 if points[n] is in an occupied voxel, else 0; out.size() == points.size().
  /// Returns the number of occupied points.
  std::size_t mark_occupied(std::span<const Vec3f> points, std::span<std::uint8_t> out) const;

  /// Number of occupied voxels in the grid.
  std::size_t count_occupied_voxels() const;
  void clear();

  /// Raw occupancy, one byte per voxel (0 or 1), x fastest.
  std::span<const std::uint8_t> data() const { return data_; }
  std::span<std::uint8_t> data() { return data_; }

 private:
  Vec3d origin_ = Vec3d::Zero();
  double h_ = 0.02;
  std::array<int, 3> dims_{0, 0, 0};
  LargeVector<std::uint8_t> data_;
  bool outside_occupied_ = false;
  // float copies for the lookups
  Vec3f origin_f_ = Vec3f::Zero();
  float inv_h_f_ = 50.0f;
};

/// Reference lookup: the scalar occupied(p) over every point.
std::size_t count_occupied_ref(const VoxelGrid& grid, std::span<const Vec3f> points);

/// Column fill: every voxel below an occupied voxel (same i, j, smaller k) becomes occupied.
/// OpenMP over rows; the result does not depend on the thread count.
void fill_columns_below(VoxelGrid& grid);

}  // namespace mogras::geometry
