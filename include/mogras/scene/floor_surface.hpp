#pragma once
// The local floor surface of a (floor-refined, floor at z = 0) scene as a height map
// (geometry/height_map.hpp): the one floor height that grasps, walk alignment, the infill and
// the metrics rest the feet on. Rules at floor_surface_from_faces below; docs/scenes.md,
// "Floor surface".
#include <cstddef>

#include "mogras/geometry/height_map.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::scene {

struct FloorSurfaceOptions {
  bool enabled = true;        ///< false: the plane z = 0 (an empty map, the old behaviour)
  double cell_size = 0.02;    ///< m, sample spacing
  double max_abs_z = 0.1;     ///< m: floor faces with a vertex farther from z = 0 are ignored
  double min_normal_z = 0.5;  ///< |n_z| of a floor face (steeper faces are ignored)
  double fill_radius = 0.3;   ///< m: holes filled from measured samples up to this distance
  /// false (an ablation, the behaviour before): grasps, alignment and the infill rest on the
  /// plane z = 0; the metrics still use the surface
  bool placement = true;
};

/// Throws ConfigError naming the first bad option: cell_size in (0, 0.5], max_abs_z and
/// fill_radius >= 0, min_normal_z in [0, 1].
void validate(const FloorSurfaceOptions& options);

/// Is face `face` a floor face: at least two of its three vertices labelled floor or floor mat
/// (scene::is_floor), unit normal with |n_z| >= min_normal_z, all three vertices within
/// max_abs_z of z = 0.
bool is_floor_surface_face(const Scene& scene, std::size_t face, const FloorSurfaceOptions& o);

/// The floor surface:
/// - Grid: cell_size samples at cell centres over the x-y bounding box of the floor faces grown
///   by fill_radius; an empty map when there is no floor face (or !enabled).
/// - Measured sample: the highest point of the floor faces above the sample point, i.e. the
///   maximum over floor faces whose closed x-y projection contains it of the face's plane
///   there (floor-labelled clutter tops count: a 5 cm box is a 5 cm step of the surface).
/// - Holes: filled in passes of one cell, ceil(fill_radius / cell_size) passes at most; in a
///   pass every unknown sample with a known 8-neighbour (known before the pass) takes the mean
///   of those neighbours. Samples still unknown stay NaN (the map's fallback height 0).
/// Deterministic (serial, face order does not matter: max). Throws InputError when the label
/// count differs from the vertex count.
geometry::HeightMap build_floor_surface(const Scene& scene,
                                        const FloorSurfaceOptions& options = {});

/// Brute force for tests: the highest floor face above (x, y) (NaN when none covers it).
double floor_surface_height_ref(const Scene& scene, double x, double y,
                                const FloorSurfaceOptions& options = {});

}  // namespace mogras::scene
