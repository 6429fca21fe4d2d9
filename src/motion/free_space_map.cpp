#include "mogras/motion/free_space_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/geometry/distance_transform.hpp"
#include "mogras/scene/labels.hpp"

// The rules in full (moved here from mogras/motion/free_space_map.hpp; docs/ has the
// user-facing description).
//
// 2-D free-space map of a scene for walk alignment (docs/alignment.md): where a walking body's
// pelvis may pass. Built once per scene from the collision occupancy grid and the
// floor-labelled faces of the (floor-refined, floor at z = 0) scene.
//
// Rules:
// - Lattice: the x-y lattice of the occupancy grid (same origin x, y, same cell size h, nx x ny
//   cells); cell (i, j) is the square origin + h [i, i+1] x [j, j+1]. Points outside read as
//   not free.
// - Floor faces: faces with at least two of three vertices labelled floor or floor mat (the
//   majority rule of scene/collision.hpp), whose unit normal has |n_z| >= floor_min_normal_z
//   and whose three vertices lie within floor_max_abs_z of z = 0. A cell has floor when the
//   x-y projection of a floor face meets the closed cell square (exact 2-D separating-axis
//   test). Its floor height is the mean over those faces of the face's plane evaluated at the
//   cell centre. Holes are then closed morphologically (floor_close_radius, disc, exact EDT):
//   cells filled this way have floor but no measured height (NaN).
// - Blocked column: a cell is blocked when any occupancy voxel of its column whose z span
//   [z_k, z_k + h] meets [min_height, max_height] (ankle to head height above z = 0) is occupied.
// - free = floor && !blocked. clearance = for free cells h (d - 1/2) with d the distance in
//   cells between the cell centre and the nearest non-free cell centre (exact EDT; cells
//   outside the lattice count as non-free, so clearance also measures the distance to the map
//   border); -1 for cells that are not free.

