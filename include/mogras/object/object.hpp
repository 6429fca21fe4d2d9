#pragma once
// A graspable object: a closed triangle mesh in its own frame, with a precomputed signed
// distance field (SDF) for hand-object contact and penetration.
//
// Object frame (make_object): metres, +Z up; the base (lowest vertex) at z = 0; the bounding
// box centred on x = y = 0. `source_to_object` maps the input mesh's coordinates (after any
// rotation to the rest orientation and any rescale) to this frame.
//
// Mesh repair (ObjectOptions::fill_holes, default on): the boundary loops of an open mesh (a
// scanned bunny's holes at the bottom) are closed by fans from each loop's centroid, so the
// object is a closed surface and "inside" is meaningful. The repaired mesh is the object's
// mesh. A mesh that is still not closed, manifold and consistently oriented after that (or
// with fill_holes off) keeps its faces as they are and gets its SDF sign by ray parity.
//
// SDF (signed_distance_field): values at voxel centres (geometry::DistanceField convention:
// trilinear, gradient of the interpolant, negative inside), grid = the mesh bounds grown by
// `sdf_padding` on every side (centred), voxel size `sdf_voxel_size`.
// - Watertight meshes (closed, manifold, oriented): every face is scattered over the voxel
//   centres within `exact_band` (at least 2 voxels) of its bounding box, each centre keeping
//   its exact closest face (point-triangle distance in double; ties to the lower face index),
//   so every centre within the band of the surface holds its exact distance. Centres beyond
//   the band take the closest of their axis neighbours' faces and the exact distance to it
//   (forward and backward passes along x, y, z, twice): distances to real faces, never below
//   the true distance, measured within 2.5 % of it. Sign: the angle-weighted pseudonormal of
//   the closest feature (face, edge or vertex) in the band (Baerentzen & Aanaes 2005; exact for
//   closed manifold meshes), flood fill from the band beyond it (neighbouring centres both
//   farther than h / 2 from the surface lie on the same side). OpenMP; the result does not
//   depend on the thread count.
// - Other meshes: exact unsigned distance at every centre (CGAL AABB tree), sign by ray parity
//   through Embree, majority over `sign_rays` fixed spread directions (odd; robust to small
//   holes: most rays leave through closed parts). Much slower.
// Error of the interpolated field against the exact signed distance: a 1-Lipschitz function
// interpolated trilinearly from exact centre values errs by at most h * sqrt(3) / 2 (tested);
// near smooth surfaces it is the curvature term, about h^2 / (8 R) per axis; it is largest on
// the medial axis (inside thin walls, at concave creases). Measured at h = 2 mm
// (tests/unit/object/test_object.cpp, docs/objects.md): 0.15 mm within 5 mm of a 3.5 cm
// sphere; for a mug with a 5 mm wall 0.5 mm outside and 1 mm inside the wall.
#include <cstddef>
#include <string>

#include "mogras/core/types.hpp"
#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/mesh.hpp"

namespace mogras::object {

struct ObjectOptions {
  double sdf_voxel_size = 0.002;  ///< m
  double sdf_padding = 0.03;      ///< m around the mesh bounds
  bool fill_holes = true;         ///< close boundary loops by fans (see above)
  double exact_band = 0.006;      ///< m: exact distances within this band (at least 2 voxels)
  int sign_rays = 9;              ///< open meshes: ray-parity majority over this many rays (odd)
  std::size_t max_sdf_voxels = 64'000'000;  ///< refuse larger grids (memory guard)
};

/// Throws ConfigError naming the first bad option: sdf_voxel_size > 0, sdf_padding >= 0,
/// sign_rays odd and >= 1.
void validate(const ObjectOptions& options);

/// Mesh diagnostics (geometry::EdgeStats and MeshPredicates of the object's final mesh).
struct MeshCheck {
  std::size_t input_border_edges = 0;  ///< before repair
  std::size_t holes_filled = 0;        ///< boundary loops closed by fans
  std::size_t border_edges = 0, nonmanifold_edges = 0, misoriented_edges = 0;
  std::size_t degenerate_faces = 0;
  bool watertight = false;  ///< closed, manifold and consistently oriented (after repair)
  bool outward = false;     ///< watertight with a positive enclosed volume
};

/// How the SDF's sign was decided.
enum class SignMethod { pseudonormal, ray_parity };

struct SdfStats {
  SignMethod sign = SignMethod::pseudonormal;
  std::size_t voxels = 0;
  double seconds = 0.0;
};

struct Object {
  std::string id;                  ///< e.g. "mug" or the file stem
  std::string source;              ///< file it came from, or "builtin"
  std::string category;            ///< e.g. "mug"; the file stem for loaded meshes
  geometry::TriMesh mesh;          ///< object frame (above)
  Box3d bounds;                    ///< of mesh.vertices
  double volume = 0.0;             ///< m^3, enclosed volume (0 unless watertight)
  Vec3d centroid = Vec3d::Zero();  ///< centre of mass at uniform density (watertight), else
                                   ///< the bounds centre
  double surface_area = 0.0;       ///< m^2
  MeshCheck check;
  Mat4d source_to_object = Mat4d::Identity();
  geometry::DistanceField sdf;
  SdfStats sdf_stats;

  /// Largest of the bounding-box extents, m.
  double max_extent() const { return bounds.size().maxCoeff(); }
};

/// Closes the boundary loops of `mesh` by fans from each loop's centroid (new vertex per
/// loop). Loops are traced along border edges (edges used once); a border vertex with more
/// than one outgoing border edge makes the loops ambiguous: nothing is filled then and -1 is
/// returned. Returns the number of loops filled.
int fill_holes(geometry::TriMesh& mesh);

/// The SDF of `mesh` as documented above. Throws ConfigError for a non-positive voxel size or
/// padding < 0 or a grid above max_sdf_voxels, and Error for a mesh without faces.
geometry::DistanceField signed_distance_field(const geometry::TriMesh& mesh,
                                              const ObjectOptions& options,
                                              SdfStats* stats = nullptr);

/// Builds an Object from a mesh in metres whose +Z is up: repairs it (fill_holes), moves it
/// to the object frame, measures it and computes its SDF. `pre_transform` (applied first) is
/// recorded in source_to_object. Throws InputError naming `source` for a mesh without faces
/// or with bad indices / non-finite coordinates.
Object make_object(geometry::TriMesh mesh, std::string id, std::string source, std::string category,
                   const ObjectOptions& options = {},
                   const Mat4d& pre_transform = Mat4d::Identity());

}  // namespace mogras::object
