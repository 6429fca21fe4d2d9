#pragma once
// The free parameters of a grasp problem as a subset of the full pose vector
// x_full = [transl (3), theta_0 (3), ..., theta_54 (3)] (body::to_vector's layout, the column
// layout of body/jacobian.hpp). Free parameter k is x_full[full_index[k]]; every other
// component keeps its value in `base`. full_index is strictly increasing.
#include <span>
#include <vector>

#include "mogras/body/jacobian.hpp"
#include "mogras/body/lbs.hpp"
#include "mogras/body/skeleton.hpp"

namespace mogras::grasp {

struct PoseParameters {
  body::FullPose base;              ///< the fixed values (55 rotations)
  std::vector<int> full_index;      ///< free parameter -> full index
  std::vector<int> column_of_full;  ///< full index -> free parameter, or -1 (3 + 3 * 55)

  int size() const { return static_cast<int>(full_index.size()); }
  /// The free values of a pose.
  Eigen::VectorXd free_values(const body::FullPose& pose) const;
  /// base with the free values x; out must have 55 rotations (no allocation).
  void pose(const Eigen::VectorXd& x, body::FullPose& out) const;
  body::FullPose pose(const Eigen::VectorXd& x) const;
  /// Free parameter of joint's rotation component `axis`, or -1.
  int rotation_column(int joint, int axis) const {
    return column_of_full[body::rotation_param(joint, axis)];
  }
  int transl_column(int axis) const { return column_of_full[axis]; }
};

/// Free: transl (if free_transl), theta_joint for the listed joints (sorted internally).
PoseParameters make_pose_parameters(const body::FullPose& base, std::span<const int> joints,
                                    bool free_transl = true);

/// The grasp's parameters: transl, global orientation, the 21 body joints and the right hand's
/// 15 joints (114 parameters); jaw, eyes and the left hand stay at base.
PoseParameters grasp_pose_parameters(const body::FullPose& base);

}  // namespace mogras::grasp
