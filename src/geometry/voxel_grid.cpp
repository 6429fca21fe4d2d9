#include "mogras/geometry/voxel_grid.hpp"

#include <algorithm>
#include <cmath>

#include "mogras/core/error.hpp"

namespace mogras::geometry {

VoxelGrid::VoxelGrid(const Vec3d& origin, double voxel_size, const std::array<int, 3>& dims)
    : origin_(origin), h_(voxel_size), dims_(dims) {
  MOGRAS_CHECK(std::isfinite(voxel_size) && voxel_size > 0,
               "voxel size must be positive and finite, got " << voxel_size);
  MOGRAS_CHECK(origin.allFinite(), "voxel grid origin is not finite");
  MOGRAS_CHECK(dims[0] >= 1 && dims[1] >= 1 && dims[2] >= 1, "voxel grid dims must be >= 1, got "
                                                                 << dims[0] << " x " << dims[1]
                                                                 << " x " << dims[2]);
  const double n = double(dims[0]) * double(dims[1]) * double(dims[2]);
  MOGRAS_CHECK(n <= double(std::size_t(1) << 36), "voxel grid of " << dims[0] << " x " << dims[1]
                                                                   << " x " << dims[2]
                                                                   << " voxels is too large");
  data_.assign(static_cast<std::size_t>(n), 0);
  origin_f_ = origin.cast<float>();
  inv_h_f_ = static_cast<float>(1.0 / voxel_size);
}

VoxelGrid VoxelGrid::covering(const Box3d& box, double voxel_size) {
  MOGRAS_CHECK(!box.empty() && box.lo.allFinite() && box.hi.allFinite(),
               "cannot build a voxel grid over an empty or non-finite box");
  MOGRAS_CHECK(std::isfinite(voxel_size) && voxel_size > 0,
               "voxel size must be positive and finite, got " << voxel_size);
  std::array<int, 3> dims{};
  for (int a = 0; a < 3; ++a) {
    const double n = std::ceil((box.hi[a] - box.lo[a]) / voxel_size);
    MOGRAS_CHECK(n < 1e6, "box of size " << box.hi[a] - box.lo[a] << " m on axis " << a
                                         << " needs too many voxels of " << voxel_size << " m");
    dims[a] = std::max(1, static_cast<int>(n));
  }
  return VoxelGrid(box.lo, voxel_size, dims);
}

Box3d VoxelGrid::bounds() const {
  Box3d b;
  if (empty()) return b;
  b.lo = origin_;
  b.hi = origin_ + h_ * Vec3d(dims_[0], dims_[1], dims_[2]);
  return b;
}

Vec3i VoxelGrid::voxel_of(const Vec3f& p) const {
  const Vec3f u = (p - origin_f_) * inv_h_f_;
  return Vec3i(static_cast<int>(std::floor(u.x())), static_cast<int>(std::floor(u.y())),
               static_cast<int>(std::floor(u.z())));
}

bool VoxelGrid::occupied(int i, int j, int k) const {
  MOGRAS_ASSERT(in_grid(i, j, k));
  return data_[index(i, j, k)] != 0;
}

void VoxelGrid::set(int i, int j, int k, bool occ) {
  MOGRAS_ASSERT(in_grid(i, j, k));
  data_[index(i, j, k)] = occ ? 1 : 0;
}

bool VoxelGrid::occupied(const Vec3f& p) const {
  const Vec3f u = (p - origin_f_) * inv_h_f_;
  // Compare in float before converting: also rejects NaN and huge values.
  if (!(u.x() >= 0.f && u.x() < float(dims_[0]) && u.y() >= 0.f && u.y() < float(dims_[1]) &&
        u.z() >= 0.f && u.z() < float(dims_[2])))
    return outside_occupied_;
  return occupied(static_cast<int>(u.x()), static_cast<int>(u.y()), static_cast<int>(u.z()));
}

namespace {

// The batched kernel. Writes the per-point result if Out is not null. Branch-free: the bounds
// test is a mask, out-of-grid points read voxel 0 and take the outside value instead.
template <bool Write>
std::size_t lookup_kernel(const float* __restrict xyz, std::size_t n,
                          const std::uint8_t* __restrict data, std::uint8_t* __restrict out,
                          const float ox, const float oy, const float oz, const float inv_h,
                          const int nx, const int ny, const int nz, const unsigned outside) {
  const float fx = float(nx), fy = float(ny), fz = float(nz);
  const std::size_t sx = static_cast<std::size_t>(nx);
  const std::size_t sxy = sx * static_cast<std::size_t>(ny);
  std::size_t count = 0;
  for (std::size_t p = 0; p < n; ++p) {
    const float u = (xyz[3 * p + 0] - ox) * inv_h;
    const float v = (xyz[3 * p + 1] - oy) * inv_h;
    const float w = (xyz[3 * p + 2] - oz) * inv_h;
    const bool in = (u >= 0.f) & (u < fx) & (v >= 0.f) & (v < fy) & (w >= 0.f) & (w < fz);
    // Out-of-grid values are clamped to 0 before conversion (no overflow in the casts).
    const std::size_t iu = static_cast<std::size_t>(static_cast<int>(in ? u : 0.f));
    const std::size_t iv = static_cast<std::size_t>(static_cast<int>(in ? v : 0.f));
    const std::size_t iw = static_cast<std::size_t>(static_cast<int>(in ? w : 0.f));
    const unsigned occ = in ? unsigned(data[iu + sx * iv + sxy * iw] != 0) : outside;
    if constexpr (Write) out[p] = static_cast<std::uint8_t>(occ);
    count += occ;
  }
  return count;
}

}  // namespace

std::size_t VoxelGrid::count_occupied(std::span<const Vec3f> points) const {
  if (empty()) return outside_occupied_ ? points.size() : 0;
  static_assert(sizeof(Vec3f) == 3 * sizeof(float), "Vec3f must be packed");
  return lookup_kernel<false>(points.empty() ? nullptr : points.data()->data(), points.size(),
                              data_.data(), nullptr, origin_f_.x(), origin_f_.y(), origin_f_.z(),
                              inv_h_f_, dims_[0], dims_[1], dims_[2], outside_occupied_ ? 1 : 0);
}

std::size_t VoxelGrid::mark_occupied(std::span<const Vec3f> points,
                                     std::span<std::uint8_t> out) const {
  MOGRAS_CHECK(out.size() == points.size(),
               "mark_occupied: " << out.size() << " outputs for " << points.size() << " points");
  if (empty()) {
    for (auto& o : out) o = outside_occupied_ ? 1 : 0;
    return outside_occupied_ ? points.size() : 0;
  }
  return lookup_kernel<true>(points.empty() ? nullptr : points.data()->data(), points.size(),
                             data_.data(), out.data(), origin_f_.x(), origin_f_.y(), origin_f_.z(),
                             inv_h_f_, dims_[0], dims_[1], dims_[2], outside_occupied_ ? 1 : 0);
}

std::size_t VoxelGrid::count_occupied_voxels() const {
  std::size_t n = 0;
  const std::uint8_t* d = data_.data();
  const std::ptrdiff_t size = static_cast<std::ptrdiff_t>(data_.size());
#pragma omp parallel for reduction(+ : n) schedule(static)
  for (std::ptrdiff_t i = 0; i < size; ++i) n += d[i] != 0;
  return n;
}

void VoxelGrid::clear() {
  std::fill(data_.begin(), data_.end(), std::uint8_t{0});
}

std::size_t count_occupied_ref(const VoxelGrid& grid, std::span<const Vec3f> points) {
  std::size_t n = 0;
  for (const auto& p : points) n += grid.occupied(p) ? 1 : 0;
  return n;
}

void fill_columns_below(VoxelGrid& grid) {
  if (grid.empty()) return;
  const int nx = grid.nx(), ny = grid.ny(), nz = grid.nz();
  const std::size_t plane = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  std::uint8_t* d = grid.data().data();
  // Sweep down each row (fixed j) over k: voxel (i, j, k) |= voxel (i, j, k + 1). Rows are
  // independent, so the threads never touch the same byte.
#pragma omp parallel for schedule(static)
  for (int j = 0; j < ny; ++j) {
    for (int k = nz - 2; k >= 0; --k) {
      std::uint8_t* row =
          d + static_cast<std::size_t>(k) * plane + static_cast<std::size_t>(j) * nx;
      const std::uint8_t* above = row + plane;
      for (int i = 0; i < nx; ++i) row[i] |= above[i];
    }
  }
}

}  // namespace mogras::geometry
