#pragma once
// Placing an object on a receptacle, within reach of the walk's end (METHOD.md step 6).
//
// Rules (place_object):
// 1. Candidate points: `samples` = clamp(area / sample_spacing^2, 1, max_samples) points on
//    the receptacle's faces, area-weighted (face by the cumulative area, uniform barycentrics),
//    drawn from the Rng passed in (so deterministic for a seed).
// 2. Reach: a 2-D KD-tree (nanoflann) over their x-y finds those within `reach_radius` of the
//    reach centre (the pelvis x-y at the end of the aligned walk). They are tried in a random
//    order (Fisher-Yates with the Rng), at most `max_candidates`, each with a yaw drawn
//    uniformly in [0, 2 pi) (or 0 with random_yaw off).
// 3. Footprint: the object's base = its vertices within `base_height` of z = 0 (object frame);
//    the footprint = their 2-D convex hull, sampled at its vertices, on a grid of spacing
//    `footprint_spacing` inside it, and at the hull vertices pushed `edge_margin` outwards
//    (from the hull centroid), and at every base vertex. Each sample inside the hull carries
//    the object's bottom height there (an upward ray against the object mesh; a base vertex:
//    its own z).
// 4. Support: a ray straight down from `ray_start_above` above the object's top when resting
//    on the receptacle's highest vertex (Embree, against the whole scene mesh) at every
//    footprint sample, so anything in the footprint's columns up to the object's height is hit
//    first. Every ray must first
//    hit a support face: a face of this receptacle, or a face of the same object (its three
//    vertices carry the receptacle's label, and its instance when it has one) whose hit lies
//    within `support_band` of the receptacle's height range (noisy scans leave tilted faces
//    out of the patch). Else the candidate is rejected: "off_surface" when the hit is missing
//    or lower than the receptacle's lowest vertex minus `support_tolerance`, "on_clutter" when
//    it is another face. The object's base is set at the highest support:
//    z = max over samples of (hit z - the object's bottom height there), so no sample sinks and
//    the highest one touches. Enclosure: from each support point a ray goes up for
//    `enclosure_check`; if the first other surface it meets faces up (outward normal z > 0: a
//    clutter top seen from inside a closed object taller than this one) the candidate is
//    rejected ("inside_clutter"). Single-surface scanned boards facing up within that range
//    above the footprint are rejected too (conservative).
// 5. Clutter (avoid_clutter): rejected ("collision") if any sample of the scene's other faces
//    near the object (vertices and a barycentric grid of spacing `clutter_sample_spacing`)
//    lies inside the object grown by `clutter_clearance` (object SDF < clearance), ignoring
//    samples within `support_tolerance` above the base plane (the supporting surface), or, with
//    use_occupancy, if an interior sample of the object (the SDF grid's inside centres, every
//    4th per axis, and its vertices) more than `occupancy_ignore` above the base plane falls in
//    an occupied voxel of the collision occupancy. (Off by default: the collision fields'
//    column fill marks everything under a shelf board or table top as occupied, so objects on
//    lower shelves would always collide; the surface samples alone find every overlap with a
//    surface sampled finely enough.)
// 6. The first candidate passing 3-5 is the placement. Its gap and penetration are measured at
//    the object's base vertices by downward rays: gap = the smallest vertical clearance between
//    a base vertex and the surface below it (>= 0), penetration = the largest depth of a base
//    vertex below the surface (>= 0).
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

/// Rules above. Throws ConfigError for invalid options and Error for a receptacle without
/// faces or with face indices outside the scene.
PlacementResult place_object(const PlacementScene& scene, const scene::Receptacle& receptacle,
                             const Object& object, const Vec2d& reach_centre, Rng& rng,
                             const PlacementOptions& options = {});

/// The object's mesh moved by `pose` (world coordinates).
geometry::TriMesh placed_mesh(const Object& object, const Mat4d& pose);

}  // namespace mogras::object
