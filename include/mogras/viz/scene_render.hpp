#pragma once
// A scan as meshes for the renderer (viz/render.hpp): its faces split by what they are, so that
// a preview of a room lit from above shows its inside. A face takes the label of its three
// vertices when they agree, else the most common of them (first in order on a tie).
// - ceiling faces are left out;
// - walls, windows, doors and other structure may be cut away in front of the focus and cast
//   no shadows (a closed room would be all in shadow);
// - the floor casts no shadows (it only receives them);
// - everything else (furniture, props, unlabelled) casts shadows.
// Colours: the ScanNet 20-class palette for its classes, a fixed pastel per other class, or
// the scan's own vertex colours when given (the mean of the face's three).
#include <vector>

#include "mogras/scene/scene.hpp"
#include "mogras/viz/render.hpp"

namespace mogras::viz {

/// The colour of an NYU40 class in previews.
Rgb semantic_colour(scene::Label l);

/// The meshes of a scene and their render settings; they point into `storage`, which must
/// outlive them (it is filled here).
struct SceneMeshes {
  std::vector<geometry::TriMesh> storage;
  std::vector<RenderMesh> meshes;
};
/// `vertex_colours`: one per vertex (e.g. the PLY's red, green, blue) or empty for semantic
/// colours. Throws mogras::Error when the labels or colours do not match the vertices.
SceneMeshes scene_meshes(const scene::Scene& s, const std::vector<Rgb>& vertex_colours = {});

}  // namespace mogras::viz
