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
  // With the column fill, the occupied fine voxels of a column are those at or below its
  // highest rasterised one: the column's top is all there is to know.
  const auto occ = fine.data();
  const auto cols = static_cast<std::size_t>(na_) * static_cast<std::size_t>(nb_);
  top_.assign(cols, -1);
  for (long c = 0; c < nc; ++c)
    for (std::size_t col = 0; col < cols; ++col)
      if (occ[col + cols * static_cast<std::size_t>(c)]) top_[col] = static_cast<std::int32_t>(c);
  // near_top_: 1 + the highest top of the column and its 8 horizontal neighbours. A point in
  // fine voxel (a, b, c) above it has no occupied fine voxel in the 3 x 3 columns around it at
  // level c - 1 or higher, so it is free on every shifted grid and on the fine one.
  near_top_.assign(cols, 0);
  for (long b = 0; b < nb_; ++b)
    for (long a = 0; a < na_; ++a) {
      std::int32_t t = -1;
      for (long db = -1; db <= 1; ++db)
        for (long da = -1; da <= 1; ++da) {
          const long x = a + da, y = b + db;
          if (x >= 0 && y >= 0 && x < na_ && y < nb_)
            t = std::max(t, top_[static_cast<std::size_t>(x + na_ * y)]);
        }
      near_top_[static_cast<std::size_t>(a + na_ * b)] = t + 1;
    }
  // safe_top_: 1 + the highest near_top_ of the column and its 8 neighbours. Indices off by
  // at most one per axis (the product with 1 / hf near a voxel face) above it still mean free.
  safe_top_.assign(cols, 0);
  for (long b = 0; b < nb_; ++b)
    for (long a = 0; a < na_; ++a) {
      std::int32_t t = 0;
      for (long db = -1; db <= 1; ++db)
        for (long da = -1; da <= 1; ++da) {
          const long x = a + da, y = b + db;
          if (x >= 0 && y >= 0 && x < na_ && y < nb_)
            t = std::max(t, near_top_[static_cast<std::size_t>(x + na_ * y)]);
        }
      safe_top_[static_cast<std::size_t>(a + na_ * b)] = t + 1;
    }
  // quad_top_: the highest top of the 2 x 2 columns from (a, b) (those that exist), so a shifted
  // voxel's 4 fine columns take one look-up.
  quad_top_.assign(cols, -1);
  for (long b = 0; b < nb_; ++b)
    for (long a = 0; a < na_; ++a) {
      std::int32_t t = -1;
      for (long y = b; y <= std::min(b + 1, nb_ - 1); ++y)
        for (long x = a; x <= std::min(a + 1, na_ - 1); ++x)
          t = std::max(t, top_[static_cast<std::size_t>(x + na_ * y)]);
      quad_top_[static_cast<std::size_t>(a + na_ * b)] = t;
    }
  // tile_top_: the highest safe_top_ of each tile of kTile x kTile columns. A vertex whose
  // (possibly off by one) indices put it above its tile's value is above its column's safe_top_.
  nta_ = (na_ + kTile - 1) / kTile;
  const long ntb = (nb_ + kTile - 1) / kTile;
  tile_top_.assign(static_cast<std::size_t>(nta_ * ntb), 0);
  for (long b = 0; b < nb_; ++b)
    for (long a = 0; a < na_; ++a) {
      std::int32_t& t =
          tile_top_[static_cast<std::size_t>((a >> kTileShift) + nta_ * (b >> kTileShift))];
      t = std::max(t, safe_top_[static_cast<std::size_t>(a + na_ * b)]);
    }
  caster_ = std::make_unique<geometry::RayCaster>(obstacles, "scene penetration obstacles");
}

