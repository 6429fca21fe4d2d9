#pragma once
// Exact triangle voxelisation: a voxel is occupied iff the (closed) triangle intersects the
// closed voxel box, decided by the separating-axis test (the 13 axes of Akenine-Moller's
// triangle-box overlap test: 3 box normals, the triangle normal, 9 edge x box-axis cross
// products). Touching counts as overlap. Vertices are mapped to voxel units, (v - origin) / h,
// in double, and voxel (i, j, k) is the box [i, i+1] x [j, j+1] x [k, k+1] there.
// See docs/scenes.md, "Collision fields".
#include <cstddef>
#include <span>

#include "mogras/core/types.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/geometry/voxel_grid.hpp"

namespace mogras::geometry {

/// Does the closed triangle (a, b, c) intersect the closed box center +- half? Degenerate
/// triangles (segments, points) are handled: the test is exact for them too.
bool triangle_box_overlap(const Vec3d& center, const Vec3d& half, const Vec3d& a, const Vec3d& b,
                          const Vec3d& c);

/// Marks (sets to occupied, never clears) every voxel of `grid` that a face intersects; faces
/// outside the grid are clipped. Each face visits only the voxels of its bounding box, column
/// by column (each column's candidate k range comes from clipping the triangle to the column).
/// OpenMP over faces; voxels are set with relaxed atomic byte stores, so the result is
/// identical for any thread count. Returns the number of voxels tested with the SAT test.
/// Throws mogras::Error if a face index is out of range.
std::size_t rasterize_triangles(std::span<const Vec3f> vertices, std::span<const Face> faces,
                                VoxelGrid& grid);
inline std::size_t rasterize_triangles(const TriMesh& mesh, VoxelGrid& grid) {
  return rasterize_triangles(mesh.vertices, mesh.faces, grid);
}

/// Reference: every voxel of the grid against every face with triangle_box_overlap, serial.
/// For small grids in tests.
void rasterize_triangles_ref(std::span<const Vec3f> vertices, std::span<const Face> faces,
                             VoxelGrid& grid);

}  // namespace mogras::geometry
