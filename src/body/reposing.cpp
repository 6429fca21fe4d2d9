#include "mogras/body/reposing.hpp"

#include "mogras/core/error.hpp"
#include "mogras/geometry/rotation.hpp"

namespace mogras::body {

Vec3d rest_pelvis(const BodyModel& model, std::span<const double> betas,
                  std::span<const double> expression) {
  MOGRAS_CHECK(model.J_regressor.rows() > 0, model.source << ": no joint regressor");
  // Only row 0 of the regressor is needed; shape just the vertices it touches.
  const int nb = model.num_betas(), ne = model.num_expression();
  MOGRAS_CHECK(betas.size() <= std::size_t(nb) && expression.size() <= std::size_t(ne),
               model.source << ": more shape/expression coefficients than the model has");
  Vec3d j0 = Vec3d::Zero();
  for (SparseRowMatd::InnerIterator it(model.J_regressor, 0); it; ++it) {
    const Eigen::Index v = it.col();
    Vec3d x = model.v_template.row(v).transpose();
    for (int c = 0; c < 3 && (!betas.empty() || !expression.empty()); ++c) {
      const auto row = model.shapedirs.row(3 * v + c);
      for (std::size_t b = 0; b < betas.size(); ++b) x[c] += row[Eigen::Index(b)] * betas[b];
      for (std::size_t e = 0; e < expression.size(); ++e)
        x[c] += row[nb + Eigen::Index(e)] * expression[e];
    }
    j0 += it.value() * x;
  }
  return j0;
}

void move_rigidly(const Vec3d& j0, const Mat3d& R, const Vec3d& t, Vec3d& transl,
                  Vec3d& global_orient) {
  transl = R * (transl + j0) - j0 + t;
  global_orient = geometry::axis_angle(R * geometry::rodrigues(global_orient));
}

BodyPose moved_rigidly(const BodyModel& model, const BodyPose& pose, const Mat3d& R,
                       const Vec3d& t) {
  BodyPose out = pose;
  move_rigidly(rest_pelvis(model, pose.betas, pose.expression), R, t, out.transl,
               out.global_orient);
  return out;
}

FullPose moved_rigidly(const Vec3d& j0, const FullPose& pose, const Mat3d& R, const Vec3d& t) {
  MOGRAS_CHECK(!pose.rotations.empty(), "pose without a root rotation");
  FullPose out = pose;
  move_rigidly(j0, R, t, out.transl, out.rotations[0]);
  return out;
}

}  // namespace mogras::body
