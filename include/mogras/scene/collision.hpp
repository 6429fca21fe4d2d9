#pragma once
// Collision fields of a scene: an occupancy grid of everything the body must not enter, and
// its signed distance field for smooth penalties. The rules (occupied faces, grid extent,
// column fill, SDF) are listed at build_collision_fields.
// See docs/scenes.md, "Collision fields".
#include <cstddef>

#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/height_map.hpp"
#include "mogras/geometry/voxel_grid.hpp"
#include "mogras/scene/floor_surface.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::scene {

struct CollisionOptions {
  double voxel_size = 0.02;  ///< m
  double padding = 0.1;      ///< m, around the scene's bounding box (and below the floor)
  bool column_fill = true;
  bool signed_distance = true;
  std::size_t max_voxels = 400'000'000;  ///< refuse larger grids (memory guard)
  /// Unlabelled vertices (label 0) count as solid, so an unlabelled part of a chair or table
  /// (a fifth of a ScanNet scan is unlabelled) is an obstacle; except a face at floor level
  /// (every vertex at most unlabelled_floor_band above z = 0 and |n_z| >= 0.5): unlabelled
  /// floor patches, rugs and cables stay walkable; and a face entirely above
  /// unlabelled_max_height (an unlabelled patch of ceiling would otherwise fill its whole
  /// column down to the floor). false: only labelled obstacles.
  bool unlabelled_obstacles = true;
  double unlabelled_floor_band = 0.05;  ///< m
  double unlabelled_max_height = 2.0;   ///< m
  FloorSurfaceOptions floor_surface;    ///< the floor height map (scene/floor_surface.hpp)
};

struct CollisionFields {
  geometry::VoxelGrid occupancy;
  geometry::DistanceField sdf;      ///< empty unless options.signed_distance
  std::size_t occupied_faces = 0;   ///< faces rasterised
  std::size_t surface_voxels = 0;   ///< occupied voxels before the column fill
  std::size_t occupied_voxels = 0;  ///< occupied voxels of `occupancy`
  double occupied_fraction = 0.0;   ///< occupied_voxels / voxel count
  double floor_z = 0.0;             ///< m, see the grid rule at build_collision_fields
  /// The local floor surface (build_floor_surface with options.floor_surface): the floor
  /// height feet rest on; empty = the plane z = 0.
  geometry::HeightMap floor_surface;
  /// floor_surface.placement: grasps, alignment and the infill rest on floor_surface; false
  /// (an ablation): on the plane z = 0, the metrics still on floor_surface.
  bool floor_placement = true;
  double floor_surface_seconds = 0.0;
  /// The floor the body is placed on: floor_surface, or the plane (an empty map).
  const geometry::HeightMap& placement_floor() const {
    static const geometry::HeightMap plane;
    return floor_placement ? floor_surface : plane;
  }
  double rasterize_seconds = 0.0, column_fill_seconds = 0.0, sdf_seconds = 0.0;
  double build_seconds = 0.0;  ///< total wall time
};

/// Throws ConfigError "collision fields option <key> = <value>: expected <what>" unless
/// voxel_size > 0 and padding >= 0 (both finite), plus validate(floor_surface). The grid-size guard
/// (max_voxels) depends on the scene and is checked by build_collision_fields.
void validate(const CollisionOptions& options);

/// The face rule (build_collision_fields). `scene.labels` must have one label per vertex.
bool is_collision_face(const Scene& scene, std::size_t face, const CollisionOptions& options = {});

/// Builds the fields. Throws mogras::InputError (naming the scene) for a mesh without faces,
/// bad face indices, non-finite vertices or a label count that differs from the vertex count,
/// and mogras::ConfigError for a non-positive voxel size, a negative padding or a grid above
/// max_voxels.
/// Rules:
/// - Occupied faces: a face is occupied if at least two of its three vertices are solid: a
///   label with is_collision_occupied (everything but floor, floor mat, ceiling and unlabeled)
///   or, with unlabelled_obstacles, unlabeled - i.e. the majority label class of the face
///   decides - except, for a face occupied only thanks to unlabelled vertices, when it lies at
///   floor level (all three vertices at z <= unlabelled_floor_band, |n_z| >= 0.5) or above
///   head height (all three above unlabelled_max_height). Their triangles
///   are rasterised exactly (geometry/rasterize.hpp): a voxel is occupied iff an occupied face
///   meets it.
/// - Grid: voxel size `voxel_size`, covering the bounding box of all scene vertices grown by
///   `padding` in x, y and at the top; the bottom is floor_z - padding, floor_z = the lowest
///   floor / floor-mat vertex (the lowest vertex when the scene has no floor label). Geometry
///   below the bottom is clipped. Outside the grid reads as free.
/// - Column fill (default on): every voxel below an occupied voxel is occupied (space under a
///   table top is unreachable for the body).
/// - SDF (when signed_distance): geometry/distance_field.hpp of the final occupancy; positive
///   outside, negative inside, metres, half-voxel convention documented there. When off, `sdf`
///   is empty.
/// - Floor surface: build_floor_surface(scene, floor_surface) (scene/floor_surface.hpp), the
///   local floor height the feet rest on (grasp, alignment, infill, metrics).
CollisionFields build_collision_fields(const Scene& scene, const CollisionOptions& options = {});

}  // namespace mogras::scene
