#pragma once
// 2-D free-space map of a scene for walk alignment: where a walking body's pelvis may pass,
// built once per scene from the collision occupancy grid and the floor-labelled faces of the
// (floor-refined, floor at z = 0) scene.
// Details: docs/alignment.md; the rules in full at the top of motion/free_space_map.cpp.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mogras/core/types.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::motion {

struct FreeSpaceOptions {
  double min_height = 0.1;          ///< m above the floor: ankle height (bottom of the column)
  double max_height = 1.8;          ///< m above the floor: head height (top of the column)
  double floor_max_abs_z = 0.1;     ///< m: floor faces farther from z = 0 are ignored
  double floor_min_normal_z = 0.5;  ///< |n_z| of a floor face (steeper faces are ignored)
  double floor_close_radius = 0.1;  ///< m: floor holes closed by dilation + erosion; 0 = off
  /// Faces whose vertices are mostly floor, floor mat or unlabelled (0) and that pass the
  /// floor tests are walkable floor (real scans leave a fifth of the floor unlabelled); only
  /// floor-labelled faces give floor heights. Off: floor-labelled faces only.
  bool unlabelled_floor = true;
  /// m: cells without floor (unscanned) within this distance of floor are walkable, without a
  /// height (holes at doors, along walls, at a scan's edge; a larger unscanned region stays
  /// unwalkable beyond this rim); 0 = off.
  double unscanned_floor_radius = 0.2;
  /// Every face that is not a walkable floor face blocks the cells under its part between
  /// min_height and max_height, whatever its label (unlabelled furniture, floor-labelled
  /// clutter and furniture bottoms), in addition to the occupied voxels. Off: voxels only.
  bool mesh_obstacles = true;
};

/// Throws ConfigError naming the first bad option: min_height finite and below max_height,
/// floor_max_abs_z, floor_close_radius and unscanned_floor_radius >= 0 (finite),
/// floor_min_normal_z in [0, 1].
void validate(const FreeSpaceOptions& options);

class FreeSpaceMap {
 public:
  FreeSpaceMap() = default;

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double cell_size() const { return h_; }
  const Vec2d& origin() const { return origin_; }
  bool empty() const { return free_.empty(); }

  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(nx_) * j;
  }
  bool in_map(int i, int j) const { return i >= 0 && j >= 0 && i < nx_ && j < ny_; }
  /// Cell containing (x, y), possibly outside the map.
  void cell_of(double x, double y, int& i, int& j) const {
    i = static_cast<int>(std::floor((x - origin_.x()) * inv_h_));
    j = static_cast<int>(std::floor((y - origin_.y()) * inv_h_));
  }
  Vec2d cell_center(int i, int j) const { return origin_ + h_ * Vec2d(i + 0.5, j + 0.5); }

  bool free(int i, int j) const { return in_map(i, j) && free_[index(i, j)] != 0; }
  bool has_floor(int i, int j) const { return in_map(i, j) && floor_[index(i, j)] != 0; }
  bool blocked(int i, int j) const { return in_map(i, j) && blocked_[index(i, j)] != 0; }
  /// Clearance (m) of the cell containing (x, y); -1 when it is not free or outside.
  float clearance(double x, double y) const {
    int i, j;
    cell_of(x, y, i, j);
    return in_map(i, j) ? clearance_[index(i, j)] : -1.0f;
  }
  /// Measured floor height (m) of the cell containing (x, y); NaN without a measurement
  /// (no floor face, a closed hole, or outside the map).
  float floor_height(double x, double y) const {
    int i, j;
    cell_of(x, y, i, j);
    return in_map(i, j) ? floor_height_[index(i, j)] : std::nanf("");
  }

  const std::vector<std::uint8_t>& free_cells() const { return free_; }
  const std::vector<float>& clearance_cells() const { return clearance_; }
  const std::vector<float>& floor_height_cells() const { return floor_height_; }

  std::size_t floor_cells = 0;         ///< cells with floor after hole closing
  std::size_t filled_cells = 0;        ///< of which filled by the closing
  std::size_t unlabelled_cells = 0;    ///< of which floor only from unlabelled faces
  std::size_t unscanned_cells = 0;     ///< of which unscanned, within unscanned_floor_radius
  std::size_t blocked_cells = 0;       ///< blocked columns
  std::size_t mesh_blocked_cells = 0;  ///< of which blocked only by mesh_obstacles
  std::size_t num_free = 0;            ///< free cells
  double build_seconds = 0;

  friend FreeSpaceMap build_free_space_map(const scene::Scene&, const scene::CollisionFields&,
                                           const FreeSpaceOptions&);

 private:
  Vec2d origin_ = Vec2d::Zero();
  double h_ = 0.02, inv_h_ = 50.0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::uint8_t> floor_, blocked_, free_;
  std::vector<float> clearance_, floor_height_;
};

/// Builds the map (rules in motion/free_space_map.cpp). Throws ConfigError for min_height >=
/// max_height, negative radii or tolerances, and InputError (naming the scene) when the label count
/// differs from the vertex count or the occupancy grid is empty.
FreeSpaceMap build_free_space_map(const scene::Scene& scene, const scene::CollisionFields& fields,
                                  const FreeSpaceOptions& options = {});

/// Does the x-y projection of triangle (a, b, c) meet the closed square [lo, hi]? Exact
/// separating-axis test (2 square axes + 3 edge normals); degenerate triangles included.
bool triangle_square_overlap_2d(const Vec2d& a, const Vec2d& b, const Vec2d& c, const Vec2d& lo,
                                const Vec2d& hi);

}  // namespace mogras::motion
