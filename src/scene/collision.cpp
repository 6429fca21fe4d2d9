#include "mogras/scene/collision.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/geometry/rasterize.hpp"

namespace mogras::scene {

bool is_collision_face(const Scene& scene, std::size_t face, const CollisionOptions& options) {
  const Face& f = scene.mesh.faces[face];
  const int n = int(is_collision_occupied(scene.labels[f[0]])) +
                int(is_collision_occupied(scene.labels[f[1]])) +
                int(is_collision_occupied(scene.labels[f[2]]));
  if (n >= 2) return true;
  if (!options.unlabelled_obstacles) return false;
  const int u = int(scene.labels[f[0]] == nyu40::unlabeled) +
                int(scene.labels[f[1]] == nyu40::unlabeled) +
                int(scene.labels[f[2]] == nyu40::unlabeled);
  if (n + u < 2) return false;
  // Occupied only thanks to unlabelled vertices: not when it lies at floor level.
  const Vec3d a = scene.mesh.vertices[f[0]].cast<double>(),
              b = scene.mesh.vertices[f[1]].cast<double>(),
              c = scene.mesh.vertices[f[2]].cast<double>();
  const double top = options.unlabelled_max_height;
  if (a.z() > top && b.z() > top && c.z() > top) return false;  // a ceiling patch
  const double band = options.unlabelled_floor_band;
  if (a.z() > band || b.z() > band || c.z() > band) return true;
  const Vec3d nrm = (b - a).cross(c - a);
  const double len = nrm.norm();
  return len > 0 && std::abs(nrm.z()) < 0.5 * len;  // steep: a side at floor level
}

namespace {

std::string scene_name(const Scene& s) {
  if (!s.source.empty()) return s.source;
  return s.id.empty() ? std::string("scene") : s.id;
}

/// The scene-dependent checks (the options are checked by validate(CollisionOptions)).
void check_scene(const Scene& scene) {
  const std::string name = scene_name(scene);
  if (scene.mesh.faces.empty()) throw InputError(name, "mesh", "no faces to voxelise");
  scene.mesh.validate(name);
  if (scene.labels.size() != scene.mesh.num_vertices())
    throw InputError(name, "labels",
                     std::to_string(scene.labels.size()) + " labels for " +
                         std::to_string(scene.mesh.num_vertices()) + " vertices");
}

}  // namespace

void validate(const CollisionOptions& o) {
  const OptionCheck check("collision fields");
  check.positive("voxel_size", o.voxel_size, "m");
  check.non_negative("padding", o.padding, "m");
  check.non_negative("unlabelled_floor_band", o.unlabelled_floor_band, "m");
  check.require(
      std::isfinite(o.unlabelled_max_height) && o.unlabelled_max_height > o.unlabelled_floor_band,
      "unlabelled_max_height", o.unlabelled_max_height,
      "a number of metres above unlabelled_floor_band");
  validate(o.floor_surface);
}

CollisionFields build_collision_fields(const Scene& scene, const CollisionOptions& options) {
  const Stopwatch total;
  validate(options);
  check_scene(scene);
  CollisionFields out;

  // Grid extent.
  const Box3d bounds = scene.mesh.bounds();
  double floor_z = std::numeric_limits<double>::infinity();
  for (std::size_t v = 0; v < scene.labels.size(); ++v)
    if (is_floor(scene.labels[v])) floor_z = std::min(floor_z, double(scene.mesh.vertices[v].z()));
  if (!std::isfinite(floor_z)) floor_z = bounds.lo.z();
  out.floor_z = floor_z;
  Box3d box;
  box.lo = bounds.lo - Vec3d::Constant(options.padding);
  box.hi = bounds.hi + Vec3d::Constant(options.padding);
  box.lo.z() = floor_z - options.padding;
  const Vec3d n = (box.hi - box.lo) / options.voxel_size;
  const double voxels = std::max(1.0, std::ceil(n.x())) * std::max(1.0, std::ceil(n.y())) *
                        std::max(1.0, std::ceil(n.z()));
  if (voxels > double(options.max_voxels))
    throw ConfigError(
        "collision grid of " + scene_name(scene) + " would have " + std::to_string(voxels) +
        " voxels (" + std::to_string(box.size().x()) + " x " + std::to_string(box.size().y()) +
        " x " + std::to_string(box.size().z()) + " m at " + std::to_string(options.voxel_size) +
        " m), above max_voxels = " + std::to_string(options.max_voxels));
  out.occupancy = geometry::VoxelGrid::covering(box, options.voxel_size);

  // Occupied faces, rasterised.
  Stopwatch sw;
  std::vector<Face> faces;
  faces.reserve(scene.mesh.faces.size());
  for (std::size_t f = 0; f < scene.mesh.faces.size(); ++f)
    if (is_collision_face(scene, f, options)) faces.push_back(scene.mesh.faces[f]);
  out.occupied_faces = faces.size();
  geometry::rasterize_triangles(scene.mesh.vertices, faces, out.occupancy);
  out.rasterize_seconds = sw.seconds();
  out.surface_voxels = out.occupancy.count_occupied_voxels();

  sw.reset();
  if (options.column_fill) geometry::fill_columns_below(out.occupancy);
  out.column_fill_seconds = sw.seconds();
  out.occupied_voxels =
      options.column_fill ? out.occupancy.count_occupied_voxels() : out.surface_voxels;
  out.occupied_fraction = double(out.occupied_voxels) / double(out.occupancy.num_voxels());

  sw.reset();
  if (options.signed_distance) out.sdf = geometry::signed_distance_field(out.occupancy);
  out.sdf_seconds = sw.seconds();
  {
    const Stopwatch fs;
    out.floor_surface = build_floor_surface(scene, options.floor_surface);
    out.floor_placement = options.floor_surface.placement;
    out.floor_surface_seconds = fs.seconds();
  }
  out.build_seconds = total.seconds();
  return out;
}

}  // namespace mogras::scene
