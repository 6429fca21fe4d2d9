#include "mogras/geometry/distance_field.hpp"

#include <algorithm>
#include <cmath>

#include "mogras/core/error.hpp"
#include "mogras/geometry/distance_transform.hpp"

namespace mogras::geometry {

DistanceField::DistanceField(const Vec3d& origin, double voxel_size, const std::array<int, 3>& dims,
                             LargeVector<float> values)
    : origin_(origin), h_(voxel_size), dims_(dims), values_(std::move(values)) {
  MOGRAS_CHECK(std::isfinite(voxel_size) && voxel_size > 0,
               "voxel size must be positive and finite, got " << voxel_size);
  MOGRAS_CHECK(origin.allFinite(), "distance field origin is not finite");
  MOGRAS_CHECK(dims[0] >= 1 && dims[1] >= 1 && dims[2] >= 1, "distance field dims must be >= 1");
  MOGRAS_CHECK(values_.size() == std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]),
               "distance field: " << values_.size() << " values for " << dims[0] << " x " << dims[1]
                                  << " x " << dims[2] << " voxels");
}

template <typename T>
T DistanceField::eval(const Eigen::Matrix<T, 3, 1>& p, Eigen::Matrix<T, 3, 1>* grad) const {
  MOGRAS_ASSERT(!empty());
  const T h = T(h_), inv_h = T(1.0 / h_);
  int i0[3], i1[3];
  T t[3], excess[3];
  bool clamped[3];
  for (int a = 0; a < 3; ++a) {
    const int n = dims_[a];
    const T u = (p[a] - T(origin_[a])) * inv_h - T(0.5);
    MOGRAS_CHECK(std::isfinite(u), "DistanceField: sample point is not finite");
    const T uc = std::clamp(u, T(0), T(n - 1));
    clamped[a] = u != uc;
    excess[a] = (u - uc) * h;
    if (n == 1) {
      i0[a] = i1[a] = 0;
      t[a] = T(0);
    } else {
      i0[a] = std::min(static_cast<int>(uc), n - 2);  // uc >= 0: truncation is floor
      i1[a] = i0[a] + 1;
      t[a] = uc - T(i0[a]);
    }
  }
  const auto c = [&](int x, int y, int z) { return T(at(x, y, z)); };
  const T c000 = c(i0[0], i0[1], i0[2]), c100 = c(i1[0], i0[1], i0[2]);
  const T c010 = c(i0[0], i1[1], i0[2]), c110 = c(i1[0], i1[1], i0[2]);
  const T c001 = c(i0[0], i0[1], i1[2]), c101 = c(i1[0], i0[1], i1[2]);
  const T c011 = c(i0[0], i1[1], i1[2]), c111 = c(i1[0], i1[1], i1[2]);
  const T tx = t[0], ty = t[1], tz = t[2];
  // Along x, then y, then z.
  const T c00 = c000 + tx * (c100 - c000), c10 = c010 + tx * (c110 - c010);
  const T c01 = c001 + tx * (c101 - c001), c11 = c011 + tx * (c111 - c011);
  const T c0 = c00 + ty * (c10 - c00), c1 = c01 + ty * (c11 - c01);
  const T f = c0 + tz * (c1 - c0);
  const T ex2 = excess[0] * excess[0] + excess[1] * excess[1] + excess[2] * excess[2];
  const T dist_out = ex2 > T(0) ? std::sqrt(ex2) : T(0);
  if (grad) {
    // Partial derivatives of the interpolant in u, scaled to metres.
    const T dx = (T(1) - ty) * (T(1) - tz) * (c100 - c000) + ty * (T(1) - tz) * (c110 - c010) +
                 (T(1) - ty) * tz * (c101 - c001) + ty * tz * (c111 - c011);
    const T dy = (T(1) - tz) * (c10 - c00) + tz * (c11 - c01);
    const T dz = c1 - c0;
    const T d[3] = {dx, dy, dz};
    for (int a = 0; a < 3; ++a) {
      if (clamped[a])
        (*grad)[a] = excess[a] / dist_out;
      else
        (*grad)[a] = dims_[a] == 1 ? T(0) : d[a] * inv_h;
    }
  }
  return f + dist_out;
}

double DistanceField::value(const Vec3d& p) const {
  return eval<double>(p, nullptr);
}

double DistanceField::value_and_gradient(const Vec3d& p, Vec3d& gradient) const {
  return eval<double>(p, &gradient);
}

void DistanceField::sample(std::span<const Vec3f> points, std::span<float> values,
                           std::span<Vec3f> gradients) const {
  MOGRAS_CHECK(
      values.size() == points.size(),
      "DistanceField::sample: " << values.size() << " values for " << points.size() << " points");
  MOGRAS_CHECK(gradients.empty() || gradients.size() == points.size(),
               "DistanceField::sample: " << gradients.size() << " gradients for " << points.size()
                                         << " points");
  MOGRAS_CHECK(!empty(), "DistanceField::sample on an empty field");
  if (gradients.empty()) {
    for (std::size_t n = 0; n < points.size(); ++n) values[n] = eval<float>(points[n], nullptr);
  } else {
    for (std::size_t n = 0; n < points.size(); ++n)
      values[n] = eval<float>(points[n], &gradients[n]);
  }
}

namespace {

template <typename Transform>
DistanceField build_sdf(const VoxelGrid& occ, Transform edt) {
  MOGRAS_CHECK(!occ.empty(), "signed distance field of an empty voxel grid");
  const auto& dims = occ.dims();
  const std::span<const std::uint8_t> mask = occ.data();
  const double h = occ.voxel_size();
  const double far = h * std::sqrt(double(dims[0]) * dims[0] + double(dims[1]) * dims[1] +
                                   double(dims[2]) * dims[2]);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(mask.size());
  // One distance buffer for both transforms.
  LargeVector<std::uint32_t> d2(mask.size());
  const std::span<std::uint32_t> d2s(d2);
  LargeVector<float> values(mask.size());
  // Occupied voxels are the sites for the free voxels' (positive) distances, then free voxels
  // for the occupied ones' (negative).
  for (const bool occupied_sites : {true, false}) {
    edt(mask, dims, occupied_sites, d2s);
    const double sign = occupied_sites ? 1.0 : -1.0;
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t q = 0; q < n; ++q) {
      if ((mask[q] != 0) == occupied_sites) continue;  // a site of this pass
      const double dist = d2[q] == kNoSite ? far : h * (std::sqrt(double(d2[q])) - 0.5);
      values[q] = static_cast<float>(sign * dist);
    }
  }
  return DistanceField(occ.origin(), h, dims, std::move(values));
}

}  // namespace

DistanceField signed_distance_field(const VoxelGrid& occupancy) {
  return build_sdf(occupancy, [](std::span<const std::uint8_t> m, const std::array<int, 3>& dims,
                                 bool sites, std::span<std::uint32_t> out) {
    squared_distance_transform(m, dims, sites, out);
  });
}

DistanceField signed_distance_field_ref(const VoxelGrid& occupancy) {
  return build_sdf(occupancy, [](std::span<const std::uint8_t> m, const std::array<int, 3>& dims,
                                 bool sites, std::span<std::uint32_t> out) {
    const auto d = squared_distance_transform_ref(m, dims, sites);
    std::copy(d.begin(), d.end(), out.begin());
  });
}

}  // namespace mogras::geometry
