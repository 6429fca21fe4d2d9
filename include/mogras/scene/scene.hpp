#pragma once
// A labelled indoor scene: mesh, per-vertex NYU40 labels and optional object instances.
// See docs/scenes.md and docs/architecture.md, "Modules".
#include <optional>
#include <string>
#include <vector>

#include "mogras/geometry/mesh.hpp"
#include "mogras/scene/floor_warp.hpp"
#include "mogras/scene/labels.hpp"

namespace mogras::scene {

/// One object instance (ScanNet aggregation segGroup).
struct Instance {
  int id = -1;            ///< segGroup id
  int object_id = -1;     ///< segGroup objectId
  std::string raw_label;  ///< raw ScanNet category
  Label nyu40 = 0;        ///< majority NYU40 label of its vertices
};

struct Scene {
  std::string id;      ///< e.g. "scene0000_00" or "proc0003_00"
  std::string source;  ///< folder or file it came from, or "procedural"
  geometry::TriMesh mesh;
  std::vector<Label> labels;            ///< NYU40 per vertex; invalid ids replaced by 0
  std::size_t invalid_label_count = 0;  ///< vertices whose label was outside 0..40
  std::vector<std::int32_t> instance;   ///< index into `instances` per vertex, -1 = none;
                                        ///< empty when the scene has no aggregation
  std::vector<Instance> instances;
  Mat4d axis_alignment = Mat4d::Identity();  ///< from sceneXXXX_YY.txt, identity if absent
  bool axis_alignment_applied = false;
  Vec3d translation_applied = Vec3d::Zero();  ///< e.g. minus the mean floor point
  std::optional<FloorWarp> floor_truth;       ///< procedural scenes: the warp applied

  std::size_t num_vertices() const { return mesh.num_vertices(); }
};

}  // namespace mogras::scene
