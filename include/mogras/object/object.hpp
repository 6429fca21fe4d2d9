#pragma once
// A graspable object: a closed triangle mesh in its own frame (metres, +Z up, base at z = 0,
// centred on x = y = 0), repaired (holes filled), with a precomputed signed distance field for
// hand-object contact and penetration and exact distances near the surface.
// Details: docs/objects.md; the rules in full at the top of object/object.cpp.
#include <cstddef>
#include <string>

#include "mogras/core/types.hpp"
#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/mesh.hpp"

namespace mogras::object {

struct ObjectOptions {
  double sdf_voxel_size = 0.002;  ///< m
  double sdf_padding = 0.03;      ///< m around the mesh bounds
  bool fill_holes = true;         ///< close boundary loops by fans (object.cpp)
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
  geometry::TriMesh mesh;          ///< object frame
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

/// The SDF of `mesh` (rules in object/object.cpp). Throws ConfigError for a non-positive voxel size
/// or padding < 0 or a grid above max_sdf_voxels, and Error for a mesh without faces.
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
