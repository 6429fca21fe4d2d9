#include "mogras/motion/free_space_map.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <utility>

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
//   cell centre.
// - Unlabelled floor (unlabelled_floor): faces with at least two of three vertices labelled
//   floor, floor mat or unlabelled (0) that pass the same normal and height tests also give
//   floor, but no height: heights come from floor-labelled faces only.
// - Holes are then closed morphologically (floor_close_radius, disc, exact EDT): cells filled
//   this way have floor but no measured height (NaN).
// - Unscanned floor (unscanned_floor_radius = R): after the blocked columns, every unblocked
//   cell without floor that a path of unblocked cells reaches from a floor cell within R gets
//   floor, without a height (from unblocked floor cells; 8-connected steps between cell centres of
//   h and h sqrt 2, never between two blocked cells touching at a corner; so at least the Euclidean
//   distance and at most 8.3 % more). Holes at a door, along a wall or at the scan's edge cannot be
//   closed (they touch the unscanned outside); this rim reaches into them by R and no farther, and
//   not through walls or furniture.
// - Blocked column: a cell is blocked when any occupancy voxel of its column whose z span
//   [z_k, z_k + h] meets [min_height, max_height] (ankle to head height above z = 0) is
//   occupied, or (mesh_obstacles) when the x-y projection of the part of a face with z in
//   [min_height, max_height] meets the closed cell square, for every face that is neither a
//   floor face nor an unlabelled floor face (any label: the occupancy grid leaves unlabelled
//   and floor-labelled faces out; exact: the face clipped to the slab, fan-split, the 2-D
//   test).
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

// The part of triangle t with lo <= z <= hi (Sutherland-Hodgman against the two planes):
// the polygon's vertices in order, up to 5; empty when the triangle misses the slab.
int clip_to_slab(const Vec3d* t, double lo, double hi, Vec3d* out) {
  Vec3d a[5], b[5];
  int na = 3;
  for (int k = 0; k < 3; ++k) a[k] = t[k];
  // Keep the side where sign * (z - level) >= 0.
  auto clip = [](const Vec3d* in, int n, double level, double sign, Vec3d* res) {
    int m = 0;
    for (int k = 0; k < n; ++k) {
      const Vec3d& p = in[k];
      const Vec3d& q = in[(k + 1) % n];
      const double dp = sign * (p.z() - level), dq = sign * (q.z() - level);
      if (dp >= 0) res[m++] = p;
      if ((dp >= 0) != (dq >= 0)) {
        const double u = dp / (dp - dq);
        Vec3d x = p + u * (q - p);
        x.z() = level;
        res[m++] = x;
      }
    }
    return m;
  };
  const int nb = clip(a, na, lo, 1.0, b);
  if (nb == 0) return 0;
  na = clip(b, nb, hi, -1.0, a);
  for (int k = 0; k < na; ++k) out[k] = a[k];
  return na;
}

// Distance in cells from the nearest unblocked site (sites != 0), along 8-connected paths of
// unblocked cells (steps of 1 and sqrt 2; a diagonal step needs one of its two side cells
// unblocked, so no path slips between two blocked cells touching at a corner). Dijkstra, stopped
// beyond `limit`; +infinity for cells not reached. Deterministic: ties in the queue by cell index.
std::vector<double> unblocked_distance(const std::vector<std::uint8_t>& sites,
                                       const std::vector<std::uint8_t>& blocked, int nx, int ny,
                                       double limit) {
  const std::size_t nc = sites.size();
  std::vector<double> d(nc, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (std::size_t id = 0; id < nc; ++id)
    if (sites[id] && !blocked[id]) {
      d[id] = 0;
      queue.emplace(0.0, id);
    }
  const double diag = std::sqrt(2.0);
  while (!queue.empty()) {
    const auto [dist, id] = queue.top();
    queue.pop();
    if (dist > d[id]) continue;
    const int i = static_cast<int>(id % std::size_t(nx)),
              j = static_cast<int>(id / std::size_t(nx));
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if (di == 0 && dj == 0) continue;
        const int a = i + di, b = j + dj;
        if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
        const std::size_t q = std::size_t(a) + std::size_t(nx) * b;
        if (blocked[q]) continue;
        if (di != 0 && dj != 0 && blocked[std::size_t(a) + std::size_t(nx) * j] &&
            blocked[std::size_t(i) + std::size_t(nx) * b])
          continue;
        const double nd = dist + ((di != 0 && dj != 0) ? diag : 1.0);
        if (nd < d[q] && nd <= limit + 1e-9) {
          d[q] = nd;
          queue.emplace(nd, q);
        }
      }
  }
  return d;
}

}  // namespace

