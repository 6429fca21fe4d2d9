#pragma once
// Augmented grasp pelvis positions (the MOGRAS paper's appendix A): for one object on one
// receptacle and the pelvis of its grasp, more pelvis positions from which the object can be
// grasped. Points sampled uniformly in a ball around the object are filtered in order (not over
// the receptacle, a plausible height above the floor, in a band around the grasp's pelvis
// height, a collision-free standing-room cuboid), and up to `keep` spread-out survivors are
// chosen by farthest-point sampling; each faces the object's centre. The rules in full at
// augment_pelvis_positions; docs/dataset.md, "Augmented grasp positions". Z-up (the paper's
// data is y-up).
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mogras/core/rng.hpp"
#include "mogras/core/types.hpp"
#include "mogras/geometry/height_map.hpp"
#include "mogras/geometry/voxel_grid.hpp"
#include "mogras/motion/receptacle_footprint.hpp"

namespace mogras::motion {

struct AugmentationOptions {
  /// The dataset stage runs only when enabled (augment_pelvis_positions does not read it).
  bool enabled = true;
  std::int64_t samples = 5000;  ///< points drawn in the ball
  double radius = 1.0;          ///< m, ball around the object's centre
  std::int64_t keep = 10;       ///< spread-out survivors kept
  /// m: a point is kept when |z - z_pelvis| <= height_band (the paper's "fixed range")
  double height_band = 0.1;
  /// m: the point's height above the local floor, z - h(x, y), must lie in this range
  double min_floor_height = 0.3, max_floor_height = 1.3;
  /// a point must lie over a known sample of the floor surface (when the scene has one), so
  /// points outside the room (behind a wall, where the grid reads free) are dropped
  bool require_floor = true;
  std::array<double, 2> cuboid = {0.4, 0.4};  ///< m, x and y size of the standing-room cuboid
  double floor_clearance = 0.05;              ///< m, the cuboid's bottom above the local floor
  double head_room = 0.8;                     ///< m, the cuboid's top above the point
  /// The dataset stage synthesises a grasp from every kept position (one synthesis per point;
  /// augment_pelvis_positions does not read it).
  bool verify = false;
};

/// Throws ConfigError naming the first bad option: samples in [1, 1e6], radius in (0, 5] m,
/// keep in [1, 1000], height_band in [0, 2] m, 0 <= min_floor_height <= max_floor_height <= 5 m,
/// cuboid sizes in (0, 3] m, floor_clearance in [0, 1] m, head_room in (0, 3] m.
void validate(const AugmentationOptions& options);

/// What the filters see of the scene and the grasp.
struct AugmentationInput {
  Vec3d object_centre = Vec3d::Zero();  ///< m, centre of the placed object's bounding box
  Vec3d pelvis = Vec3d::Zero();         ///< m, pelvis joint of the grasp pose
  const ReceptacleFootprint* footprint = nullptr;  ///< the object's receptacle (null: none)
  const geometry::VoxelGrid* occupancy = nullptr;  ///< column-filled occupancy (null: free)
  /// The floor the body stands on (null or empty: the plane z = 0).
  const geometry::HeightMap* floor = nullptr;
  /// The measured floor surface for require_floor (null or empty: no check).
  const geometry::HeightMap* floor_coverage = nullptr;
};

/// Points left after each filter, in order.
struct AugmentationCounts {
  std::int64_t sampled = 0;               ///< drawn in the ball
  std::int64_t not_above_receptacle = 0;  ///< outside the receptacle's footprint
  std::int64_t near_floor = 0;            ///< floor height in range (and over a known floor)
  std::int64_t in_band = 0;               ///< within height_band of the pelvis height
  std::int64_t collision_free = 0;        ///< standing-room cuboid free
  std::int64_t kept = 0;                  ///< chosen (min(keep, collision_free))
};

struct AugmentedPosition {
  Vec3d position = Vec3d::Zero();  ///< m, the new pelvis position
  /// rad about +Z from +X: atan2 of the horizontal direction from the position to the object
  double yaw = 0;
  std::int64_t sample = 0;  ///< index of the point among the samples drawn
};

struct AugmentationResult {
  AugmentationCounts counts;
  std::vector<AugmentedPosition> positions;  ///< in the order farthest-point sampling chose
};

/// Is (x, y) over the footprint (inside or on a closed triangle of it)?
bool over_footprint(const ReceptacleFootprint& footprint, const Vec2d& p);

/// The standing-room cuboid of a point p over a floor at height floor_h: x-y square
/// options.cuboid centred on p (axis-aligned), z from floor_h + floor_clearance to
/// p.z + head_room.
Box3d standing_cuboid(const Vec3d& p, double floor_h, const AugmentationOptions& options);

/// Does the box meet an occupied voxel? Exact: every voxel whose open interior meets the open
/// box, i.e. voxel (i, j, k) with o + h i < hi and o + h (i + 1) > lo on each axis, is read
/// (voxels outside the grid read as outside_occupied()). An empty box meets nothing.
bool box_occupied(const geometry::VoxelGrid& grid, const Box3d& box);

/// Farthest-point order: the point nearest to `start` first, then repeatedly the point whose
/// distance to the chosen ones is largest; ties by lower index. Returns up to `count` indices.
std::vector<int> farthest_point_order(std::span<const Vec3d> points, const Vec3d& start, int count);

/// The augmentation. Rules:
/// 1. Sampling: `samples` points uniform in the ball of `radius` about object_centre (rejection
///    from the enclosing cube, three uniforms of `rng` per try).
/// 2. Receptacle: points whose (x, y) lie over the receptacle's footprint (the projections of
///    its top-surface faces; over_footprint) are dropped, at any height.
/// 3. Floor: h = floor height at (x, y); points with z - h outside [min_floor_height,
///    max_floor_height] are dropped, and with require_floor those over no known sample of
///    floor_coverage (HeightMap::known false) when floor_coverage is non-empty.
/// 4. Band: points with |z - pelvis.z| > height_band are dropped.
/// 5. Collision: points whose standing_cuboid(p, h) meets an occupied voxel (box_occupied)
///    are dropped.
/// 6. Choice: farthest_point_order from the grasp pelvis, up to `keep` points; each faces the
///    object: yaw = atan2(c.y - p.y, c.x - p.x).
/// Serial and deterministic given the stream.
AugmentationResult augment_pelvis_positions(const AugmentationInput& input,
                                            const AugmentationOptions& options, Rng& rng);

}  // namespace mogras::motion
