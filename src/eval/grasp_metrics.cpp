#include "mogras/eval/grasp_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "mogras/core/error.hpp"

// The rules in full (moved here from mogras/eval/grasp_metrics.hpp; docs/ has the
// user-facing description).
//
// Physical plausibility metrics of a posed body grasping an object in a scene (the MOGRAS
// paper's Table 4), and contact labels with precision / recall / F1.
// World frame: +Z up, the floor at z = 0, metres. `vertices` are all posed body vertices
// (world); `groups` the model's vertex groups (body/vertex_groups.hpp); the grasping hand is
// `side` (the right hand by default).
//
// Definitions (phi = the object's signed distance, negative inside):
// - scene_penetration: fraction of all body vertices lying in an occupied voxel of the scene
//   occupancy grid (scene::CollisionFields::occupancy: column-filled, so the space under a
//   table top counts as occupied; points outside the grid are free). 0 without a grid.
// - floor_penetration: fraction of the foot vertices (groups.feet_lower_legs of both sides,
//   or groups.soles when MetricOptions::floor_group_soles) with z < 0 (the paper's plane
//   metric). surface_penetration: fraction of the same vertices below the local floor surface,
//   z < h(x, y) with h = floor_surface->height (geometry/height_map.hpp; 0 without a surface);
//   surface_depth = max over them of h - z (0 when none is below).
// - hand-object penetration: over the grasping hand's vertices (groups.hand[side]) with
//   phi < 0: mean_depth = mean of -phi (0 when none is inside; the paper's "mean signed
//   distance of hand vertices inside the object", reported positive), max_depth = max -phi.
// - fingertip / palm contact: finger f of the grasping hand is in contact when some vertex of
//   groups.fingertips[side][f] has phi <= contact_distance (inside counts as touching);
//   fingertip_distance[f] = min phi over those vertices (negative: the tip is inside). The
//   palm likewise over groups.palm[side].
// - feet height: foot_height[s] = min z over groups.soles[s] (signed; < 0 below the floor);
//   feet_height = max_s |foot_height[s]|, the worse foot's distance to the floor.
//   foot_surface_height[s] = min over groups.soles[s] of z - h(x, y); feet_surface_height =
//   max_s |foot_surface_height[s]|, the worse foot's distance to the local surface.
// - contact labels: object_contact = body vertices with phi <= object_contact_band (2 cm);
//   floor_contact = vertices of feet_lower_legs (both sides) with z - h(x, y) <=
//   floor_contact_band (z <= band without a surface).
//   Both lists ascending.
// Object distances: the object's SDF grid (object/object.hpp: exact at voxel centres, below
// 0.1 mm interpolation error within 5 mm of smooth surfaces at a 2 mm voxel) unless an exact
// MeshPredicates is given, which then replaces the grid value for points with
// |phi_grid| < exact_band (CGAL closest point and side test; requires a manifold mesh).
// Points outside the SDF grid use the grid's extrapolation (value grows like a distance).

