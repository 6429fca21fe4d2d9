#pragma once
// Built-in procedural graspable objects in GRAB's size range (5-25 cm).
//
// Every shape is an implicit solid (a signed distance function, or a function with the same
// zero level and sign: negative inside) polygonised by marching tetrahedra on a regular grid
// of spacing `resolution` (each cube split into the 6 Kuhn tetrahedra around its main
// diagonal, so neighbouring cubes share their tetrahedron faces). One vertex per crossed grid
// edge, shared by all the triangles using that edge; crossing parameters are clamped to
// [0.02, 0.98] of the edge and grid values exactly 0 count as outside, so no triangle is
// degenerate. The result is a closed, manifold, consistently oriented surface (each triangle's
// normal points to the positive side) without self-intersections, whatever the shape
// (checked in tests/unit/object/test_procedural_objects.cpp with MeshPredicates).
// The polygonisation is then simplified by edge collapse (ShapeParams::max_edge), which keeps
// those properties (tested).
// Sharp edges (pyramid) are bevelled to about one grid cell; curved shapes are faceted with
// an error well below the grid spacing.
//
// Frame: metres, +Z up, the shape resting on z = 0 (lowest vertex at z = 0), centred in x-y
// on its bounding box (the same frame as object::make_object). Deterministic: a pure function
// of (name, params).
//
// Shapes and their size parameters (0 = the default in brackets; `width` is the diameter of
// round shapes):
//   mug         width = outer diameter (0.08), height (0.095), wall (0.005); a ring handle
//   cup         width = top diameter (0.08), height (0.09), wall (0.004); bottom 0.75 x top
//   bottle      width (0.07), height (0.22), neck diameter 0.37 x width; closed (capped)
//   can         width (0.066), height (0.122); edges rounded by 3 mm
//   apple       width (0.08), height (0.072); a dimple at the top
//   sphere      width (0.07)
//   box         width = x (0.12), depth = y (0.08), height = z (0.05); edges rounded 4 mm
//   torus       width = outer diameter (0.12), height = tube diameter (0.035); lying flat
//   banana      width = chord length (0.18), height = thickness (0.036); curved in x-y,
//               60 degree arc, ends tapered
//   wine_glass  width = bowl diameter (0.08), height (0.18), wall (0.004); foot and stem
//   bowl        width (0.15), height (0.065), wall (0.005)
//   flashlight  width = body diameter (0.03), height = length (0.2); wider head on top
//   pyramid     width = base side (0.1), height (0.09); square base
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "mogras/geometry/mesh.hpp"
#include "mogras/object/object.hpp"

namespace mogras::object {

struct ShapeParams {
  double width = 0.0;   ///< m (see the table above); 0 = default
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
