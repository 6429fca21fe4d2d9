#pragma once
// Human-scene penetration measured so that it cannot be won by knowing the grid: the fraction
// of body vertices in occupied voxels of the scene on the dataset's grid, on 8 grids shifted by
// fixed sub-voxel offsets, on a grid of half the voxel size, and exactly (no grid), with the
// exact penetration depth of the vertices inside. Every figure uses the paper's column fill
// (the space below an occupied voxel counts as occupied). The rules in full at
// ScenePenetrationField; docs/evaluation.md, "Scene penetration".
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "mogras/core/types.hpp"
#include "mogras/geometry/large_buffer.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/geometry/ray_caster.hpp"

namespace mogras::eval {

/// The offsets of the shifted grids, in voxels, x y z: every combination of 0 and 1/2 per
/// axis; offset 0 is the dataset's own lattice.
inline constexpr int kGridOffsets = 8;
std::array<double, 3> grid_offset(int k);

/// The dataset's voxel lattice (scene::CollisionFields::occupancy: origin, voxel size, dims).
struct Lattice {
  Vec3d origin = Vec3d::Zero();
  double voxel_size = 0.02;  ///< m
  std::array<int, 3> dims{0, 0, 0};
};

/// The scene penetration of one posed body.
struct ScenePenetration {
  std::size_t vertices = 0;
  /// Vertices in occupied voxels of the shifted grid k (offset grid_offset(k)), and fractions.
  std::array<std::size_t, kGridOffsets> offset_inside{};
  std::array<double, kGridOffsets> offset_fraction{};
  double offset_mean = 0.0;   ///< mean of offset_fraction
  double offset_worst = 0.0;  ///< max of offset_fraction
  std::size_t fine_inside = 0;
  double fine_fraction = 0.0;  ///< on the grid of half the voxel size (lattice origin)
  std::size_t exact_inside = 0;
  double exact_fraction = 0.0;    ///< below an obstacle face (no grid; the limit of finer grids)
  double exact_max_depth = 0.0;   ///< m: the deepest of them, distance to the obstacle surface
  double exact_mean_depth = 0.0;  ///< m: their mean (0 when none is inside)
};

/// The obstacle surfaces of one scene (the faces the dataset's occupancy grid is rasterised
/// from, scene::is_collision_face) on the dataset's lattice, ready for many bodies.
///
/// Rules. Let h be the lattice's voxel size and L = [origin, origin + dims h] the dataset
/// grid's box; points outside L are free in every figure (as in the dataset's grid).
/// - A voxel of a grid is occupied iff an obstacle face meets the closed voxel box
///   (geometry/rasterize.hpp) or meets one above it in its column (column fill).
/// - Shifted grid k: voxel size h, origin `origin - grid_offset(k) h`, dims + 1 voxels per axis
///   (so it covers L); offset 0 is the dataset's lattice, its voxels those of the dataset's
///   column-filled grid.
/// - Fine grid: voxel size h / 2, origin `origin - h / 2` (nested in every shifted grid).
/// - Exact: a vertex is inside iff it lies in L and the vertical segment from it up to L's top
///   meets a face (the column fill without a grid); its depth is the distance to the nearest
///   point of any face.
///
/// Implementation: the fine grid restricted in x and y to `region` (every queried vertex must
/// lie in it or outside L), kept as the top of each column (the column fill makes a column's
/// occupied fine voxels those at or below its highest rasterised one). Every shifted voxel is
/// the union of 8 fine voxels, so a shifted voxel is occupied iff one of its 4 fine columns
/// reaches its bottom level. A vertex above the tops of the 3 x 3 columns around it (by more
/// than a level) is free in every figure: one look-up per vertex; only vertices near the
/// surfaces are looked at further (the exact test by a ray, Embree, only for vertices in an
/// occupied fine voxel). A map of tiles of 8 x 8 columns (small enough for the L1 cache) finds
/// most free vertices before any per-column look-up.
class ScenePenetrationField {
 public:
  /// `region`: the x-y box the queried points lie in (may exceed L; an empty box: all of L). Throws
  /// mogras::Error on a bad mesh or lattice.
  ScenePenetrationField(const geometry::TriMesh& obstacles, const Lattice& lattice,
                        const Box3d& region = Box3d{});

  /// All figures for one body (float vertices, as the occupancy lookups of the run).
  /// Throws mogras::Error for a vertex inside L but outside the region. `order` (optional):
  /// every vertex index once, in runs of `chunk` that lie close together (the body's
  /// VertexGroups::spatial); a run whose bounding box is above every tile it covers is known
  /// free without looking at its vertices. The figures are the same with or without it, to
  /// the bit.
  ScenePenetration measure(std::span<const Vec3f> vertices,
                           std::span<const std::uint32_t> order = {}, std::size_t chunk = 64) const;

  const Lattice& lattice() const { return lattice_; }
  /// The fine voxels the field covers (its columns times the fine levels).
  std::size_t half_voxels() const { return top_.size() * static_cast<std::size_t>(fine_dims_[2]); }

 private:
  Lattice lattice_;
  // The fine lattice: fine voxel (a, b, c) spans fine_origin_ + h/2 [a, a+1] x ..., a in
  // [0, 2 dims + 2); stored for a in [a0_, a0_ + na_), b in [b0_, b0_ + nb_), every c.
  Vec3d fine_origin_ = Vec3d::Zero();
  std::array<long, 3> fine_dims_{0, 0, 0};
  long a0_ = 0, b0_ = 0, na_ = 0, nb_ = 0;
  // Per stored fine column (a - a0_) + na_ (b - b0_): the highest occupied fine level (-1:
  // none; the column fill makes every level below it occupied), and 1 + the highest of the
  // column and its 8 horizontal neighbours (a point above it is free in every figure).
  // safe_top_: 1 + the highest near_top_ of the column and its 8 neighbours (a point whose
  // indices, each off by at most one, put it above this is free in every figure).
  std::vector<std::int32_t> top_, near_top_, safe_top_;
  // quad_top_: the highest top_ of the 2 x 2 columns from (a, b) to (a + 1, b + 1) (the fine
  // columns of a shifted voxel whose first one is (a, b)); tile_top_: the highest safe_top_ of
  // each tile of kTile x kTile stored columns, tile (a - a0_) / kTile + nta_ (b - b0_) / kTile.
  static constexpr long kTileShift = 3, kTile = 1L << kTileShift;
  long nta_ = 0;
  std::vector<std::int32_t> quad_top_, tile_top_;
  std::unique_ptr<geometry::RayCaster> caster_;
};

/// Reference for the tests: every figure by definition, each shifted and the fine grid
/// rasterised on its own (geometry::rasterize_triangles_ref, column fill), the exact test by
/// a ray per vertex and the depth by brute force over the faces. Slow; small meshes only.
ScenePenetration scene_penetration_ref(const geometry::TriMesh& obstacles, const Lattice& lattice,
                                       std::span<const Vec3f> vertices);

}  // namespace mogras::eval