namespace mogras::motion {

namespace {

// Projection interval of the square [lo, hi] and of the triangle on axis n: disjoint?
bool separated(const Vec2d& n, const Vec2d* tri, const Vec2d& lo, const Vec2d& hi) {
  double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
  for (int k = 0; k < 3; ++k) {
    const double t = n.dot(tri[k]);
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }
  const Vec2d c = 0.5 * (lo + hi), e = 0.5 * (hi - lo);
  const double sc = n.dot(c), r = std::abs(n.x()) * e.x() + std::abs(n.y()) * e.y();
  return tmin > sc + r || tmax < sc - r;
}

}  // namespace

void validate(const FreeSpaceOptions& o) {
  const OptionCheck check("alignment free space");
  check.finite("min_height", o.min_height);
  check.require(o.max_height > o.min_height, "max_height", o.max_height, "> min_height");
  check.non_negative("floor_max_abs_z", o.floor_max_abs_z, "m");
  check.in_closed("floor_min_normal_z", o.floor_min_normal_z, 0.0, 1.0);
  check.non_negative("floor_close_radius", o.floor_close_radius, "m");
}

bool triangle_square_overlap_2d(const Vec2d& a, const Vec2d& b, const Vec2d& c, const Vec2d& lo,
                                const Vec2d& hi) {
  const Vec2d tri[3] = {a, b, c};
  if (separated(Vec2d::UnitX(), tri, lo, hi) || separated(Vec2d::UnitY(), tri, lo, hi))
    return false;
  for (int k = 0; k < 3; ++k) {
    const Vec2d e = tri[(k + 1) % 3] - tri[k];
    const Vec2d n(-e.y(), e.x());
    if (n.squaredNorm() == 0) continue;  // degenerate edge: the other axes decide
    if (separated(n, tri, lo, hi)) return false;
  }
  // A degenerate (collinear) triangle is a segment: its normal and the two square axes
  // are its complete set of separating axes, so the test stays exact.
  return true;
}

FreeSpaceMap build_free_space_map(const scene::Scene& scene, const scene::CollisionFields& fields,
                                  const FreeSpaceOptions& opt) {
  Stopwatch watch;
  validate(opt);
  const geometry::VoxelGrid& grid = fields.occupancy;
  if (grid.empty()) throw InputError(scene.id, "collision fields", "an empty occupancy grid");
  if (scene.labels.size() != scene.mesh.num_vertices())
    throw InputError(scene.id, "labels",
                     std::to_string(scene.mesh.num_vertices()) + " labels (one per vertex), got " +
                         std::to_string(scene.labels.size()));

  FreeSpaceMap m;
  m.h_ = grid.voxel_size();
  m.inv_h_ = 1.0 / m.h_;
  m.origin_ = Vec2d(grid.origin().x(), grid.origin().y());
  m.nx_ = grid.nx();
  m.ny_ = grid.ny();
  const std::size_t nc = static_cast<std::size_t>(m.nx_) * m.ny_;
  m.floor_.assign(nc, 0);
  m.blocked_.assign(nc, 0);
  m.free_.assign(nc, 0);
  m.clearance_.assign(nc, -1.0f);
  m.floor_height_.assign(nc, std::nanf(""));

  // Floor faces -> floor cells and heights (serial: sums in face order).
  std::vector<double> hsum(nc, 0.0);
  std::vector<std::uint32_t> hcount(nc, 0);
  const auto& V = scene.mesh.vertices;
  for (std::size_t f = 0; f < scene.mesh.faces.size(); ++f) {
    const Face& face = scene.mesh.faces[f];
    int nfloor = 0;
    for (std::uint32_t v : face) {
      if (v >= V.size())
        throw InputError(scene.id, "face " + std::to_string(f), "vertex indices in range");
      nfloor += scene::is_floor(scene.labels[v]) ? 1 : 0;
    }
    if (nfloor < 2) continue;
    const Vec3d a = V[face[0]].cast<double>(), b = V[face[1]].cast<double>(),
                c = V[face[2]].cast<double>();
    if (std::abs(a.z()) > opt.floor_max_abs_z || std::abs(b.z()) > opt.floor_max_abs_z ||
        std::abs(c.z()) > opt.floor_max_abs_z)
      continue;
    const Vec3d n = (b - a).cross(c - a);
    const double nn = n.norm();
    if (!(nn > 0) || std::abs(n.z()) < opt.floor_min_normal_z * nn) continue;
    const Vec2d a2 = a.head<2>(), b2 = b.head<2>(), c2 = c.head<2>();
    const Vec2d lo = a2.cwiseMin(b2).cwiseMin(c2), hi = a2.cwiseMax(b2).cwiseMax(c2);
    int i0, j0, i1, j1;
    m.cell_of(lo.x(), lo.y(), i0, j0);
    m.cell_of(hi.x(), hi.y(), i1, j1);
    i0 = std::max(i0, 0);
    j0 = std::max(j0, 0);
    i1 = std::min(i1, m.nx_ - 1);
    j1 = std::min(j1, m.ny_ - 1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const Vec2d clo = m.origin_ + m.h_ * Vec2d(i, j), chi = clo + Vec2d::Constant(m.h_);
        if (!triangle_square_overlap_2d(a2, b2, c2, clo, chi)) continue;
        const std::size_t id = m.index(i, j);
        m.floor_[id] = 1;
        const Vec2d p = m.cell_center(i, j);
        // plane: n . (x - a) = 0  ->  z = a.z - (n.x (x - a.x) + n.y (y - a.y)) / n.z
        hsum[id] += a.z() - (n.x() * (p.x() - a.x()) + n.y() * (p.y() - a.y())) / n.z();
        hcount[id] += 1;
      }
  }
  for (std::size_t id = 0; id < nc; ++id)
    if (hcount[id] > 0) m.floor_height_[id] = static_cast<float>(hsum[id] / hcount[id]);

  // Hole closing: dilate by r, then erode by r (exact EDT in cells).
  const std::array<int, 3> dims2{m.nx_, m.ny_, 1};
  if (opt.floor_close_radius > 0) {
    const double r = opt.floor_close_radius / m.h_;
    const double r2 = r * r + 1e-9;
    const auto d_floor = geometry::squared_distance_transform(m.floor_, dims2, true);
    std::vector<std::uint8_t> dilated(nc, 0);
    for (std::size_t id = 0; id < nc; ++id)
      dilated[id] = (d_floor[id] != geometry::kNoSite && double(d_floor[id]) <= r2) ? 1 : 0;
    // Erosion: a dilated cell survives unless a non-dilated cell (or the map border) lies
    // within r. Pad by one ring of non-dilated cells so the border counts.
    const int px = m.nx_ + 2, py = m.ny_ + 2;
    std::vector<std::uint8_t> padded(static_cast<std::size_t>(px) * py, 0);
    for (int j = 0; j < m.ny_; ++j)
      for (int i = 0; i < m.nx_; ++i)
        padded[std::size_t(i + 1) + std::size_t(px) * (j + 1)] = dilated[m.index(i, j)];
    const auto d_out = geometry::squared_distance_transform(padded, {px, py, 1}, false);
    for (int j = 0; j < m.ny_; ++j)
      for (int i = 0; i < m.nx_; ++i) {
        const std::size_t id = m.index(i, j);
        if (m.floor_[id]) continue;
        const std::uint32_t d = d_out[std::size_t(i + 1) + std::size_t(px) * (j + 1)];
        if (dilated[id] && (d == geometry::kNoSite || double(d) > r2)) {
          m.floor_[id] = 1;
          ++m.filled_cells;
        }
      }
  }

  // Blocked columns: voxels k whose span meets [min_height, max_height].
  const double z0 = grid.origin().z(), h = grid.voxel_size();
  const int k0 = std::max(0, static_cast<int>(std::floor((opt.min_height - z0) / h)));
  const int k1 = std::min(grid.nz() - 1, static_cast<int>(std::floor((opt.max_height - z0) / h)));
  const auto data = grid.data();
  for (int k = k0; k <= k1; ++k)
    for (int j = 0; j < m.ny_; ++j)
      for (int i = 0; i < m.nx_; ++i)
        if (data[grid.index(i, j, k)]) m.blocked_[m.index(i, j)] = 1;

  for (std::size_t id = 0; id < nc; ++id) {
    m.free_[id] = (m.floor_[id] && !m.blocked_[id]) ? 1 : 0;
    m.floor_cells += m.floor_[id];
    m.blocked_cells += m.blocked_[id];
    m.num_free += m.free_[id];
  }

  // Clearance: distance to the nearest non-free cell centre (the border counts as non-free).
  {
    const int px = m.nx_ + 2, py = m.ny_ + 2;
    std::vector<std::uint8_t> padded(static_cast<std::size_t>(px) * py, 0);
    for (int j = 0; j < m.ny_; ++j)
      for (int i = 0; i < m.nx_; ++i)
        padded[std::size_t(i + 1) + std::size_t(px) * (j + 1)] = m.free_[m.index(i, j)];
    const auto d = geometry::squared_distance_transform(padded, {px, py, 1}, false);
    for (int j = 0; j < m.ny_; ++j)
      for (int i = 0; i < m.nx_; ++i) {
        const std::size_t id = m.index(i, j);
        if (!m.free_[id]) continue;
        const std::uint32_t dd = d[std::size_t(i + 1) + std::size_t(px) * (j + 1)];
        m.clearance_[id] = static_cast<float>(m.h_ * (std::sqrt(double(dd)) - 0.5));
      }
  }
  m.build_seconds = watch.seconds();
  return m;
}

}  // namespace mogras::motion
