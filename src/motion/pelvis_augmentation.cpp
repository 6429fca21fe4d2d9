#include "mogras/motion/pelvis_augmentation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mogras/core/option_check.hpp"

namespace mogras::motion {

void validate(const AugmentationOptions& o) {
  const OptionCheck check("augmentation");
  check.in_closed("samples", static_cast<double>(o.samples), 1, 1e6);
  check.in_left_open("radius", o.radius, 0.0, 5.0, "m");
  check.in_closed("keep", static_cast<double>(o.keep), 1, 1000);
  check.in_closed("height_band", o.height_band, 0.0, 2.0, "m");
  check.in_closed("min_floor_height", o.min_floor_height, 0.0, 5.0, "m");
  check.in_closed("max_floor_height", o.max_floor_height, 0.0, 5.0, "m");
  check.require(o.max_floor_height >= o.min_floor_height, "max_floor_height", o.max_floor_height,
                ">= min_floor_height");
  check.in_left_open("cuboid_x", o.cuboid[0], 0.0, 3.0, "m");
  check.in_left_open("cuboid_y", o.cuboid[1], 0.0, 3.0, "m");
  check.in_closed("floor_clearance", o.floor_clearance, 0.0, 1.0, "m");
  check.in_left_open("head_room", o.head_room, 0.0, 3.0, "m");
}

bool over_footprint(const ReceptacleFootprint& footprint, const Vec2d& p) {
  // Outside the triangles' box: over none of them (the box of an empty footprint is empty).
  const Box3d& b = footprint.bounds;
  if (!footprint.triangles.empty() && !b.empty() &&
      (p.x() < b.lo.x() || p.x() > b.hi.x() || p.y() < b.lo.y() || p.y() > b.hi.y()))
    return false;
  for (const auto& t : footprint.triangles) {
    Vec3d bary;
    const Vec2d q =
        closest_point_triangle_2d(p, t[0].head<2>(), t[1].head<2>(), t[2].head<2>(), bary);
    if (q == p) return true;
  }
  return false;
}

Box3d standing_cuboid(const Vec3d& p, double floor_h, const AugmentationOptions& o) {
  Box3d b;
  b.lo = Vec3d(p.x() - 0.5 * o.cuboid[0], p.y() - 0.5 * o.cuboid[1], floor_h + o.floor_clearance);
  b.hi = Vec3d(p.x() + 0.5 * o.cuboid[0], p.y() + 0.5 * o.cuboid[1], p.z() + o.head_room);
  return b;
}

bool box_occupied(const geometry::VoxelGrid& grid, const Box3d& box) {
  if (box.empty() || (box.hi.array() <= box.lo.array()).any()) return false;
  const Vec3d& o = grid.origin();
  const double h = grid.voxel_size();
  // Voxel range on each axis: o + h i < hi and o + h (i + 1) > lo.
  std::array<long long, 3> lo{}, hi{};
  bool outside = false;
  for (int a = 0; a < 3; ++a) {
    const double l = (box.lo[a] - o[a]) / h, u = (box.hi[a] - o[a]) / h;
    long long i0 = static_cast<long long>(std::floor(l));
    long long i1 = static_cast<long long>(std::ceil(u)) - 1;
    // Guard against rounding in the divisions: the defining inequalities decide.
    while (o[a] + h * static_cast<double>(i0 + 1) <= box.lo[a]) ++i0;
    while (o[a] + h * static_cast<double>(i0) > box.lo[a]) --i0;
    while (o[a] + h * static_cast<double>(i1) >= box.hi[a]) --i1;
    while (o[a] + h * static_cast<double>(i1 + 1) < box.hi[a]) ++i1;
    if (i0 > i1) return false;
    if (i0 < 0 || i1 >= grid.dims()[static_cast<std::size_t>(a)]) outside = true;
    lo[static_cast<std::size_t>(a)] = std::max<long long>(i0, 0);
    hi[static_cast<std::size_t>(a)] =
        std::min<long long>(i1, grid.dims()[static_cast<std::size_t>(a)] - 1);
  }
  if (outside && grid.outside_occupied()) return true;
  if (grid.empty()) return false;
  for (int a = 0; a < 3; ++a)
    if (lo[static_cast<std::size_t>(a)] > hi[static_cast<std::size_t>(a)]) return false;
  const auto data = grid.data();
  for (long long k = lo[2]; k <= hi[2]; ++k)
    for (long long j = lo[1]; j <= hi[1]; ++j) {
      const std::size_t row =
          grid.index(static_cast<int>(lo[0]), static_cast<int>(j), static_cast<int>(k));
      const auto n = static_cast<std::size_t>(hi[0] - lo[0] + 1);
      for (std::size_t i = 0; i < n; ++i)
        if (data[row + i] != 0) return true;
    }
  return false;
}

std::vector<int> farthest_point_order(std::span<const Vec3d> points, const Vec3d& start,
                                      int count) {
  std::vector<int> order;
  const int n = static_cast<int>(points.size());
  if (n == 0 || count <= 0) return order;
  int first = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double d = (points[static_cast<std::size_t>(i)] - start).squaredNorm();
    if (d < best) {
      best = d;
      first = i;
    }
  }
  std::vector<double> dist(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<char> chosen(static_cast<std::size_t>(n), 0);
  int next = first;
  while (next >= 0 && static_cast<int>(order.size()) < count) {
    order.push_back(next);
    chosen[static_cast<std::size_t>(next)] = 1;
    const Vec3d& c = points[static_cast<std::size_t>(next)];
    next = -1;
    double far = -1.0;
    for (int i = 0; i < n; ++i) {
      const auto si = static_cast<std::size_t>(i);
      if (chosen[si]) continue;
      dist[si] = std::min(dist[si], (points[si] - c).squaredNorm());
      if (dist[si] > far) {
        far = dist[si];
        next = i;
      }
    }
  }
  return order;
}

AugmentationResult augment_pelvis_positions(const AugmentationInput& in,
                                            const AugmentationOptions& o, Rng& rng) {
  validate(o);
  AugmentationResult out;
  auto& counts = out.counts;
  const Vec3d& c = in.object_centre;
  const bool coverage =
      o.require_floor && in.floor_coverage != nullptr && !in.floor_coverage->empty();
  std::vector<Vec3d> survivors;
  std::vector<std::int64_t> sample_index;
  const double r2 = o.radius * o.radius;
  for (std::int64_t s = 0; s < o.samples; ++s) {
    Vec3d d;
    do {
      d.x() = rng.uniform(-o.radius, o.radius);
      d.y() = rng.uniform(-o.radius, o.radius);
      d.z() = rng.uniform(-o.radius, o.radius);
    } while (d.squaredNorm() > r2);
    const Vec3d p = c + d;
    ++counts.sampled;
    if (in.footprint != nullptr && over_footprint(*in.footprint, p.head<2>())) continue;
    ++counts.not_above_receptacle;
    const double h = in.floor != nullptr ? in.floor->height(p.x(), p.y()) : 0.0;
    const double above = p.z() - h;
    if (above < o.min_floor_height || above > o.max_floor_height) continue;
    if (coverage && !in.floor_coverage->known(p.x(), p.y())) continue;
    ++counts.near_floor;
    if (std::abs(p.z() - in.pelvis.z()) > o.height_band) continue;
    ++counts.in_band;
    if (in.occupancy != nullptr && box_occupied(*in.occupancy, standing_cuboid(p, h, o))) continue;
    ++counts.collision_free;
    survivors.push_back(p);
    sample_index.push_back(s);
  }
  const auto order = farthest_point_order(survivors, in.pelvis, static_cast<int>(o.keep));
  for (const int i : order) {
    AugmentedPosition a;
    a.position = survivors[static_cast<std::size_t>(i)];
    a.yaw = std::atan2(c.y() - a.position.y(), c.x() - a.position.x());
    a.sample = sample_index[static_cast<std::size_t>(i)];
    out.positions.push_back(a);
  }
  counts.kept = static_cast<std::int64_t>(out.positions.size());
  return out;
}

}  // namespace mogras::motion
