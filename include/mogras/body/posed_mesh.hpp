#pragma once
// A posed body as a triangle mesh (the model's faces), ready for io::write_mesh.
// See docs/body.md, "Forward model".
#include "mogras/body/lbs.hpp"
#include "mogras/geometry/mesh.hpp"

namespace mogras::body {

/// vertices: all posed vertices (V, 3), e.g. from pose_vertices(). Throws if V differs from
/// the model's.
geometry::TriMesh posed_mesh(const BodyModel& model, const RowMatX3d& vertices);

}  // namespace mogras::body
