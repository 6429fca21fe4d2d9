#pragma once
// Shared by the grasp tests and bench_grasp: the built-in body (built once per binary),
// analytic object distance fields sampled into geometry::DistanceField, a standing start pose.
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "mogras/body/joint_limits.hpp"
#include "mogras/body/lbs.hpp"
#include "mogras/body/skin.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/geometry/rotation.hpp"
#include "mogras/grasp/grasp_body.hpp"

#include "builtin_body.hpp"

namespace mogras::grasp::testing {

struct BodyFixture {
  const body::BodyModel& model;  // test_support::builtin_body()
  GraspBody grasp_body;
};

inline const BodyFixture& body_fixture() {
  static const BodyFixture* f = [] {
    const body::BodyModel& m = test_support::builtin_body().model;
    return new BodyFixture{m, make_grasp_body(m)};
  }();
  return *f;
}

/// A DistanceField sampling `phi` at the voxel centres of the box [lo, hi] (voxel size h).
inline geometry::DistanceField sample_field(const std::function<double(const Vec3d&)>& phi,
                                            const Vec3d& lo, const Vec3d& hi, double h) {
  std::array<int, 3> dims;
  for (int a = 0; a < 3; ++a) dims[a] = std::max(1, int(std::ceil((hi[a] - lo[a]) / h)));
  const std::size_t count = std::size_t(dims[0]) * dims[1] * dims[2];
  std::vector<float> values(count);
  std::size_t i = 0;
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
        values[i++] = float(phi(lo + h * Vec3d(x + 0.5, y + 0.5, z + 0.5)));
  return geometry::DistanceField(lo, h, dims, values);
}

inline double sphere_sdf(const Vec3d& p, double radius) {
  return p.norm() - radius;
}
inline double box_sdf(const Vec3d& p, const Vec3d& half) {
  const Vec3d q = p.cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}
/// Cylinder along z, centred at the origin.
inline double cylinder_sdf(const Vec3d& p, double radius, double half_height) {
  const double dr = std::hypot(p.x(), p.y()) - radius, dz = std::abs(p.z()) - half_height;
  return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) + std::min(std::max(dr, dz), 0.0);
}

/// Object-frame field of an analytic SDF around the origin (margin around `extent`, h).
inline geometry::DistanceField object_field(const std::function<double(const Vec3d&)>& phi,
                                            double extent, double h = 0.002) {
  const Vec3d e = Vec3d::Constant(extent + 0.03);
  return sample_field(phi, -e, e, h);
}

/// A mesh standing in for the object: the corners of its bounding box (grasp_object only
/// reads vertices).
inline geometry::TriMesh box_corners(const Vec3d& half) {
  geometry::TriMesh m;
  for (int c = 0; c < 8; ++c)
    m.vertices.push_back(Vec3f(float((c & 1) ? half.x() : -half.x()),
                               float((c & 2) ? half.y() : -half.y()),
                               float((c & 4) ? half.z() : -half.z())));
  return m;
}

/// Standing at the origin in the Z-up world, facing -Y (global orientation Rx(90 deg)), arms
/// lowered by `arm_drop` rad from the T-pose, soles on z = 0.
inline body::FullPose standing_pose(double arm_drop = 1.2) {
  body::FullPose p;
  p.rotations.assign(body::kNumJoints, Vec3d::Zero());
  p.rotations[body::kPelvis] = Vec3d(kPi / 2, 0, 0);
  p.rotations[body::kLeftShoulder] = Vec3d(0, 0, -arm_drop);
  p.rotations[body::kRightShoulder] = Vec3d(0, 0, arm_drop);
  p = body::clamp_to_limits(p);
  const auto& f = body_fixture();
  body::Kinematics kin;
  body::forward_kinematics(f.model, f.grasp_body.shaped, p, kin);
  body::RowMatX3d v;
  body::pose_vertices(f.model, f.grasp_body.shaped, kin, f.grasp_body.sole_vertices, v);
  double lowest = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < v.rows(); ++i) lowest = std::min(lowest, v(i, 2));
  p.transl.z() = -lowest;
  return p;
}

}  // namespace mogras::grasp::testing
