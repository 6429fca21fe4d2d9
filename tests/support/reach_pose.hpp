#pragma once
// A standing reach pose for infill tests and benchmarks: the rest pose turned Z-up to
// `heading`, the pelvis above (xy) at its rest height over the soles, the right arm raised
// forward, the right fingers curled.
#include "mogras/body/lbs.hpp"
#include "mogras/body/skeleton.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/geometry/rotation.hpp"

namespace mogras::test_support {

inline body::FullPose reach_pose(const body::ShapedBody& shaped, const Vec2d& xy, double heading) {
  body::FullPose p;
  p.rotations.assign(body::kNumJoints, Vec3d::Zero());
  const Mat3d C = geometry::rot_z(heading) * geometry::rot_z(kPi / 2) * geometry::rot_x(kPi / 2);
  p.rotations[0] = geometry::axis_angle(C);
  p.rotations[body::kLeftShoulder] = Vec3d(0, 0, -1.3);
  p.rotations[body::kRightShoulder] = Vec3d(-0.9, 0, 0.6);
  p.rotations[body::kRightElbow] = Vec3d(0, 0.4, 0);
  for (int j = body::kRightHandJoints.begin; j < body::kRightHandJoints.end; ++j)
    p.rotations[static_cast<std::size_t>(j)] = Vec3d(0, 0, -0.4);
  const double floor_y = shaped.vertices.col(1).minCoeff();
  const Vec3d J0 = shaped.joints[0];
  p.transl = Vec3d(xy.x(), xy.y(), J0.y() - floor_y) - J0;
  return p;
}

}  // namespace mogras::test_support
