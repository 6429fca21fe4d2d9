#pragma once
// Synthetic SMPL-X-layout body models for the body tests and benchmarks: the built-in rest
// skeleton, vertices scattered along the bones with at most four skinning influences each,
// a joint regressor that reproduces the rest joints exactly, random shape and (optionally)
// pose blend shapes, random orthonormal hand PCA bases.
#include <Eigen/Dense>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/rest_pose.hpp"
#include "mogras/body/skeleton.hpp"
#include "mogras/core/rng.hpp"

namespace mogras::body::testing {

struct SyntheticOptions {
  int num_vertices = 1000;  ///< at least 6 per joint (330)
  int num_betas = 10;
  int num_expression = 0;
  bool posedirs = false;
  bool hand_pca = false;
  std::uint64_t seed = 1;
};

inline BodyModel make_synthetic_model(const SyntheticOptions& o) {
  const RestPose rest = rest_pose(RestShape{});
  const auto& par = joint_parents();
  Rng rng({o.seed, 77});
  const int V = std::max(o.num_vertices, 6 * kNumJoints);
  BodyModel m;
  m.source = "<synthetic body>";
  m.parents.assign(par.begin(), par.end());
  m.v_template.resize(V, 3);
  m.weights = RowMatXd::Zero(V, kNumJoints);
  std::vector<Eigen::Triplet<double>> reg;
  int v = 0;
  // Six vertices around each joint, averaged by the regressor.
  for (int j = 0; j < kNumJoints; ++j)
    for (int a = 0; a < 3; ++a)
      for (int s = -1; s <= 1; s += 2, ++v) {
        Vec3d x = rest.joints[std::size_t(j)];
        x[a] += 0.01 * s;
        m.v_template.row(v) = x.transpose();
        m.weights(v, j) = 1.0;
        reg.emplace_back(j, v, 1.0 / 6.0);
      }
  // The rest along bones, skinned to the bone's joint, its parent, grandparent and a random
  // other joint.
  for (; v < V; ++v) {
    const int k = 1 + int(rng.uniform_int(0, kNumJoints - 2));
    const int p = par[std::size_t(k)];
    const double u = rng.uniform();
    const Vec3d x = (1 - u) * rest.joints[std::size_t(p)] + u * rest.joints[std::size_t(k)] +
                    Vec3d(rng.normal(0, 0.02), rng.normal(0, 0.02), rng.normal(0, 0.02));
    m.v_template.row(v) = x.transpose();
    std::vector<int> js{k, p};
    if (par[std::size_t(p)] >= 0) js.push_back(par[std::size_t(p)]);
    js.push_back(int(rng.uniform_int(0, kNumJoints - 1)));
    std::sort(js.begin(), js.end());
    js.erase(std::unique(js.begin(), js.end()), js.end());
    double sum = 0;
    for (int j : js) {
      const double w = rng.uniform(0.05, 1.0);
      m.weights(v, j) = w;
      sum += w;
    }
    m.weights.row(v) /= sum;
  }
  m.J_regressor.resize(kNumJoints, V);
  m.J_regressor.setFromTriplets(reg.begin(), reg.end());
  const int B = o.num_betas + o.num_expression;
  m.shapedirs.resize(3 * V, B);
  for (Eigen::Index i = 0; i < m.shapedirs.size(); ++i) m.shapedirs.data()[i] = rng.normal(0, 0.01);
  m.num_shape_space = o.num_betas;
  if (o.posedirs) {
    m.posedirs.resize(3 * V, 9 * (kNumJoints - 1));
    for (Eigen::Index i = 0; i < m.posedirs.size(); ++i)
      m.posedirs.data()[i] = rng.normal(0, 0.002);
  }
  if (o.hand_pca) {
    for (int side = 0; side < 2; ++side) {
      Eigen::MatrixXd g(45, 45);
      for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = rng.normal();
      const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
      Eigen::VectorXd mean(45);
      for (int i = 0; i < 45; ++i) mean[i] = rng.normal(0, 0.1);
      (side == 0 ? m.hands_components_l : m.hands_components_r) = q;
      (side == 0 ? m.hands_mean_l : m.hands_mean_r) = mean;
    }
  }
  finalize(m);
  return m;
}

/// A random pose: every rotation component ~ N(0, sigma).
inline FullPose random_pose(Rng& rng, int num_joints, double sigma) {
  FullPose p;
  p.transl = Vec3d(rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 1));
  for (int j = 0; j < num_joints; ++j)
    p.rotations.emplace_back(rng.normal(0, sigma), rng.normal(0, sigma), rng.normal(0, sigma));
  return p;
}

}  // namespace mogras::body::testing
