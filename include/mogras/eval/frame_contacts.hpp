#pragma once
// Per-frame contact labels of a posed body (the MOGRAS paper's appendix C.2, the rules of the
// grasp metrics' labels): body vertices near the object's surface and foot / lower-leg
// vertices near the floor (z = 0), for every frame of a motion sequence. Vertices that cannot
// be near the object are culled by the object's distance-grid box.
// Details: docs/sequence-metrics.md; the rules in full at the top of eval/frame_contacts.cpp.
#include <cstdint>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/eval/grasp_metrics.hpp"
#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/height_map.hpp"

namespace mogras::eval {

struct FrameContactOptions {
  double object_band = 0.02;  ///< m: body vertices with phi <= object_band touch the object
  double floor_band = 0.02;   ///< m: foot / lower-leg vertices with z <= floor_band touch the floor
};

/// OptionCheck("contacts"): both bands finite and in [0, 0.2] m.
void validate(const FrameContactOptions& options);

struct FrameContacts {
  std::vector<std::uint32_t> object;  ///< ascending
  std::vector<std::uint32_t> floor;   ///< ascending, subset of groups.feet_lower_legs (both sides)
  /// Vertices whose object distance was evaluated (the others were culled); diagnostics only.
  std::uint32_t distance_evaluations = 0;
};

/// Contact labels of one posed frame (world: +Z up, floor at z = 0, metres). `object` may be
/// null (no object contacts). Object distances are PlacedObject::signed_distance; they are
/// exact near the surface when object->exact is set and object->exact_band >= object_band
/// (precondition for exact labels; see frame_contacts.cpp for the margin). Vertices outside
/// the object's SDF grid box (in the object frame) grown by object_band are skipped without
/// evaluating the distance: the object lies inside its grid (precondition, checked by
/// object_inside_grid), so their distance exceeds the band and the culling never changes the
/// result (frame_contacts_reference evaluates every vertex). Throws mogras::Error for a group
/// index out of range of the vertices or an object without a distance field.
/// Floor labels are measured from floor_surface (z - h(x, y) <= floor_band; null or empty: the
/// plane z = 0).
FrameContacts frame_contacts(const body::RowMatX3d& vertices, const body::VertexGroups& groups,
                             const PlacedObject* object, const FrameContactOptions& options = {},
                             const geometry::HeightMap* floor_surface = nullptr);

/// Reference for tests: no culling, every vertex evaluated.
FrameContacts frame_contacts_reference(const body::RowMatX3d& vertices,
                                       const body::VertexGroups& groups, const PlacedObject* object,
                                       const FrameContactOptions& options = {},
                                       const geometry::HeightMap* floor_surface = nullptr);

/// The culling precondition of frame_contacts: every centre of the grid's outer voxel layer has
/// a value >= 0 (the object does not reach the grid's faces). True for the object module's
/// grids (sdf_padding >= half a voxel). O(outer layer); call it once per object, not per frame.
bool object_inside_grid(const geometry::DistanceField& sdf);

}  // namespace mogras::eval