void validate(const FreeSpaceOptions& o) {
  const OptionCheck check("alignment free space");
  check.finite("min_height", o.min_height);
  check.require(o.max_height > o.min_height, "max_height", o.max_height, "> min_height");
  check.non_negative("floor_max_abs_z", o.floor_max_abs_z, "m");
  check.in_closed("floor_min_normal_z", o.floor_min_normal_z, 0.0, 1.0);
  check.non_negative("floor_close_radius", o.floor_close_radius, "m");
  check.non_negative("unscanned_floor_radius", o.unscanned_floor_radius, "m");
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

  // Calls visit(i, j) for every cell whose closed square meets the x-y projection of (a, b, c).
  auto for_cells = [&m](const Vec2d& a2, const Vec2d& b2, const Vec2d& c2, auto&& visit) {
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
        if (triangle_square_overlap_2d(a2, b2, c2, clo, chi)) visit(i, j);
      }
  };

  // Floor faces -> floor cells and heights (serial: sums in face order); the other faces ->
  // mesh-blocked cells.
  std::vector<double> hsum(nc, 0.0);
  std::vector<std::uint32_t> hcount(nc, 0);
  std::vector<std::uint8_t> unlabelled_floor(nc, 0), mesh_blocked(nc, 0);
  const auto& V = scene.mesh.vertices;
  for (std::size_t f = 0; f < scene.mesh.faces.size(); ++f) {
    const Face& face = scene.mesh.faces[f];
    int nfloor = 0, nwalk = 0;
    for (std::uint32_t v : face) {
      if (v >= V.size())
        throw InputError(scene.id, "face " + std::to_string(f), "vertex indices in range");
      const auto l = scene.labels[v];
      nfloor += scene::is_floor(l) ? 1 : 0;
      nwalk += (scene::is_floor(l) || l == scene::nyu40::unlabeled) ? 1 : 0;
    }
    const Vec3d t[3] = {V[face[0]].cast<double>(), V[face[1]].cast<double>(),
                        V[face[2]].cast<double>()};
    const Vec3d &a = t[0], &b = t[1], &c = t[2];
    const Vec3d n = (b - a).cross(c - a);
    const double nn = n.norm();
    const bool flat = std::abs(a.z()) <= opt.floor_max_abs_z &&
                      std::abs(b.z()) <= opt.floor_max_abs_z &&
                      std::abs(c.z()) <= opt.floor_max_abs_z && nn > 0 &&
                      std::abs(n.z()) >= opt.floor_min_normal_z * nn;
    const bool labelled = flat && nfloor >= 2;
    const bool walkable = labelled || (flat && opt.unlabelled_floor && nwalk >= 2);
    if (labelled) {
      for_cells(a.head<2>(), b.head<2>(), c.head<2>(), [&](int i, int j) {
        const std::size_t id = m.index(i, j);
        m.floor_[id] = 1;
        const Vec2d p = m.cell_center(i, j);
        // plane: n . (x - a) = 0  ->  z = a.z - (n.x (x - a.x) + n.y (y - a.y)) / n.z
        hsum[id] += a.z() - (n.x() * (p.x() - a.x()) + n.y() * (p.y() - a.y())) / n.z();
        hcount[id] += 1;
      });
    } else if (walkable) {
      for_cells(a.head<2>(), b.head<2>(), c.head<2>(),
                [&](int i, int j) { unlabelled_floor[m.index(i, j)] = 1; });
    } else if (opt.mesh_obstacles) {
      Vec3d poly[5];
      const int np = clip_to_slab(t, opt.min_height, opt.max_height, poly);
      auto block = [&](int i, int j) { mesh_blocked[m.index(i, j)] = 1; };
      // A fan of the clipped polygon; a face touching the slab at a point or along a segment
      // (1 or 2 points) is one degenerate triangle.
      for (int k = 1; k + 1 < np; ++k)
        for_cells(poly[0].head<2>(), poly[k].head<2>(), poly[k + 1].head<2>(), block);
      if (np == 1 || np == 2)
        for_cells(poly[0].head<2>(), poly[np - 1].head<2>(), poly[np - 1].head<2>(), block);
    }
  }
  for (std::size_t id = 0; id < nc; ++id) {
    if (hcount[id] > 0) m.floor_height_[id] = static_cast<float>(hsum[id] / hcount[id]);
    if (unlabelled_floor[id] && !m.floor_[id]) {
      m.floor_[id] = 1;
      ++m.unlabelled_cells;
    }
  }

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
  for (std::size_t id = 0; id < nc; ++id)
    if (mesh_blocked[id] && !m.blocked_[id]) {
      m.blocked_[id] = 1;
      ++m.mesh_blocked_cells;
    }

  // Unscanned floor near floor: a rim of R around the floor, reached through unblocked cells.
  if (opt.unscanned_floor_radius > 0) {
    const auto d =
        unblocked_distance(m.floor_, m.blocked_, m.nx_, m.ny_, opt.unscanned_floor_radius / m.h_);
    for (std::size_t id = 0; id < nc; ++id)
      if (!m.floor_[id] && d[id] <= opt.unscanned_floor_radius / m.h_ + 1e-9) {
        m.floor_[id] = 1;
        ++m.unscanned_cells;
      }
  }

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