ScenePenetration ScenePenetrationField::measure(std::span<const Vec3f> vertices,
                                                std::span<const std::uint32_t> order,
                                                std::size_t chunk) const {
  ScenePenetration r;
  r.vertices = vertices.size();
  const double hf = 0.5 * lattice_.voxel_size, inv = 1.0 / hf;
  Vec3d box_hi;
  for (int k = 0; k < 3; ++k)
    box_hi[k] =
        lattice_.origin[k] + lattice_.dims[static_cast<std::size_t>(k)] * lattice_.voxel_size;
  const double top = box_hi.z();
  const double ox = fine_origin_.x(), oy = fine_origin_.y(), oz = fine_origin_.z();
  const auto column = [&](long a, long b) {
    return static_cast<std::size_t>(a - a0_) +
           static_cast<std::size_t>(na_) * static_cast<std::size_t>(b - b0_);
  };
  double depth_sum = 0.0;
  // Members in locals: the loop calls Embree, after which they would be loaded again.
  const double lox = lattice_.origin.x(), loy = lattice_.origin.y(), loz = lattice_.origin.z();
  const double hix = box_hi.x(), hiy = box_hi.y(), hiz = box_hi.z();
  const long a0 = a0_, b0 = b0_, na = na_, nb = nb_, nta = nta_;
  const std::int32_t* safe = safe_top_.data();
  const std::int32_t* tile = tile_top_.data();
  const std::int32_t* quad = quad_top_.data();
  // Runs of nearby vertices decided free by their box: each of their vertices is outside L or
  // has indices between those of the box's corners (the index maps are monotone), all inner,
  // and a level above every tile the box covers, so the per-vertex test below would pass it
  // over too. The others are then visited in their own order (the depth sum keeps its order).
  thread_local std::vector<std::uint8_t> skip;
  const bool runs = !order.empty() && chunk > 0;
  if (runs) {
    MOGRAS_CHECK(order.size() == vertices.size(), "scene penetration: an order of "
                                                      << order.size() << " for " << vertices.size()
                                                      << " vertices");
    skip.assign(vertices.size(), 0);
    for (std::size_t s = 0; s < order.size(); s += chunk) {
      const std::size_t e = std::min(order.size(), s + chunk);
      Vec3f lo = Vec3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
      for (std::size_t k = s; k < e; ++k) {
        MOGRAS_CHECK(order[k] < vertices.size(), "scene penetration: order index out of range");
        const Vec3f& v = vertices[order[k]];
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      const Vec3d l = lo.cast<double>(), u = hi.cast<double>();
      if (!(l.x() >= lox && u.x() < hix && l.y() >= loy && u.y() < hiy && l.z() >= loz))
        continue;  // (NaN boxes fail here too)
      const long al = static_cast<long>((l.x() - ox) * inv) - a0,
                 ah = static_cast<long>((u.x() - ox) * inv) - a0;
      const long bl = static_cast<long>((l.y() - oy) * inv) - b0,
                 bh = static_cast<long>((u.y() - oy) * inv) - b0;
      const long cl = static_cast<long>((l.z() - oz) * inv);
      if (!(al >= 2 && ah < na - 2 && bl >= 2 && bh < nb - 2)) continue;
      bool free = true;
      for (long tb = bl >> kTileShift; free && tb <= (bh >> kTileShift); ++tb)
        for (long ta = al >> kTileShift; free && ta <= (ah >> kTileShift); ++ta)
          free = cl > tile[ta + nta * tb];
      if (!free) continue;
      for (std::size_t k = s; k < e; ++k) skip[order[k]] = 1;
    }
  }
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (runs && skip[i]) continue;
    const Vec3f& pf = vertices[i];
    const Vec3d p = pf.cast<double>();
    if (!(p.x() >= lox && p.x() < hix && p.y() >= loy && p.y() < hiy && p.z() >= loz &&
          p.z() < hiz))
      continue;
    {
      // Most vertices: the indices by the product, off by at most one, are enough to know the
      // vertex free (above its tile's or its column's safe_top_).
      const long a = static_cast<long>((p.x() - ox) * inv) - a0;
      const long b = static_cast<long>((p.y() - oy) * inv) - b0;
      const long c = static_cast<long>((p.z() - oz) * inv);
      // (Two columns in from the edge: the exact ones then pass the region check below.)
      const bool inner = a >= 2 && a < na - 2 && b >= 2 && b < nb - 2;
      if (inner && (c > tile[(a >> kTileShift) + nta * (b >> kTileShift)] || c > safe[a + na * b]))
        continue;
    }
    // The fine indices floor((p - fine origin) / hf) as the reference computes them: p lies
    // above the fine origin (inside L), so truncation is the floor; the product with the
    // inverse agrees with the quotient except within 1e-7 of a voxel face, where the
    // quotient decides (one well-predicted branch for the three axes).
    const double dx = p.x() - ox, dy = p.y() - oy, dz = p.z() - oz;
    const double ux = dx * inv, uy = dy * inv, uz = dz * inv;
    long a = static_cast<long>(ux), b = static_cast<long>(uy), c = static_cast<long>(uz);
    const double fx = ux - double(a), fy = uy - double(b), fz = uz - double(c);
    const bool on_face =
        std::min(std::min(fx, fy), fz) < 1e-7 || std::max(std::max(fx, fy), fz) > 1.0 - 1e-7;
    if (on_face) {
      a = static_cast<long>(dx / hf);
      b = static_cast<long>(dy / hf);
      c = static_cast<long>(dz / hf);
    }
    // The neighbours the shifted voxels reach must be stored (checked once per vertex; in z,
    // p inside L keeps c - 1 and c + 1 inside the fine lattice).
    if (a - 1 < a0_ || a + 1 >= a0_ + na_ || b - 1 < b0_ || b + 1 >= b0_ + nb_)
      throw Error("scene penetration: vertex (" + std::to_string(p.x()) + ", " +
                  std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                  ") lies outside the region the field was built for");
    const std::size_t col = column(a, b);
    // Free in every figure (on a face, the shifted grids' own rounding may put p one fine
    // voxel lower: safe_top_ allows for it).
    if (c > (on_face ? safe[column(a, b)] : near_top_[col])) continue;
    // First fine voxel of the shifted voxel holding p, per axis and shift s: the shifted
    // origin lies at fine index 1 - s, so it is i rounded down to the parity of 1 - s. The
    // shifted voxel is occupied iff one of its 4 fine columns (quad_top_) reaches its bottom
    // level.
    if (!on_face) {
      const long xs[2] = {a - ((a & 1) == 0), a - (a & 1)};
      const long ys[2] = {b - ((b & 1) == 0), b - (b & 1)};
      const long zs[2] = {c - ((c & 1) == 0), c - (c & 1)};
      for (int ky = 0; ky < 2; ++ky)
        for (int kx = 0; kx < 2; ++kx) {
          const std::int32_t reach = quad[column(xs[kx], ys[ky])];
          for (int kz = 0; kz < 2; ++kz)
            if (zs[kz] <= reach) ++r.offset_inside[static_cast<std::size_t>(kx + 2 * ky + 4 * kz)];
        }
    } else {
      for (int k = 0; k < kGridOffsets; ++k) {
        // On a face the voxel is the one the shifted grid's own lookup finds (as the
        // reference: floor((p - its origin) / h)), whose first fine voxel is 2 i + 1 - s.
        const auto o = grid_offset(k);
        const Vec3d go = lattice_.origin - lattice_.voxel_size * Vec3d(o[0], o[1], o[2]);
        const Vec3d u = (p - go) / lattice_.voxel_size;
        const long x = 2 * static_cast<long>(std::floor(u.x())) + 1 - (k & 1);
        const long y = 2 * static_cast<long>(std::floor(u.y())) + 1 - ((k >> 1) & 1);
        const long z = 2 * static_cast<long>(std::floor(u.z())) + 1 - ((k >> 2) & 1);
        if (x < a0_ || x + 1 >= a0_ + na_ || y < b0_ || y + 1 >= b0_ + nb_)
          throw Error("scene penetration: vertex (" + std::to_string(p.x()) + ", " +
                      std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                      ") lies outside the region the field was built for");
        if (z <= quad[column(x, y)]) ++r.offset_inside[static_cast<std::size_t>(k)];
      }
    }
    if (c > top_[col]) continue;  // its fine voxel is free
    ++r.fine_inside;
    geometry::Ray ray;
    ray.origin = p;
    ray.direction = Vec3d::UnitZ();
    ray.tnear = 0.0;
    ray.tfar = top - p.z();
    const geometry::RayHit hit = caster_->intersect(ray);
    if (!hit.hit) continue;
    ++r.exact_inside;
    // The face hit lies hit.t above p, so the search for the nearest face stops there.
    geometry::ClosestPoint near = caster_->closest_point(p, hit.t + 1e-6);
    if (!std::isfinite(near.distance)) near = caster_->closest_point(p);
    const double depth = near.distance;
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
