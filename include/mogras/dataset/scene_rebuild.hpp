#pragma once
// A run's scenes rebuilt after the run from its output file: the scenes are not stored in the
// output, so the tools that need their geometry (`mogras export`, `mogras evaluate`) load each
// scene again from the run's stored configuration, refine its floor and build its collision
// fields exactly as dataset/scene_stage.cpp did, and check the result against the scene's row
// of /scenes before using it. Also the contiguous split of scenes over ranks these tools use.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mogras/config/run_config.hpp"
#include "mogras/core/error.hpp"
#include "mogras/dataset/scene_catalog.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/io/h5/group.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::dataset {

/// What /scenes stores of a scene that a rebuild must reproduce.
struct StoredScene {
  std::string id;
  std::int64_t num_vertices = 0, num_faces = 0, occupied_voxels = 0;
  double voxel_size = 0;
  std::array<double, 3> voxel_origin{};
  std::array<std::int64_t, 3> voxel_dims{};
};

/// The /scenes columns that export, evaluate and the baseline read whole: what rebuild_scene
/// checks each scene against, and its catalogue index and split.
struct SceneTable {
  std::vector<std::string> id;
  std::vector<std::int64_t> index, split, num_vertices, num_faces, occupied_voxels;
  std::vector<std::int64_t> voxel_dims;  ///< 3 per row
  std::vector<double> voxel_size;
  std::vector<double> voxel_origin;  ///< 3 per row
  std::size_t rows() const { return id.size(); }
  /// "" when every column has a row per id (three values for voxel_dims and voxel_origin),
  /// else "/scenes/NAME has N values for R scenes" of the first column that has not.
  std::string short_column() const;
  /// Row `row` as rebuild_scene checks it (row < rows() of a table without a short column).
  StoredScene stored(std::size_t row) const;
};

/// Reads /scenes of an open output. Throws io::h5::Error for a missing or unreadable column;
/// the caller checks short_column() and names the file.
SceneTable read_scene_table(const io::h5::Group& root);

/// The rebuilt scene does not match its row (the scene data or mogras changed since the run),
/// or its floor refinement no longer applies.
class SceneRebuildError : public mogras::Error {
 public:
  using mogras::Error::Error;
};

struct RebuiltScene {
  scene::Scene scene;
  scene::CollisionFields fields;
};

/// Loads `ref` with the run's configuration, refines the floor (floor.enabled), builds the
/// collision fields (with the signed distance field only when `signed_distance`) and checks
/// the mesh size, the grid (origin, voxel size, dims) and the occupied voxel count against
/// `stored`. `what` names the scene in messages ("FILE: scene ID (row R)").
RebuiltScene rebuild_scene(const config::RunConfig& cfg, const SceneRef& ref,
                           const StoredScene& stored, const std::string& what,
                           bool signed_distance = false);

/// The faces of `scene` that are obstacles (scene::is_collision_face), vertices shared: the
/// faces the occupancy grid is rasterised from.
geometry::TriMesh obstacle_mesh(const scene::Scene& scene, const scene::CollisionOptions& options);

/// Contiguous blocks of items (in order) with about equal total cost: item k goes to the rank
/// whose share of the total holds the midpoint of its cost. Non-decreasing in k.
std::vector<int> contiguous_blocks(const std::vector<double>& cost, int ranks);

}  // namespace mogras::dataset
