#include "mogras/geometry/rasterize.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "mogras/core/error.hpp"

namespace mogras::geometry {

namespace {

// Is the interval [min(p0,p1,p2), max(p0,p1,p2)] disjoint from [-r, r]? (closed intervals)
inline bool separated(double p0, double p1, double p2, double r) {
  const double lo = std::min({p0, p1, p2}), hi = std::max({p0, p1, p2});
  return lo > r || hi < -r;
}

// Separating axis a = e x u_axis for the 9 edge/box-axis pairs: project the three vertices.
inline bool separated_on(const Vec3d& axis, const Vec3d& v0, const Vec3d& v1, const Vec3d& v2,
                         const Vec3d& h) {
  const double r =
      h.x() * std::abs(axis.x()) + h.y() * std::abs(axis.y()) + h.z() * std::abs(axis.z());
  return separated(axis.dot(v0), axis.dot(v1), axis.dot(v2), r);
}

}  // namespace

bool triangle_box_overlap(const Vec3d& center, const Vec3d& half, const Vec3d& a, const Vec3d& b,
                          const Vec3d& c) {
  // Box-centred coordinates.
  const Vec3d v0 = a - center, v1 = b - center, v2 = c - center;
  // 1. Box face normals: the triangle's bounding box against the box.
  for (int k = 0; k < 3; ++k)
    if (separated(v0[k], v1[k], v2[k], half[k])) return false;
  const Vec3d e0 = v1 - v0, e1 = v2 - v1, e2 = v0 - v2;
  // 2. The nine cross products e_i x u_k, u_k the box axes. e x x = (0, e.z, -e.y),
  //    e x y = (-e.z, 0, e.x), e x z = (e.y, -e.x, 0). A zero axis never separates.
  for (const Vec3d* e : {&e0, &e1, &e2}) {
    if (separated_on(Vec3d(0, e->z(), -e->y()), v0, v1, v2, half)) return false;
    if (separated_on(Vec3d(-e->z(), 0, e->x()), v0, v1, v2, half)) return false;
    if (separated_on(Vec3d(e->y(), -e->x(), 0), v0, v1, v2, half)) return false;
  }
  // 3. The triangle normal. All three vertices are projected (not just one): for a sliver the
  //    rounded cross product points in a poorly determined direction, and projecting the
  //    whole triangle keeps the test a valid separating-axis test for whatever axis it got.
  //    Zero for degenerate triangles: never separates.
  const Vec3d n = e0.cross(e1);
  const double r =
      half.x() * std::abs(n.x()) + half.y() * std::abs(n.y()) + half.z() * std::abs(n.z());
  return !separated(n.dot(v0), n.dot(v1), n.dot(v2), r);
}

namespace {

// Voxel index range [lo, hi] of the closed voxels [i, i+1] meeting [a, b] (voxel units),
// clamped to [0, n-1]; lo > hi when empty.
inline void index_range(double a, double b, int n, int& lo, int& hi) {
  const double l = std::max(std::ceil(a) - 1.0, 0.0);
  const double h = std::min(std::floor(b), double(n - 1));
  if (!(l <= h)) {
    lo = 1;
    hi = 0;
    return;
  }
  lo = static_cast<int>(l);
  hi = static_cast<int>(h);
}

// Clips the convex polygon `in` (n vertices) to the half-space s * (p[axis] - bound) <= 0
// (points on the plane kept). Returns the output vertex count.
inline int clip(const Vec3d* in, int n, Vec3d* out, int axis, double bound, double s) {
  int m = 0;
  for (int q = 0; q < n; ++q) {
    const Vec3d& p0 = in[q];
    const Vec3d& p1 = in[(q + 1) % n];
    const double d0 = s * (p0[axis] - bound), d1 = s * (p1[axis] - bound);
    if (d0 <= 0) out[m++] = p0;
    if ((d0 < 0 && d1 > 0) || (d0 > 0 && d1 < 0)) out[m++] = p0 + (p1 - p0) * (d0 / (d0 - d1));
  }
  return m;
}

void validate_faces(std::span<const Vec3f> vertices, std::span<const Face> faces) {
  const std::size_t nv = vertices.size();
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (auto v : faces[f]) {
      MOGRAS_CHECK(v < nv, "rasterize: face " << f << " has vertex index " << v
                                              << " out of range [0, " << nv << ")");
      MOGRAS_CHECK(vertices[v].allFinite(),
                   "rasterize: vertex " << v << " of face " << f << " is not finite");
    }
}

}  // namespace

std::size_t rasterize_triangles(std::span<const Vec3f> vertices, std::span<const Face> faces,
                                VoxelGrid& grid) {
  validate_faces(vertices, faces);
  if (grid.empty() || faces.empty()) return 0;
  const int nx = grid.nx(), ny = grid.ny(), nz = grid.nz();
  std::uint8_t* data = grid.data().data();
  const Vec3d half(0.5, 0.5, 0.5);
  // Margin (voxel units) for the column clipping that only proposes candidate k ranges: far
  // above the rounding error of the clip, so no touching voxel is missed; SAT decides.
  constexpr double eps = 1e-6;
  const std::ptrdiff_t nf = static_cast<std::ptrdiff_t>(faces.size());
  std::size_t candidates = 0;

#pragma omp parallel for schedule(dynamic, 256) reduction(+ : candidates)
  for (std::ptrdiff_t f = 0; f < nf; ++f) {
    const Face& face = faces[static_cast<std::size_t>(f)];
    const Vec3d t0 = grid.to_voxel_coords(vertices[face[0]].cast<double>());
    const Vec3d t1 = grid.to_voxel_coords(vertices[face[1]].cast<double>());
    const Vec3d t2 = grid.to_voxel_coords(vertices[face[2]].cast<double>());
    const Vec3d lo = t0.cwiseMin(t1).cwiseMin(t2), hi = t0.cwiseMax(t1).cwiseMax(t2);
    int i0, i1, j0, j1, k0, k1;
    index_range(lo.x(), hi.x(), nx, i0, i1);
    index_range(lo.y(), hi.y(), ny, j0, j1);
    index_range(lo.z(), hi.z(), nz, k0, k1);
    if (i0 > i1 || j0 > j1 || k0 > k1) continue;
    const bool clip_columns = k1 - k0 >= 2;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        int ka = k0, kb = k1;
        if (clip_columns) {
          Vec3d poly_a[8] = {t0, t1, t2}, poly_b[8];
          int n = 3;
          n = clip(poly_a, n, poly_b, 0, i - eps, -1.0);
          n = clip(poly_b, n, poly_a, 0, i + 1 + eps, 1.0);
          n = clip(poly_a, n, poly_b, 1, j - eps, -1.0);
          n = clip(poly_b, n, poly_a, 1, j + 1 + eps, 1.0);
          if (n == 0) continue;
          double zlo = poly_a[0].z(), zhi = poly_a[0].z();
          for (int q = 1; q < n; ++q) {
            zlo = std::min(zlo, poly_a[q].z());
            zhi = std::max(zhi, poly_a[q].z());
          }
          int ca, cb;
          index_range(zlo - eps, zhi + eps, nz, ca, cb);
          ka = std::max(ka, ca);
          kb = std::min(kb, cb);
        }
        for (int k = ka; k <= kb; ++k) {
          ++candidates;
          std::atomic_ref<std::uint8_t> cell(data[grid.index(i, j, k)]);
          if (cell.load(std::memory_order_relaxed)) continue;  // already set by some face
          if (triangle_box_overlap(Vec3d(i + 0.5, j + 0.5, k + 0.5), half, t0, t1, t2))
            cell.store(1, std::memory_order_relaxed);
        }
      }
  }
  return candidates;
}

void rasterize_triangles_ref(std::span<const Vec3f> vertices, std::span<const Face> faces,
                             VoxelGrid& grid) {
  validate_faces(vertices, faces);
  const Vec3d half(0.5, 0.5, 0.5);
  for (const Face& face : faces) {
    const Vec3d t0 = grid.to_voxel_coords(vertices[face[0]].cast<double>());
    const Vec3d t1 = grid.to_voxel_coords(vertices[face[1]].cast<double>());
    const Vec3d t2 = grid.to_voxel_coords(vertices[face[2]].cast<double>());
    for (int k = 0; k < grid.nz(); ++k)
      for (int j = 0; j < grid.ny(); ++j)
        for (int i = 0; i < grid.nx(); ++i)
          if (triangle_box_overlap(Vec3d(i + 0.5, j + 0.5, k + 0.5), half, t0, t1, t2))
            grid.set(i, j, k, true);
  }
}

}  // namespace mogras::geometry
