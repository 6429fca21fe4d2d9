#include "mogras/eval/scene_penetration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "mogras/core/error.hpp"
#include "mogras/geometry/rasterize.hpp"
#include "mogras/geometry/voxel_grid.hpp"

namespace mogras::eval {

std::array<double, 3> grid_offset(int k) {
  MOGRAS_CHECK(k >= 0 && k < kGridOffsets, "grid_offset: k out of range");
  return {0.5 * (k & 1), 0.5 * ((k >> 1) & 1), 0.5 * ((k >> 2) & 1)};
}

namespace {

void check_lattice(const Lattice& l) {
  MOGRAS_CHECK(std::isfinite(l.voxel_size) && l.voxel_size > 0,
               "scene penetration: voxel size must be positive");
  MOGRAS_CHECK(l.origin.allFinite(), "scene penetration: lattice origin not finite");
  for (int d : l.dims) MOGRAS_CHECK(d >= 1, "scene penetration: lattice dims must be >= 1");
}

bool in_box(const Lattice& l, const Vec3d& p) {
  for (int k = 0; k < 3; ++k) {
    const double lo = l.origin[k],
                 hi = l.origin[k] + l.dims[static_cast<std::size_t>(k)] * l.voxel_size;
    if (!(p[k] >= lo && p[k] < hi)) return false;
  }
  return true;
}

void finish(ScenePenetration& r, double depth_sum) {
  const double n = r.vertices ? static_cast<double>(r.vertices) : 1.0;
  r.offset_mean = 0.0;
  r.offset_worst = 0.0;
  for (int k = 0; k < kGridOffsets; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    r.offset_fraction[kk] = static_cast<double>(r.offset_inside[kk]) / n;
    r.offset_mean += r.offset_fraction[kk] / kGridOffsets;
    r.offset_worst = std::max(r.offset_worst, r.offset_fraction[kk]);
  }
  r.fine_fraction = static_cast<double>(r.fine_inside) / n;
  r.exact_fraction = static_cast<double>(r.exact_inside) / n;
  r.exact_mean_depth = r.exact_inside ? depth_sum / static_cast<double>(r.exact_inside) : 0.0;
}

}  // namespace

ScenePenetrationField::ScenePenetrationField(const geometry::TriMesh& obstacles,
                                             const Lattice& lattice, const Box3d& region)
    : lattice_(lattice) {
  check_lattice(lattice);
  obstacles.validate("scene penetration obstacles");
  const double hf = 0.5 * lattice.voxel_size;
  fine_origin_ = lattice.origin - Vec3d::Constant(hf);
  for (std::size_t k = 0; k < 3; ++k) fine_dims_[k] = 2L * lattice.dims[k] + 2L;
  a0_ = 0;
  b0_ = 0;
  na_ = fine_dims_[0];
  nb_ = fine_dims_[1];
  if (!region.empty()) {
    auto range = [&](int axis, long& first, long& count) {
      const long lo =
          static_cast<long>(std::floor((region.lo[axis] - fine_origin_[axis]) / hf)) - 2;
      const long hi =
          static_cast<long>(std::floor((region.hi[axis] - fine_origin_[axis]) / hf)) + 2;
      const long n = fine_dims_[static_cast<std::size_t>(axis)];
      first = std::clamp(lo, 0L, n - 1);
      count = std::clamp(hi, 0L, n - 1) - first + 1;
    };
    range(0, a0_, na_);
    range(1, b0_, nb_);
  }
  const long nc = fine_dims_[2];
  const double cells =
      static_cast<double>(na_) * static_cast<double>(nb_) * static_cast<double>(nc);
  MOGRAS_CHECK(cells <= 4.0e9, "scene penetration: the fine grid over the region would have " +
                                   std::to_string(cells) + " voxels");
  geometry::VoxelGrid fine(fine_origin_ + hf * Vec3d(double(a0_), double(b0_), 0.0), hf,
                           {static_cast<int>(na_), static_cast<int>(nb_), static_cast<int>(nc)});
  geometry::rasterize_triangles(obstacles.vertices, obstacles.faces, fine);
  geometry::fill_columns_below(fine);
  const auto occ = fine.data();
  codes_.assign(occ.size(), 0);
  const auto at = [&](long a, long b, long c) {
    return static_cast<std::size_t>(a) +
           static_cast<std::size_t>(na_) *
               (static_cast<std::size_t>(b) +
                static_cast<std::size_t>(nb_) * static_cast<std::size_t>(c));
  };
  for (long c = 0; c < nc; ++c) {
    const long below = std::max(c - 1, 0L);
    for (long b = 0; b < nb_; ++b)
      for (long a = 0; a < na_; ++a) {
        std::uint8_t near = 0;
        for (long db = -1; db <= 1; ++db)
          for (long da = -1; da <= 1; ++da) {
            const long x = a + da, y = b + db;
            if (x >= 0 && y >= 0 && x < na_ && y < nb_) near |= occ[at(x, y, below)];
          }
        codes_[at(a, b, c)] = static_cast<std::uint8_t>(occ[at(a, b, c)] | (near << 1));
      }
  }
  // One bit per block of 2 x 2 x 2 fine voxels: set when any of them is near. Small enough
  // to stay in cache, it answers most vertices without touching the fine codes.
  bx_ = (na_ + 1) / 2;
  by_ = (nb_ + 1) / 2;
  const long bz = (nc + 1) / 2;
  block_near_.assign(static_cast<std::size_t>((bx_ * by_ * bz + 63) / 64), 0);
  for (long c = 0; c < nc; ++c)
    for (long b = 0; b < nb_; ++b)
      for (long a = 0; a < na_; ++a)
        if (codes_[at(a, b, c)] & 2) {
          const auto bit = static_cast<std::size_t>(a / 2 + bx_ * (b / 2 + by_ * (c / 2)));
          block_near_[bit / 64] |= std::uint64_t{1} << (bit % 64);
        }
  caster_ = std::make_unique<geometry::RayCaster>(obstacles, "scene penetration obstacles");
}

std::uint8_t ScenePenetrationField::code(long a, long b, long c) const {
  if (a < a0_ || b < b0_ || a >= a0_ + na_ || b >= b0_ + nb_ || c < 0 || c >= fine_dims_[2])
    throw Error("scene penetration: a vertex lies outside the region the field was built for");
  return codes_[static_cast<std::size_t>(a - a0_) +
                static_cast<std::size_t>(na_) *
                    (static_cast<std::size_t>(b - b0_) +
                     static_cast<std::size_t>(nb_) * static_cast<std::size_t>(c))];
}

ScenePenetration ScenePenetrationField::measure(std::span<const Vec3f> vertices) const {
  ScenePenetration r;
  r.vertices = vertices.size();
  const double hf = 0.5 * lattice_.voxel_size;
  const double top = lattice_.origin.z() + lattice_.dims[2] * lattice_.voxel_size;
  double depth_sum = 0.0;
  for (const Vec3f& pf : vertices) {
    const Vec3d p = pf.cast<double>();
    if (!in_box(lattice_, p)) continue;
    const Vec3d u = (p - fine_origin_) / hf;
    const long a = static_cast<long>(std::floor(u.x()));
    const long b = static_cast<long>(std::floor(u.y()));
    const long c = static_cast<long>(std::floor(u.z()));
    // The neighbours the shifted voxels reach must be stored (checked once per vertex).
    if (a - 1 < a0_ || a + 1 >= a0_ + na_ || b - 1 < b0_ || b + 1 >= b0_ + nb_)
      throw Error("scene penetration: vertex (" + std::to_string(p.x()) + ", " +
                  std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                  ") lies outside the region the field was built for");
    {
      const auto bit =
          static_cast<std::size_t>((a - a0_) / 2 + bx_ * ((b - b0_) / 2 + by_ * (c / 2)));
      if (((block_near_[bit / 64] >> (bit % 64)) & 1u) == 0) continue;  // free in every figure
    }
    const std::uint8_t own = code(a, b, c);
    if ((own & 2) == 0) continue;  // free in every figure
    for (int k = 0; k < kGridOffsets; ++k) {
      // First fine voxel of the shifted voxel holding p, per axis: shifted origin at fine
      // index 1 - s.
      long lo[3];
      for (int d = 0; d < 3; ++d) {
        const long s = (k >> d) & 1;
        lo[d] = (1 - s) + 2 * static_cast<long>(std::floor((u[d] - double(1 - s)) / 2.0));
      }
      const bool occupied = ((code(lo[0], lo[1], lo[2]) | code(lo[0] + 1, lo[1], lo[2]) |
                              code(lo[0], lo[1] + 1, lo[2]) | code(lo[0] + 1, lo[1] + 1, lo[2])) &
                             1) != 0;
      if (occupied) ++r.offset_inside[static_cast<std::size_t>(k)];
    }
    if ((own & 1) == 0) continue;
    ++r.fine_inside;
    geometry::Ray ray;
    ray.origin = p;
    ray.direction = Vec3d::UnitZ();
    ray.tnear = 0.0;
    ray.tfar = top - p.z();
    if (!caster_->occluded(ray)) continue;
    ++r.exact_inside;
    const double depth = caster_->closest_point(p).distance;
    depth_sum += depth;
    r.exact_max_depth = std::max(r.exact_max_depth, depth);
  }
  finish(r, depth_sum);
  return r;
}

namespace {

/// Does the vertical segment from p up to z = top meet the closed triangle? (Brute force.)
bool segment_up_meets(const Vec3d& p, double top, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const auto cross = [](double ax, double ay, double bx, double by) { return ax * by - ay * bx; };
  const double area = cross(b.x() - a.x(), b.y() - a.y(), c.x() - a.x(), c.y() - a.y());
  if (std::abs(area) < 1e-18) return false;  // vertical triangle: a set of measure zero
  const double w0 = cross(b.x() - p.x(), b.y() - p.y(), c.x() - p.x(), c.y() - p.y()) / area;
  const double w1 = cross(c.x() - p.x(), c.y() - p.y(), a.x() - p.x(), a.y() - p.y()) / area;
  const double w2 = 1.0 - w0 - w1;
  if (w0 < 0 || w1 < 0 || w2 < 0) return false;
  const double z = w0 * a.z() + w1 * b.z() + w2 * c.z();
  return z >= p.z() && z <= top;
}

}  // namespace

ScenePenetration scene_penetration_ref(const geometry::TriMesh& obstacles, const Lattice& lattice,
                                       std::span<const Vec3f> vertices) {
  check_lattice(lattice);
  const double h = lattice.voxel_size;
  const auto filled = [&](const Vec3d& origin, double size, const std::array<int, 3>& dims) {
    geometry::VoxelGrid g(origin, size, dims);
    geometry::rasterize_triangles_ref(obstacles.vertices, obstacles.faces, g);
    geometry::fill_columns_below(g);
    return g;
  };
  const auto lookup = [](const geometry::VoxelGrid& g, const Vec3d& p) {
    const Vec3d q = (p - g.origin()) / g.voxel_size();
    const int i = static_cast<int>(std::floor(q.x())), j = static_cast<int>(std::floor(q.y())),
              k = static_cast<int>(std::floor(q.z()));
    return g.in_grid(i, j, k) && g.occupied(i, j, k);
  };
  ScenePenetration r;
  r.vertices = vertices.size();
  const std::array<int, 3> dims1{lattice.dims[0] + 1, lattice.dims[1] + 1, lattice.dims[2] + 1};
  for (int k = 0; k < kGridOffsets; ++k) {
    const auto o = grid_offset(k);
    const auto g = filled(lattice.origin - h * Vec3d(o[0], o[1], o[2]), h, dims1);
    for (const Vec3f& pf : vertices) {
      const Vec3d p = pf.cast<double>();
      if (in_box(lattice, p) && lookup(g, p)) ++r.offset_inside[static_cast<std::size_t>(k)];
    }
  }
  const auto fine =
      filled(lattice.origin - Vec3d::Constant(0.5 * h), 0.5 * h,
             {2 * lattice.dims[0] + 2, 2 * lattice.dims[1] + 2, 2 * lattice.dims[2] + 2});
  const double top = lattice.origin.z() + lattice.dims[2] * h;
  double depth_sum = 0.0;
  for (const Vec3f& pf : vertices) {
    const Vec3d p = pf.cast<double>();
    if (!in_box(lattice, p)) continue;
    if (lookup(fine, p)) ++r.fine_inside;
    bool inside = false;
    double depth = std::numeric_limits<double>::infinity();
    for (const Face& f : obstacles.faces) {
      const Vec3d a = obstacles.vertices[f[0]].cast<double>(),
                  b = obstacles.vertices[f[1]].cast<double>(),
                  c = obstacles.vertices[f[2]].cast<double>();
      inside = inside || segment_up_meets(p, top, a, b, c);
      depth = std::min(depth, geometry::closest_point_on_triangle(p, a, b, c).distance);
    }
    if (!inside) continue;
    ++r.exact_inside;
    depth_sum += depth;
    r.exact_max_depth = std::max(r.exact_max_depth, depth);
  }
  finish(r, depth_sum);
  return r;
}

}  // namespace mogras::eval
