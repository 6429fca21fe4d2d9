#include "mogras/body/posed_mesh.hpp"

#include "mogras/core/error.hpp"

namespace mogras::body {

geometry::TriMesh posed_mesh(const BodyModel& model, const RowMatX3d& vertices) {
  MOGRAS_CHECK(vertices.rows() == model.v_template.rows(),
               model.source << ": " << vertices.rows() << " posed vertices for a model of "
                            << model.v_template.rows());
  geometry::TriMesh mesh;
  mesh.vertices.resize(std::size_t(vertices.rows()));
  for (Eigen::Index v = 0; v < vertices.rows(); ++v)
    mesh.vertices[std::size_t(v)] = vertices.row(v).transpose().cast<float>();
  mesh.faces = model.faces;
  return mesh;
}

}  // namespace mogras::body
