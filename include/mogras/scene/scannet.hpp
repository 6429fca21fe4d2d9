#pragma once
// ScanNet v2 scene folders (docs/scenes.md, "ScanNet v2 layout"): reader, folder scan, writer.
// A folder <dir>/<id>/ holds <id>_vh_clean_2.labels.ply (mesh + ushort NYU40 label), the
// colour mesh <id>_vh_clean_2.ply, optional <id>_vh_clean_2.0.010000.segs.json and
// <id>.aggregation.json (instances), <id>.txt (axisAlignment) and, for mogras' procedural
// scenes, <id>.floor_truth.json (the FloorWarp ground truth).
#include <filesystem>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "mogras/scene/scene.hpp"

namespace mogras::scene {

struct ScanNetOptions {
  /// "nyu40": the label property holds NYU40 ids (ScanNet v2). "tsv:<path>": it holds
  /// ScanNet category ids (v1), mapped to NYU40 through the `id` -> `nyu40id` columns of
  /// scannetv2-labels.combined.tsv.
  std::string label_convention = "nyu40";
  bool apply_axis_alignment = false;
  /// HUMANISE: translate by minus the mean floor vertex (labels 2 and 20).
  bool center_on_floor = true;
  bool load_instances = true;
};

/// Throws ConfigError "ScanNet scenes option label_convention = ...: expected ..." unless it
/// is "nyu40" or "tsv:" followed by a path (the file itself is read by read_scannet_scene).
void validate(const ScanNetOptions& opt);

/// The columns of scannetv2-labels.combined.tsv that the reader uses.
struct ScanNetLabelMap {
  std::unordered_map<int, Label> id_to_nyu40;           ///< `id` -> `nyu40id`
  std::unordered_map<std::string, Label> raw_to_nyu40;  ///< `raw_category` -> `nyu40id`
};
/// Parses the tsv; columns found by header name. Throws InputError naming the row.
ScanNetLabelMap read_scannet_label_map(const std::filesystem::path& tsv);

/// Scene folders under `root` (<root>/<name>/<name>_vh_clean_2.labels.ply), sorted by name.
/// With a scene list (ids one per line, '#' starts a comment) only the listed ids are kept;
/// listed ids missing under root are an InputError naming them.
std::vector<std::filesystem::path> find_scannet_scenes(
    const std::filesystem::path& root, const std::filesystem::path& scene_list = {});

/// Vertex count of the scene's labels.ply, from its header only.
std::size_t scannet_vertex_count(const std::filesystem::path& scene_dir);

/// Reads a scene folder. Throws InputError naming the file and what is wrong.
Scene read_scannet_scene(const std::filesystem::path& scene_dir, const ScanNetOptions& opt = {});

/// Writes root/<scene.id>/ in the layout above (binary little-endian PLYs, one segment per
/// instance plus one per structural label, identity-or-scene axisAlignment, floor truth when
/// present). Each file is written under a temporary name, then renamed.
void write_scannet_scene(const Scene& scene, const std::filesystem::path& root);

/// `w` expressed in coordinates p' = M p, for M a rotation about +Z plus a translation
/// (nullopt otherwise): w'.height(x', y') = w.height(x, y) + t_z, so observed floor heights
/// stay consistent with the transformed mesh.
std::optional<FloorWarp> transform_floor_warp(const FloorWarp& w, const Mat4d& M);

}  // namespace mogras::scene
