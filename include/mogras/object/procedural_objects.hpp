#pragma once
// Built-in procedural graspable objects in GRAB's size range (5-25 cm): implicit solids
// polygonised by marching tetrahedra and simplified, watertight and outward-oriented.
// Details: docs/objects.md (names and sizes); the rules in full at the top of
// object/procedural_objects.cpp.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "mogras/geometry/mesh.hpp"
#include "mogras/object/object.hpp"

namespace mogras::object {

struct ShapeParams {
  double width = 0.0;   ///< m (see the table in procedural_objects.cpp); 0 = default
  double depth = 0.0;   ///< m, boxes only
  double height = 0.0;  ///< m
  double wall = 0.0;    ///< m, hollow shapes (mug, cup, wine_glass, bowl)
  /// Polygonisation grid spacing, m; 0 = min(2.5 mm, wall / 2) (hollow) or 3 mm.
  double resolution = 0.0;
  /// Simplification: edges shorter than this are collapsed (shortest first, Lindstrom-Turk
  /// placement, no normal flips); 0 = 2 x resolution; at most the resolution: none. If the
  /// simplified surface self-intersects (thin walls), max_edge is reduced by 0.75 and retried,
  /// down to the unsimplified polygonisation.
  double max_edge = 0.0;
};

/// The names accepted by make_builtin_mesh, in a fixed order.
const std::vector<std::string>& builtin_object_names();

/// The polygonised shape. Throws ConfigError for an unknown name (listing the known ones) or
/// sizes outside (0, 0.5] m / walls not thinner than a third of the width.
geometry::TriMesh make_builtin_mesh(std::string_view name, const ShapeParams& params = {});

/// make_object(make_builtin_mesh(name, params), id = name, source = "builtin",
/// category = name, options).
Object make_builtin_object(std::string_view name, const ShapeParams& params = {},
                           const ObjectOptions& options = {});

/// Marching tetrahedra of `f` (negative inside) over the grid of spacing h covering `box`
/// (grown by 2 cells). Exposed for tests.
geometry::TriMesh polygonize(const std::function<double(const Vec3d&)>& f, const Box3d& box,
                             double h);

}  // namespace mogras::object
