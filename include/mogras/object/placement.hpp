#pragma once
// Placing an object on a receptacle, within reach of the walk's end: candidate points on the
// receptacle, area-weighted; those within reach tried in random order with a random yaw; a
// pose is accepted when support rays through the object's footprint all land on the
// receptacle (or the same furniture), nothing encloses it, and no clutter is closer than
// clutter_clearance. Deterministic for a seed.
// Details: docs/objects.md; the rules (1-6, cited below) in full at the top of
// object/placement.cpp.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "mogras/core/rng.hpp"
#include "mogras/core/types.hpp"
#include "mogras/object/object.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/receptacles.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::object {

struct PlacementOptions {
  double reach_radius = 0.8;         ///< m in x-y from the reach centre
  double sample_spacing = 0.02;      ///< m: candidate point density (1 / spacing^2)
  std::size_t max_samples = 20000;   ///< candidate points per receptacle at most
  int max_candidates = 200;          ///< tried at most
  bool random_yaw = true;            ///< else yaw = 0
  double base_height = 0.005;        ///< m: object vertices this close to z = 0 form the base
  double footprint_spacing = 0.01;   ///< m: support rays inside the footprint
  double edge_margin = 0.01;         ///< m: footprint kept this far inside the receptacle
  double ray_start_above = 0.01;     ///< m above the object's top (rule 4)
  double support_tolerance = 0.003;  ///< m: see rules 4 and 5
  double support_band = 0.02;        ///< m: same-object support faces, rule 4
  double enclosure_check = 0.5;      ///< m: upward rays, rule 4
  bool avoid_clutter = true;
  double clutter_clearance = 0.0;         ///< m: minimum distance from other scene surfaces
  double clutter_sample_spacing = 0.005;  ///< m
  bool use_occupancy = false;      ///< off by default: column fill occupies the space under shelves
  double occupancy_ignore = 0.05;  ///< m above the base plane (voxels of the support)
};

/// Throws ConfigError naming the first bad option: reach_radius, sample_spacing,
/// footprint_spacing, ray_start_above, clutter_sample_spacing > 0; base_height, edge_margin,
/// support_tolerance, support_band, enclosure_check, occupancy_ignore >= 0; max_samples,
/// max_candidates >= 1; clutter_clearance finite.
void validate(const PlacementOptions& options);

/// Why candidates were rejected (counts).
struct PlacementRejections {
  int off_surface = 0;     ///< a footprint ray missed the receptacle (edge, hole, margin)
  int on_clutter = 0;      ///< a footprint ray hit another face first (clutter on the surface)
  int inside_clutter = 0;  ///< a surface above the footprint seen from inside (rule 4)
  int collision = 0;       ///< scene surface samples inside the object
  int occupancy = 0;       ///< object samples in occupied voxels
};

struct PlacementResult {
  bool placed = false;
  Mat4d pose = Mat4d::Identity();     ///< object frame -> world: translation * Rz(yaw)
  double yaw = 0.0;                   ///< rad
  Vec3d translation = Vec3d::Zero();  ///< of the object frame origin (base centre), m
  double support_height = 0.0;        ///< = translation.z(), m
  double gap = 0.0;                   ///< m, rule 6
  double penetration = 0.0;           ///< m, rule 6
  double reach_distance = 0.0;        ///< x-y distance from the reach centre, m
  std::size_t samples = 0;            ///< candidate points drawn on the receptacle
  std::size_t in_reach = 0;           ///< of those, within reach
  int tried = 0;
  PlacementRejections rejected;
};

/// The scene-side structures placement needs, built once per scene: an Embree ray caster of
/// the scene mesh and an x-y bucket grid of its faces. Keeps references to `scene` and
/// `fields` (may be null: no occupancy check), which must outlive it.
class PlacementScene {
 public:
  PlacementScene(const scene::Scene& scene, const scene::CollisionFields* fields);
  ~PlacementScene();
  PlacementScene(PlacementScene&&) noexcept;
  PlacementScene& operator=(PlacementScene&&) noexcept;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Rules 1-6 (object/placement.cpp). Throws ConfigError for invalid options and Error for a
/// receptacle without faces or with face indices outside the scene.
PlacementResult place_object(const PlacementScene& scene, const scene::Receptacle& receptacle,
                             const Object& object, const Vec2d& reach_centre, Rng& rng,
                             const PlacementOptions& options = {});

/// The object's mesh moved by `pose` (world coordinates).
geometry::TriMesh placed_mesh(const Object& object, const Mat4d& pose);

}  // namespace mogras::object
