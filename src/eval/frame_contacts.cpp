#include "mogras/eval/frame_contacts.hpp"

#include <algorithm>

#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"

// The rules in full (docs/sequence-metrics.md has the user-facing description).
//
// Contact labels of one posed frame, as the grasp metrics' labels (eval/grasp_metrics.cpp) and
// the MOGRAS paper's appendix C.2. World frame: +Z up, the floor at z = 0, metres. `vertices`
// are all posed body vertices of the frame; phi is PlacedObject::signed_distance (negative
// inside the object).
// - object: every body vertex i with phi(v_i) <= object_band (inside counts as touching).
//   Empty without an object.
// - floor: every vertex of groups.feet_lower_legs (both sides) with z - h(x, y) <= floor_band,
//   h the local floor surface (0 without one; below the floor counts as touching).
// Both lists ascending and duplicate-free.
//
// Object distances: the object's SDF grid, replaced by the exact mesh distance
// (PlacedObject::exact, CGAL) for points with |phi_grid| < exact_band. The labels are those of
// the exact distance when exact_band >= object_band + e, e the grid's error at the band's edge:
// then every vertex whose true distance is <= object_band has |phi_grid| < exact_band and is
// decided exactly, and every vertex decided by the grid has phi_grid >= exact_band >
// object_band + e, so a true distance above the band. For the object module's grids
// (object/object.cpp) e is at most h sqrt(3) / 2 plus 2.5 % of the distance beyond the grid's
// own exact band: about 2.2 mm at 2 cm and h = 2 mm, so exact_band = object_band + 5 mm is
// safe. With exact_band = object_band (or no exact mesh) a vertex within e of the band's edge
// may be decided by the grid value.
//
// Culling (frame_contacts only; frame_contacts_reference evaluates every vertex): a vertex is
// skipped, and is no contact, when its object-frame position q = R^T (v - t) lies outside the
// SDF grid box [origin, origin + h dims] grown by object_band on every side. It never changes
// the result, given the precondition that the object lies inside its grid: every centre of the
// grid's outer voxel layer has a value >= 0 (object_inside_grid) and the mesh behind `exact`
// lies inside the grid box (true for any grid built around the mesh, object/object.cpp). Proof:
// outside the grown box, some axis a has q_a beyond the box by more than object_band, so the
// clamped point c of the grid's extrapolation (geometry/distance_field.hpp) lies on the outer
// layer along a: phi_grid(q) = phi_grid(c) + |q - c| with phi_grid(c) >= 0 (an interpolation of
// outer-layer values) and |q - c| >= |q_a - c_a| > object_band + h / 2. So phi_grid >
// object_band; if the exact distance replaces it, that is the distance to a mesh inside the
// grid box, also > object_band. The floor labels are not culled (only the feet group is read).

namespace mogras::eval {

void validate(const FrameContactOptions& o) {
  const OptionCheck check("contacts");
  check.in_closed("object_band", o.object_band, 0.0, 0.2, "m");
  check.in_closed("floor_band", o.floor_band, 0.0, 0.2, "m");
}

bool object_inside_grid(const geometry::DistanceField& sdf) {
  if (sdf.empty()) return false;
  const auto& d = sdf.dims();
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j) {
      const bool face = k == 0 || k == d[2] - 1 || j == 0 || j == d[1] - 1;
      const int step = face ? 1 : std::max(1, d[0] - 1);
      for (int i = 0; i < d[0]; i += step)
        if (!(sdf.at(i, j, k) >= 0.0f)) return false;
    }
  return true;
}

namespace {

void check_inputs(const body::RowMatX3d& vertices, const body::VertexGroups& groups,
                  const PlacedObject* object) {
  const auto n = static_cast<std::size_t>(vertices.rows());
  for (int side = 0; side < 2; ++side)
    for (std::uint32_t i : groups.feet_lower_legs[side])
      MOGRAS_CHECK(i < n, "frame_contacts: feet_lower_legs index out of range of the vertices");
  if (object != nullptr)
    MOGRAS_CHECK(object->sdf != nullptr && !object->sdf->empty(),
                 "frame_contacts: the object has no distance field");
}

/// Floor labels: both sides' feet_lower_legs vertices with z - h(x, y) <= band, ascending,
/// once each (h = 0 without a surface).
std::vector<std::uint32_t> floor_labels(const body::RowMatX3d& vertices,
                                        const body::VertexGroups& groups, double band,
                                        const geometry::HeightMap* floor) {
  std::vector<std::uint32_t> out;
  for (int side = 0; side < 2; ++side)
    for (std::uint32_t i : groups.feet_lower_legs[side]) {
      const double h = floor ? floor->height(vertices(i, 0), vertices(i, 1)) : 0.0;
      if (vertices(i, 2) - h <= band) out.push_back(i);
    }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

FrameContacts frame_contacts(const body::RowMatX3d& vertices, const body::VertexGroups& groups,
                             const PlacedObject* object, const FrameContactOptions& options,
                             const geometry::HeightMap* floor_surface) {
  check_inputs(vertices, groups, object);
  FrameContacts c;
  c.floor = floor_labels(vertices, groups, options.floor_band, floor_surface);
  if (object == nullptr) return c;

  const geometry::DistanceField& sdf = *object->sdf;
  const double band = options.object_band;
  Vec3d lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = sdf.origin()[a] - band;
    hi[a] = sdf.origin()[a] + sdf.voxel_size() * sdf.dims()[a] + band;
  }
  const Mat3d rt = object->rotation.transpose();
  const Vec3d shift = rt * object->translation;
  const Eigen::Index n = vertices.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = vertices(i, 0), y = vertices(i, 1), z = vertices(i, 2);
    const double qx = rt(0, 0) * x + rt(0, 1) * y + rt(0, 2) * z - shift[0];
    const double qy = rt(1, 0) * x + rt(1, 1) * y + rt(1, 2) * z - shift[1];
    const double qz = rt(2, 0) * x + rt(2, 1) * y + rt(2, 2) * z - shift[2];
    if (qx < lo[0] || qx > hi[0] || qy < lo[1] || qy > hi[1] || qz < lo[2] || qz > hi[2]) continue;
    ++c.distance_evaluations;
    if (object->signed_distance(Vec3d(x, y, z)) <= band) c.object.push_back(std::uint32_t(i));
  }
  return c;
}

FrameContacts frame_contacts_reference(const body::RowMatX3d& vertices,
                                       const body::VertexGroups& groups, const PlacedObject* object,
                                       const FrameContactOptions& options,
                                       const geometry::HeightMap* floor_surface) {
  check_inputs(vertices, groups, object);
  FrameContacts c;
  c.floor = floor_labels(vertices, groups, options.floor_band, floor_surface);
  if (object == nullptr) return c;
  for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
    ++c.distance_evaluations;
    if (object->signed_distance(vertices.row(i).transpose()) <= options.object_band)
      c.object.push_back(std::uint32_t(i));
  }
  return c;
}

}  // namespace mogras::eval