namespace mogras::eval {

double PlacedObject::signed_distance(const Vec3d& world) const {
  MOGRAS_CHECK(sdf != nullptr && !sdf->empty(), "PlacedObject: no object distance field");
  const Vec3d q = rotation.transpose() * (world - translation);
  const double phi = sdf->value(q);
  if (exact != nullptr && std::abs(phi) < exact_band) return exact->signed_distance(q);
  return phi;
}

namespace {

Vec3d row(const body::RowMatX3d& v, std::uint32_t i) {
  return v.row(i).transpose();
}

void check_indices(const body::VertexList& list, std::size_t n) {
  for (std::uint32_t i : list)
    MOGRAS_CHECK(i < n, "grasp_metrics: vertex group index out of range of the vertices");
}

}  // namespace

FloorSurfaceMetrics floor_surface_metrics(const body::RowMatX3d& vertices,
                                          const body::VertexGroups& groups,
                                          const geometry::HeightMap* floor_surface,
                                          bool soles_only) {
  const std::size_t n = static_cast<std::size_t>(vertices.rows());
  for (int side = 0; side < 2; ++side) {
    check_indices(groups.feet_lower_legs[side], n);
    check_indices(groups.soles[side], n);
  }
  const geometry::HeightMap plane;
  const geometry::HeightMap& surface = floor_surface ? *floor_surface : plane;
  const auto floor_at = [&surface, &vertices](std::uint32_t i) {
    return surface.height(vertices(i, 0), vertices(i, 1));
  };
  FloorSurfaceMetrics m;
  for (int side = 0; side < 2; ++side)
    for (std::uint32_t i : soles_only ? groups.soles[side] : groups.feet_lower_legs[side]) {
      ++m.foot_vertices;
      const double below = floor_at(i) - vertices(i, 2);
      if (below > 0.0) {
        ++m.surface_below;
        m.surface_depth = std::max(m.surface_depth, below);
      }
    }
  m.surface_penetration = m.foot_vertices ? double(m.surface_below) / double(m.foot_vertices) : 0.0;
  for (int side = 0; side < 2; ++side) {
    double gap = std::numeric_limits<double>::infinity();
    for (std::uint32_t i : groups.soles[side]) gap = std::min(gap, vertices(i, 2) - floor_at(i));
    m.foot_surface_height[side] = gap;
  }
  m.feet_surface_height =
      std::max(std::abs(m.foot_surface_height[0]), std::abs(m.foot_surface_height[1]));
  return m;
}

FloorFigures floor_figures(const body::RowMatX3d& vertices, const body::VertexGroups& groups,
                           const geometry::HeightMap* floor_surface, double band) {
  const std::size_t n = static_cast<std::size_t>(vertices.rows());
  for (int side = 0; side < 2; ++side) {
    check_indices(groups.feet_lower_legs[side], n);
    check_indices(groups.soles[side], n);
  }
  const geometry::HeightMap plane;
  const geometry::HeightMap& surface = floor_surface ? *floor_surface : plane;
  FloorFigures f;
  FloorSurfaceMetrics& m = f.surface;
  std::size_t first_of_side[3] = {0, 0, 0};
  // The counts and the labels without branches (which vertices are below the surface or in the
  // band follows no pattern a predictor could learn): labels appended at a running end.
  f.labels.resize(groups.feet_lower_legs[0].size() + groups.feet_lower_legs[1].size());
  std::size_t labels = 0;
  // No height of the surface exceeds top (max_height's rounding allowed for): a vertex more
  // than the band above it is neither below the surface nor in the band, whatever the height
  // under it, and a sole at z cannot lower a gap below z - top. Such look-ups are skipped:
  // most of the lower legs' vertices, which lie far above any floor.
  const double top = surface.max_height() + 1e-9 * (1.0 + std::abs(surface.max_height()));
  const double skip_above = top + band;
  for (int side = 0; side < 2; ++side) {
    const auto& feet = groups.feet_lower_legs[side];
    const auto& soles = groups.soles[side];
    for (std::uint32_t i : feet) {
      const double z = vertices(i, 2);
      ++m.foot_vertices;
      f.plane_below += z < 0.0 ? 1 : 0;
      if (z > skip_above) continue;
      const double h = surface.height(vertices(i, 0), vertices(i, 1));
      const double below = h - z;
      m.surface_below += below > 0.0 ? 1 : 0;
      m.surface_depth = std::max(m.surface_depth, below);  // starts at 0: only a depth counts
      f.labels[labels] = i;
      labels += z - h <= band ? 1 : 0;
    }
    // The soles' gaps in a pass of their own (their heights looked up again): merged into the
    // pass above, the walk along the sole list cost more in branches than the look-ups.
    double gap = std::numeric_limits<double>::infinity();
    for (std::uint32_t s : soles) {
      const double z = vertices(s, 2);
      if (z - top >= gap) continue;  // z - height >= z - top >= gap
      gap = std::min(gap, z - surface.height(vertices(s, 0), vertices(s, 1)));
    }
    m.foot_surface_height[side] = gap;
    first_of_side[side + 1] = labels;
  }
  f.labels.resize(labels);
  f.feet = m.foot_vertices;
  m.surface_penetration = m.foot_vertices ? double(m.surface_below) / double(m.foot_vertices) : 0.0;
  m.feet_surface_height =
      std::max(std::abs(m.foot_surface_height[0]), std::abs(m.foot_surface_height[1]));
  // Each side's labels are ascending when its list is: merge them, else sort.
  const auto mid = f.labels.begin() + static_cast<std::ptrdiff_t>(first_of_side[1]);
  if (std::is_sorted(f.labels.begin(), mid) && std::is_sorted(mid, f.labels.end()))
    std::inplace_merge(f.labels.begin(), mid, f.labels.end());
  else
    std::sort(f.labels.begin(), f.labels.end());
  f.labels.erase(std::unique(f.labels.begin(), f.labels.end()), f.labels.end());
  return f;
}

GraspMetrics grasp_metrics(const body::RowMatX3d& vertices, const body::VertexGroups& groups,
                           const PlacedObject& object, const geometry::VoxelGrid* occupancy,
                           const MetricOptions& options, const geometry::HeightMap* floor_surface) {
  const geometry::HeightMap plane;
  const geometry::HeightMap& surface = floor_surface ? *floor_surface : plane;
  const auto floor_at = [&surface, &vertices](std::uint32_t i) {
    return surface.height(vertices(i, 0), vertices(i, 1));
  };
  const std::size_t n = static_cast<std::size_t>(vertices.rows());
  const int s = static_cast<int>(options.side);
  check_indices(groups.hand[s], n);
  check_indices(groups.palm[s], n);
  for (int side = 0; side < 2; ++side) {
    check_indices(groups.feet_lower_legs[side], n);
    check_indices(groups.soles[side], n);
  }
  for (const auto& tips : groups.fingertips[s]) check_indices(tips, n);

  GraspMetrics m;
  m.body_vertices = n;

  // Object distance of every vertex (needed for the contact labels anyway).
  std::vector<double> phi(n);
  for (std::size_t i = 0; i < n; ++i) phi[i] = object.signed_distance(row(vertices, i));

  if (occupancy != nullptr && !occupancy->empty()) {
    for (std::size_t i = 0; i < n; ++i)
      if (occupancy->occupied(Vec3f(vertices.row(i).transpose().cast<float>()))) ++m.scene_inside;
    m.scene_penetration = n ? double(m.scene_inside) / double(n) : 0.0;
  }

  for (int side = 0; side < 2; ++side) {
    const body::VertexList& feet =
        options.floor_group_soles ? groups.soles[side] : groups.feet_lower_legs[side];
    for (std::uint32_t i : feet) {
      ++m.foot_vertices;
      if (vertices(i, 2) < 0.0) ++m.feet_below;
    }
  }
  m.floor_penetration = m.foot_vertices ? double(m.feet_below) / double(m.foot_vertices) : 0.0;
  {
    const FloorSurfaceMetrics fs =
        floor_surface_metrics(vertices, groups, floor_surface, options.floor_group_soles);
    m.surface_penetration = fs.surface_penetration;
    m.surface_below = fs.surface_below;
    m.surface_depth = fs.surface_depth;
    m.foot_surface_height = fs.foot_surface_height;
    m.feet_surface_height = fs.feet_surface_height;
  }

  double depth_sum = 0.0;
  for (std::uint32_t i : groups.hand[s])
    if (phi[i] < 0.0) {
      ++m.hand_inside;
      depth_sum += -phi[i];
      m.hand_max_depth = std::max(m.hand_max_depth, -phi[i]);
    }
  m.hand_mean_depth = m.hand_inside ? depth_sum / double(m.hand_inside) : 0.0;

  const double inf = std::numeric_limits<double>::infinity();
  for (int f = 0; f < 5; ++f) {
    double d = inf;
    for (std::uint32_t i : groups.fingertips[s][f]) d = std::min(d, phi[i]);
    m.fingertip_distance[f] = d;
    m.fingertip_contact[f] = d <= options.contact_distance;
    m.fingertips_in_contact += m.fingertip_contact[f] ? 1 : 0;
  }
  m.palm_distance = inf;
  for (std::uint32_t i : groups.palm[s]) m.palm_distance = std::min(m.palm_distance, phi[i]);
  m.palm_contact = m.palm_distance <= options.contact_distance;

  for (int side = 0; side < 2; ++side) {
    double lowest = inf;
    for (std::uint32_t i : groups.soles[side]) lowest = std::min(lowest, vertices(i, 2));
    m.foot_height[side] = lowest;
  }
  m.feet_height = std::max(std::abs(m.foot_height[0]), std::abs(m.foot_height[1]));

  for (std::size_t i = 0; i < n; ++i)
    if (phi[i] <= options.object_contact_band) m.object_contact.push_back(std::uint32_t(i));
  for (int side = 0; side < 2; ++side)
    for (std::uint32_t i : groups.feet_lower_legs[side])
      if (vertices(i, 2) - floor_at(i) <= options.floor_contact_band) m.floor_contact.push_back(i);
  std::sort(m.floor_contact.begin(), m.floor_contact.end());
  m.floor_contact.erase(std::unique(m.floor_contact.begin(), m.floor_contact.end()),
                        m.floor_contact.end());
  return m;
}

ContactScores contact_scores(std::span<const std::uint32_t> predicted,
                             std::span<const std::uint32_t> truth) {
  // Labels usually arrive ascending without duplicates (vertex order): then they are used as
  // they are, else a sorted copy without the duplicates.
  std::vector<std::uint32_t> p_sorted, t_sorted;
  const auto ascending = [](std::span<const std::uint32_t> v, std::vector<std::uint32_t>& copy) {
    if (std::adjacent_find(v.begin(), v.end(), std::greater_equal<>()) == v.end()) return v;
    copy.assign(v.begin(), v.end());
    std::sort(copy.begin(), copy.end());
    copy.erase(std::unique(copy.begin(), copy.end()), copy.end());
    return std::span<const std::uint32_t>(copy);
  };
  const std::span<const std::uint32_t> p = ascending(predicted, p_sorted),
                                       t = ascending(truth, t_sorted);
  ContactScores c;
  c.predicted = p.size();
  c.truth = t.size();
  std::size_t i = 0, j = 0;
  while (i < p.size() && j < t.size()) {
    if (p[i] < t[j]) {
      ++i;
    } else if (t[j] < p[i]) {
      ++j;
    } else {
      ++c.true_positives;
      ++i;
      ++j;
    }
  }
  c.precision = c.predicted ? double(c.true_positives) / double(c.predicted) : 1.0;
  c.recall = c.truth ? double(c.true_positives) / double(c.truth) : 1.0;
  c.f1 = c.precision + c.recall > 0 ? 2 * c.precision * c.recall / (c.precision + c.recall) : 0.0;
  return c;
}

}  // namespace mogras::eval
