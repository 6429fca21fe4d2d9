#pragma once
// Receptacles: upward-facing surface patches of furniture where a small object can rest.
// extract_receptacles groups the faces of each object (instance, or label-connected component),
// keeps those facing up, grows them into patches of similar height and keeps the patches by
// area and height; the rules are numbered at extract_receptacles. Deterministic.
// See docs/scenes.md, "Receptacles".
#include <cstdint>
#include <vector>

#include "mogras/core/types.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/scene/labels.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::scene {

struct ReceptacleOptions {
  /// table, counter, desk, shelves, dresser, nightstand, cabinet
  std::vector<Label> labels = {nyu40::table,   nyu40::counter,    nyu40::desk,   nyu40::shelves,
                               nyu40::dresser, nyu40::nightstand, nyu40::cabinet};
  std::vector<Label> top_only_labels = {nyu40::cabinet};  ///< keep only the highest patch
  double max_tilt = 0.2;                                  ///< rad between face normal and +Z
  double min_area = 0.04;                                 ///< m^2
  double min_height = 0.2;                                ///< m above the floor z = 0
  double max_height = 2.0;                                ///< m above the floor z = 0
  double height_tolerance = 0.03;  ///< m: faces within this band of the seed join a patch
};

struct Receptacle {
  int instance = -1;  ///< index into Scene::instances; -1 for a label object
  Label label = 0;
  double height = 0;                 ///< area-weighted mean z of the faces, m
  double area = 0;                   ///< sum of face areas, m^2
  Box3d bounds;                      ///< of the faces' vertices
  Vec3d centroid = Vec3d::Zero();    ///< area-weighted
  std::vector<std::uint32_t> faces;  ///< indices into Scene::mesh.faces, ascending
};

/// Throws ConfigError "receptacles option <key> = <value>: expected <what>" unless
/// max_tilt in [0, pi/2) rad, min_area >= 0, height_tolerance >= 0, min_height <= max_height.
void validate(const ReceptacleOptions& opt);

/// Extracts the receptacles by the rules below. Throws ConfigError for invalid options
/// (validate) and InputError (naming the scene) when the label or instance arrays do not
/// match the mesh.
/// Rules:
/// 1. Objects. A face belongs to object instance i (index into Scene::instances) when its three
///    vertices have Scene::instance == i and carry that instance's label (Instance::nyu40),
///    and that label is in `labels`. Faces whose three vertices have no instance (-1, or the
///    scene has no instance array) belong to a label object instead: the connected components
///    (through shared vertices) of faces whose three vertices carry the same label from
///    `labels`. Faces mixing instances or labels belong to no object.
///    "Shared vertex" means the same index or bit-identical coordinates (unwelded meshes).
/// 2. Upward faces: non-degenerate faces whose unit normal (from the vertex order, counter-
///    clockwise seen from outside) is within `max_tilt` of +Z.
/// 3. Patches: within one object, upward faces are grown into patches from seeds taken in
///    order of decreasing area (ties: lower face index); a face joins the patch when it shares
///    a vertex with a face already in it and its centroid height is within `height_tolerance`
///    of the seed's. So the boards of a shelf, not connected through upward faces, and the
///    levels of a stepped surface are separate patches.
/// 4. A patch is kept when its area >= `min_area` and its height (area-weighted mean z of its
///    faces) lies in [min_height, max_height] (metres above the floor plane z = 0).
/// 5. Objects whose label is in `top_only_labels` (cabinets by default) keep only their highest
///    kept patch: their top surface.
/// 6. Order: by instance (-1, label objects, first), then by object (lowest face index), then
///    by height, then by lowest face index. Deterministic; no randomness.
std::vector<Receptacle> extract_receptacles(const Scene& scene, const ReceptacleOptions& opt);

/// The receptacle's faces as a standalone mesh (only the vertices they use), e.g. for
/// sampling placement points.
geometry::TriMesh receptacle_mesh(const Scene& scene, const Receptacle& r);

}  // namespace mogras::scene
