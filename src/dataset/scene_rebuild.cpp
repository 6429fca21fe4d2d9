#include "mogras/dataset/scene_rebuild.hpp"

#include <algorithm>
#include <cmath>

#include "mogras/dataset/stage_options.hpp"
#include "mogras/io/h5/dataset.hpp"
#include "mogras/io/h5/read.hpp"
#include "mogras/scene/floor_refine.hpp"
#include "short_column.hpp"

namespace mogras::dataset {

std::string SceneTable::short_column() const {
  return short_column_message("scenes", rows(), "scenes",
                              {{"index", index.size(), 1},
                               {"split", split.size(), 1},
                               {"num_vertices", num_vertices.size(), 1},
                               {"num_faces", num_faces.size(), 1},
                               {"occupied_voxels", occupied_voxels.size(), 1},
                               {"voxel_size", voxel_size.size(), 1},
                               {"voxel_dims", voxel_dims.size(), 3},
                               {"voxel_origin", voxel_origin.size(), 3}});
}

StoredScene SceneTable::stored(std::size_t row) const {
  StoredScene s;
  s.id = id.at(row);
  s.num_vertices = num_vertices.at(row);
  s.num_faces = num_faces.at(row);
  s.occupied_voxels = occupied_voxels.at(row);
  s.voxel_size = voxel_size.at(row);
  for (std::size_t k = 0; k < 3; ++k) {
    s.voxel_origin[k] = voxel_origin.at(3 * row + k);
    s.voxel_dims[k] = voxel_dims.at(3 * row + k);
  }
  return s;
}

SceneTable read_scene_table(const io::h5::Group& root) {
  namespace h5 = io::h5;
  const auto sc = root.open_group("scenes");
  SceneTable t;
  t.id = h5::read_strings(sc.open_dataset("id"));
  t.index = h5::read_column<std::int64_t>(sc, "index");
  t.split = h5::read_column<std::int64_t>(sc, "split");
  t.num_vertices = h5::read_column<std::int64_t>(sc, "num_vertices");
  t.num_faces = h5::read_column<std::int64_t>(sc, "num_faces");
  t.occupied_voxels = h5::read_column<std::int64_t>(sc, "occupied_voxels");
  t.voxel_dims = h5::read_column<std::int64_t>(sc, "voxel_dims");
  t.voxel_size = h5::read_column<double>(sc, "voxel_size");
  t.voxel_origin = h5::read_column<double>(sc, "voxel_origin");
  return t;
}

RebuiltScene rebuild_scene(const config::RunConfig& cfg, const SceneRef& ref,
                           const StoredScene& stored, const std::string& what,
                           bool signed_distance) {
  RebuiltScene r;
  r.scene = load_scene(ref, cfg);
  r.scene.mesh.validate(ref.location);
  if (static_cast<std::int64_t>(r.scene.mesh.num_vertices()) != stored.num_vertices ||
      static_cast<std::int64_t>(r.scene.mesh.num_faces()) != stored.num_faces)
    throw SceneRebuildError(what + " rebuilds with " + std::to_string(r.scene.mesh.num_vertices()) +
                            " vertices and " + std::to_string(r.scene.mesh.num_faces()) +
                            " faces, the file has " + std::to_string(stored.num_vertices) +
                            " and " + std::to_string(stored.num_faces) +
                            ": the scene data or mogras changed since the run");
  if (cfg.floor.enabled) {
    const auto fr = scene::refine_floor(r.scene, floor_options(cfg));
    if (!fr.applied)
      throw SceneRebuildError(what + ": floor refinement not applied: " + fr.skip_reason);
    r.scene.floor_truth.reset();
  }
  auto copt = collision_options(cfg);
  copt.signed_distance = signed_distance;
  r.fields = scene::build_collision_fields(r.scene, copt);
  const auto& g = r.fields.occupancy;
  bool same = static_cast<std::int64_t>(r.fields.occupied_voxels) == stored.occupied_voxels &&
              std::abs(g.voxel_size() - stored.voxel_size) <= 1e-12;
  for (std::size_t k = 0; k < 3; ++k)
    same = same && g.dims()[k] == stored.voxel_dims[k] &&
           std::abs(g.origin()[static_cast<Eigen::Index>(k)] - stored.voxel_origin[k]) <= 1e-9;
  if (!same)
    throw SceneRebuildError(
        what + " rebuilds with " + std::to_string(r.fields.occupied_voxels) +
        " occupied voxels on a " + std::to_string(g.nx()) + " x " + std::to_string(g.ny()) + " x " +
        std::to_string(g.nz()) + " grid, the file has " + std::to_string(stored.occupied_voxels) +
        " on " + std::to_string(stored.voxel_dims[0]) + " x " +
        std::to_string(stored.voxel_dims[1]) + " x " + std::to_string(stored.voxel_dims[2]) +
        ": the scene data or mogras changed since the run");
  return r;
}

geometry::TriMesh obstacle_mesh(const scene::Scene& scene, const scene::CollisionOptions& options) {
  geometry::TriMesh m;
  m.vertices = scene.mesh.vertices;
  for (std::size_t f = 0; f < scene.mesh.num_faces(); ++f)
    if (scene::is_collision_face(scene, f, options)) m.faces.push_back(scene.mesh.faces[f]);
  return m;
}

std::vector<int> contiguous_blocks(const std::vector<double>& cost, int ranks) {
  double total = 0;
  for (double c : cost) total += c;
  std::vector<int> owner(cost.size(), 0);
  double before = 0;
  for (std::size_t k = 0; k < cost.size(); ++k) {
    const double mid = before + 0.5 * cost[k];
    owner[k] = total > 0 ? std::min(ranks - 1, static_cast<int>(mid / total * ranks)) : 0;
    before += cost[k];
  }
  return owner;
}

}  // namespace mogras::dataset
