#pragma once
// Physical plausibility metrics of a posed body grasping an object in a scene (as in the MOGRAS
// paper's Table 4): scene and floor penetration, feet height, hand-object depth and contacts,
// and contact labels with precision / recall / F1. World frame: +Z up, floor at z = 0, metres.
// Details: docs/grasp-synthesis.md; the definitions in full at the top of
// eval/grasp_metrics.cpp.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/height_map.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/geometry/voxel_grid.hpp"

namespace mogras::eval {

/// An object's signed distance in the world: x_world = rotation x_object + translation.
struct PlacedObject {
  const geometry::DistanceField* sdf = nullptr;     ///< object frame; required
  const geometry::MeshPredicates* exact = nullptr;  ///< object frame; optional (grasp_metrics.cpp)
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
  body::Side side = body::Side::right;
};

struct GraspMetrics {
  double scene_penetration = 0.0;  ///< fraction [0, 1] of body vertices in occupied voxels
  std::size_t scene_inside = 0, body_vertices = 0;
  double floor_penetration = 0.0;  ///< fraction [0, 1] of foot vertices below z = 0
  std::size_t feet_below = 0, foot_vertices = 0;
  /// fraction [0, 1] of the same foot vertices below the local floor surface z < h(x, y)
  double surface_penetration = 0.0;
  std::size_t surface_below = 0;
  double surface_depth = 0.0;    ///< m (>= 0): deepest of them below the surface, max (h - z)
  double hand_mean_depth = 0.0;  ///< m (>= 0)
  double hand_max_depth = 0.0;   ///< m (>= 0)
  std::size_t hand_inside = 0;   ///< hand vertices with phi < 0
  std::array<double, 5> fingertip_distance{};  ///< m, by body::Finger
  std::array<bool, 5> fingertip_contact{};
  int fingertips_in_contact = 0;
  double palm_distance = 0.0;  ///< m
  bool palm_contact = false;
  std::array<double, 2> foot_height{};          ///< m, [Side]
  double feet_height = 0.0;                     ///< m
  std::array<double, 2> foot_surface_height{};  ///< m, [Side], min over the sole of z - h(x, y)
  double feet_surface_height = 0.0;             ///< m, max_s |foot_surface_height[s]|
  std::vector<std::uint32_t> object_contact, floor_contact;
};

/// All metrics of one posed body. occupancy may be null (no scene: scene_penetration 0).
/// floor_surface (the scene's local floor, scene/floor_surface.hpp) may be null or empty: the
/// plane z = 0 (the surface metrics then equal the plane ones).
GraspMetrics grasp_metrics(const body::RowMatX3d& vertices, const body::VertexGroups& groups,
                           const PlacedObject& object, const geometry::VoxelGrid* occupancy,
                           const MetricOptions& options = {},
                           const geometry::HeightMap* floor_surface = nullptr);

/// The floor-surface part of GraspMetrics (the same definitions): surface_penetration,
/// surface_below, surface_depth over groups.feet_lower_legs (groups.soles with soles_only) of
/// both sides, foot_surface_height and feet_surface_height over groups.soles.
struct FloorSurfaceMetrics {
  double surface_penetration = 0.0, surface_depth = 0.0;
  std::size_t surface_below = 0, foot_vertices = 0;
  std::array<double, 2> foot_surface_height{};
  double feet_surface_height = 0.0;
};
FloorSurfaceMetrics floor_surface_metrics(const body::RowMatX3d& vertices,
                                          const body::VertexGroups& groups,
                                          const geometry::HeightMap* floor_surface,
                                          bool soles_only = false);

/// Every floor figure of one body from one height look-up per foot and lower-leg vertex (the
/// benchmark's per-sample floor terms): equal to the separate computations, to the bit.
struct FloorFigures {
  FloorSurfaceMetrics surface;  ///< floor_surface_metrics(vertices, groups, floor_surface)
  std::size_t plane_below = 0;  ///< feet_lower_legs vertices of both sides with z < 0
  std::size_t feet = 0;         ///< feet_lower_legs vertices of both sides (with repeats)
  /// frame_contacts' floor labels at `band`: feet_lower_legs vertices with z - h(x, y) <= band,
  /// ascending, once each.
  std::vector<std::uint32_t> labels;
};
FloorFigures floor_figures(const body::RowMatX3d& vertices, const body::VertexGroups& groups,
                           const geometry::HeightMap* floor_surface, double band);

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
