#include "mogras/grasp/pose_parameters.hpp"

#include <algorithm>

#include "mogras/body/jacobian.hpp"
#include "mogras/core/error.hpp"

namespace mogras::grasp {

Eigen::VectorXd PoseParameters::free_values(const body::FullPose& pose) const {
  const Eigen::VectorXd full = body::to_vector(pose);
  Eigen::VectorXd x(size());
  for (int k = 0; k < size(); ++k) x[k] = full[full_index[k]];
  return x;
}

void PoseParameters::pose(const Eigen::VectorXd& x, body::FullPose& out) const {
  MOGRAS_CHECK(x.size() == size(), "PoseParameters::pose: wrong number of free values");
  out.transl = base.transl;
  out.rotations.resize(base.rotations.size());
  std::copy(base.rotations.begin(), base.rotations.end(), out.rotations.begin());
  for (int k = 0; k < size(); ++k) {
    const int f = full_index[k];
    if (f < 3)
      out.transl[f] = x[k];
    else
      out.rotations[(f - 3) / 3][(f - 3) % 3] = x[k];
  }
}

body::FullPose PoseParameters::pose(const Eigen::VectorXd& x) const {
  body::FullPose out;
  pose(x, out);
  return out;
}

PoseParameters make_pose_parameters(const body::FullPose& base, std::span<const int> joints,
                                    bool free_transl) {
  MOGRAS_CHECK(base.rotations.size() == std::size_t(body::kNumJoints),
               "make_pose_parameters: the base pose must have 55 rotations");
  PoseParameters p;
  p.base = base;
  std::vector<int> js(joints.begin(), joints.end());
  std::sort(js.begin(), js.end());
  js.erase(std::unique(js.begin(), js.end()), js.end());
  if (free_transl)
    for (int a = 0; a < 3; ++a) p.full_index.push_back(a);
  for (int j : js) {
    MOGRAS_CHECK(j >= 0 && j < body::kNumJoints, "make_pose_parameters: joint out of range");
    for (int a = 0; a < 3; ++a) p.full_index.push_back(body::rotation_param(j, a));
  }
  p.column_of_full.assign(3 + 3 * body::kNumJoints, -1);
  for (int k = 0; k < p.size(); ++k) p.column_of_full[p.full_index[k]] = k;
  return p;
}

PoseParameters grasp_pose_parameters(const body::FullPose& base) {
  std::vector<int> joints;
  joints.push_back(body::kPelvis);
  for (int j = body::kBodyJoints.begin; j < body::kBodyJoints.end; ++j) joints.push_back(j);
  for (int j = body::kRightHandJoints.begin; j < body::kRightHandJoints.end; ++j)
    joints.push_back(j);
  return make_pose_parameters(base, joints, true);
}

}  // namespace mogras::grasp
