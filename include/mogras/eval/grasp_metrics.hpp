#pragma once
// Physical plausibility metrics of a posed body grasping an object in a scene (the MOGRAS
// paper's Table 4, METHOD.md "Evaluation"), and contact labels with precision / recall / F1.
// World frame: +Z up, the floor at z = 0, metres. `vertices` are all posed body vertices
// (world); `groups` the model's vertex groups (body/vertex_groups.hpp); the grasping hand is
// `side` (the right hand by default).
//
// Definitions (phi = the object's signed distance, negative inside):
// - scene_penetration: fraction of all body vertices lying in an occupied voxel of the scene
//   occupancy grid (scene::CollisionFields::occupancy: column-filled, so the space under a
//   table top counts as occupied; points outside the grid are free). 0 without a grid.
// - floor_penetration: fraction of the foot vertices (groups.feet_lower_legs of both sides,
//   or groups.soles when MetricOptions::floor_group_soles) with z < 0.
// - hand-object penetration: over the grasping hand's vertices (groups.hand[side]) with
//   phi < 0: mean_depth = mean of -phi (0 when none is inside; the paper's "mean signed
//   distance of hand vertices inside the object", reported positive), max_depth = max -phi.
// - fingertip / palm contact: finger f of the grasping hand is in contact when some vertex of
//   groups.fingertips[side][f] has phi <= contact_distance (inside counts as touching);
//   fingertip_distance[f] = min phi over those vertices (negative: the tip is inside). The
//   palm likewise over groups.palm[side].
// - feet height: foot_height[s] = min z over groups.soles[s] (signed; < 0 below the floor);
//   feet_height = max_s |foot_height[s]|, the worse foot's distance to the floor.
// - contact labels: object_contact = body vertices with phi <= object_contact_band (2 cm);
//   floor_contact = vertices of feet_lower_legs (both sides) with z <= floor_contact_band.
//   Both lists ascending.
// Object distances: the object's SDF grid (object/object.hpp: exact at voxel centres, below
// 0.1 mm interpolation error within 5 mm of smooth surfaces at a 2 mm voxel) unless an exact
// MeshPredicates is given, which then replaces the grid value for points with
// |phi_grid| < exact_band (CGAL closest point and side test; requires a manifold mesh).
// Points outside the SDF grid use the grid's extrapolation (value grows like a distance).
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/geometry/voxel_grid.hpp"

namespace mogras::eval {

/// An object's signed distance in the world: x_world = rotation x_object + translation.
struct PlacedObject {
  const geometry::DistanceField* sdf = nullptr;     ///< object frame; required
  const geometry::MeshPredicates* exact = nullptr;  ///< object frame; optional (see above)
  Mat3d rotation = Mat3d::Identity();
  Vec3d translation = Vec3d::Zero();
  double exact_band = 0.01;  ///< m
  /// phi at a world point.
  double signed_distance(const Vec3d& world) const;
};

struct MetricOptions {
  double contact_distance = 0.005;    ///< m: fingertip / palm contact
  double object_contact_band = 0.02;  ///< m: object contact labels
  double floor_contact_band = 0.02;   ///< m: floor contact labels
  bool floor_group_soles = false;     ///< floor penetration over the soles, not feet + shins
  body::Side side = body::Side::kRight;
};

struct GraspMetrics {
  double scene_penetration = 0.0;  ///< fraction [0, 1] of body vertices in occupied voxels
  std::size_t scene_inside = 0, body_vertices = 0;
  double floor_penetration = 0.0;  ///< fraction [0, 1] of foot vertices below z = 0
  std::size_t feet_below = 0, foot_vertices = 0;
  double hand_mean_depth = 0.0;                ///< m (>= 0)
  double hand_max_depth = 0.0;                 ///< m (>= 0)
  std::size_t hand_inside = 0;                 ///< hand vertices with phi < 0
  std::array<double, 5> fingertip_distance{};  ///< m, by body::Finger
  std::array<bool, 5> fingertip_contact{};
  int fingertips_in_contact = 0;
  double palm_distance = 0.0;  ///< m
  bool palm_contact = false;
  std::array<double, 2> foot_height{};  ///< m, [Side]
  double feet_height = 0.0;             ///< m
  std::vector<std::uint32_t> object_contact, floor_contact;
};

/// All metrics of one posed body. occupancy may be null (no scene: scene_penetration 0).
GraspMetrics grasp_metrics(const body::RowMatX3d& vertices, const body::VertexGroups& groups,
                           const PlacedObject& object, const geometry::VoxelGrid* occupancy,
                           const MetricOptions& options = {});

struct ContactScores {
  std::size_t true_positives = 0, predicted = 0, truth = 0;
  double precision = 1.0;  ///< tp / predicted; 1 when nothing is predicted
  double recall = 1.0;     ///< tp / truth; 1 when the truth is empty
  double f1 = 0.0;         ///< 2 p r / (p + r); 0 when p + r = 0
};

/// Scores of a predicted contact vertex set against the ground truth. Both lists may be in
/// any order; duplicates count once.
ContactScores contact_scores(std::span<const std::uint32_t> predicted,
                             std::span<const std::uint32_t> truth);

}  // namespace mogras::eval
