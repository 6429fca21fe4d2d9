#include "mogras/body/jacobian.hpp"

#include <omp.h>

#include <algorithm>
#include <bit>

#include "mogras/core/error.hpp"
#include "mogras/geometry/rotation.hpp"

namespace mogras::body {

Eigen::MatrixXd PointJacobian::dense(int num_joints) const {
  const auto n = static_cast<Eigen::Index>(num_points());
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(3 * n, 3 + 3 * num_joints);
  for (Eigen::Index i = 0; i < n; ++i) {
    D.block<3, 3>(3 * i, 0).setIdentity();
    for (std::uint32_t b = offsets[std::size_t(i)]; b < offsets[std::size_t(i) + 1]; ++b) {
      MOGRAS_CHECK(joints[b] < num_joints,
                   "Jacobian block of joint " << joints[b] << " beyond " << num_joints);
      D.block<3, 3>(3 * i, 3 + 3 * Eigen::Index(joints[b])) = blocks[b];
    }
  }
  return D;
}

void joint_jacobian(const BodyModel& model, const Kinematics& kin, PosedPoints& out) {
  const std::size_t J = model.parents.size();
  MOGRAS_CHECK(kin.positions.size() == J, "kinematics do not match the model");
  out.positions.resize(Eigen::Index(J), 3);
  PointJacobian& jac = out.jacobian;
  jac.offsets.assign(1, 0);
  jac.joints.clear();
  jac.blocks.clear();
  std::vector<int> chain;
  for (std::size_t j = 0; j < J; ++j) {
    const Vec3d& p = kin.positions[j];
    out.positions.row(Eigen::Index(j)) = p.transpose();
    chain.clear();
    for (int m = model.parents[j]; m >= 0; m = model.parents[std::size_t(m)]) chain.push_back(m);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const auto m = std::size_t(*it);
      const Vec3d lever = p - kin.positions[m];
      Mat3d b;
      for (int a = 0; a < 3; ++a) b.col(a) = kin.angular[m].col(a).cross(lever);
      jac.joints.push_back(static_cast<std::uint16_t>(m));
      jac.blocks.push_back(b);
    }
    jac.offsets.push_back(static_cast<std::uint32_t>(jac.joints.size()));
  }
}

void vertex_jacobian_reference(const BodyModel& model, const ShapedBody& shaped,
                               const Kinematics& kin, std::span<const std::uint32_t> indices,
                               PosedPoints& out) {
  const std::size_t J = model.parents.size();
  const auto V = static_cast<std::uint32_t>(model.v_template.rows());
  MOGRAS_CHECK(model.influences.offsets.size() == std::size_t(V) + 1,
               model.source << ": body model used before finalize()");
  MOGRAS_CHECK(kin.skinning.size() == J && shaped.vertices.rows() == model.v_template.rows(),
               "kinematics or shaped body do not match the model");
  const SkinInfluences& in = model.influences;
  const bool blend = model.posedirs.size() > 0;

  // d vec(R_m) / d theta_m (9 x 3, row-major vec) for the pose blend shapes.
  std::vector<Eigen::Matrix<double, 9, 3>> dfeature;
  if (blend) {
    dfeature.resize(J);
    for (std::size_t m = 1; m < J; ++m) {
      const Mat3d Jl = kin.world[std::size_t(model.parents[m])].transpose() * kin.angular[m];
      for (int a = 0; a < 3; ++a) {
        const Mat3d dR = geometry::skew(Jl.col(a)) * kin.local[m];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) dfeature[m](3 * r + c, a) = dR(r, c);
      }
    }
  }
  const Eigen::Map<const Eigen::VectorXd> feature(kin.pose_feature.data(),
                                                  Eigen::Index(kin.pose_feature.size()));

  const std::size_t N = indices.size();
  out.positions.resize(Eigen::Index(N), 3);
  PointJacobian& jac = out.jacobian;
  jac.offsets.resize(N + 1);
  jac.offsets[0] = 0;
  jac.joints.clear();
  jac.blocks.clear();

  // Per-joint accumulators of the subtree sums: S_m = sum w_k x_k, wsum_m = sum w_k over the
  // influences k in the subtree of m; then d v / d theta_m = Omega_m x (S_m - wsum_m p_m).
  std::vector<Vec3d> S(J);
  std::vector<double> wsum(J);
  std::vector<std::int64_t> stamp(J, -1);
  std::vector<int> list;
  list.reserve(J);
  for (std::size_t i = 0; i < N; ++i) {
    const std::uint32_t v = indices[i];
    MOGRAS_CHECK(v < V, "vertex index " << v << " out of range (" << V << " vertices)");
    Eigen::Vector4d xh;
    xh.head<3>() = shaped.vertices.row(v).transpose();
    if (blend) xh.head<3>() += model.posedirs.middleRows(3 * Eigen::Index(v), 3) * feature;
    xh[3] = 1.0;
    const auto stamp_i = static_cast<std::int64_t>(i);
    list.clear();
    const auto touch = [&](int m) {
      const auto mm = std::size_t(m);
      if (stamp[mm] != stamp_i) {
        stamp[mm] = stamp_i;
        S[mm].setZero();
        wsum[mm] = 0.0;
        list.push_back(m);
      }
    };
    Mat34d M = Mat34d::Zero();
    for (std::uint32_t e = in.offsets[v]; e < in.offsets[v + 1]; ++e) {
      const std::size_t k = in.joints[e];
      const double w = in.weights[e];
      M += w * kin.skinning[k];
      const Vec3d xk = kin.skinning[k] * xh;
      for (int m = int(k); m >= 0; m = model.parents[std::size_t(m)]) {
        touch(m);
        S[std::size_t(m)] += w * xk;
        wsum[std::size_t(m)] += w;
      }
    }
    out.positions.row(Eigen::Index(i)) = (M * xh).transpose();
    if (blend)
      for (std::size_t m = 1; m < J; ++m) touch(int(m));
    std::sort(list.begin(), list.end());
    const Mat3d B = M.leftCols<3>();
    for (int m : list) {
      const auto mm = std::size_t(m);
      const Vec3d lever = S[mm] - wsum[mm] * kin.positions[mm];
      Mat3d b;
      for (int a = 0; a < 3; ++a) b.col(a) = kin.angular[mm].col(a).cross(lever);
      if (blend && m >= 1)
        b.noalias() +=
            B * (model.posedirs.block<3, 9>(3 * Eigen::Index(v), 9 * (m - 1)) * dfeature[mm]);
      jac.joints.push_back(static_cast<std::uint16_t>(m));
      jac.blocks.push_back(b);
    }
    jac.offsets[i + 1] = static_cast<std::uint32_t>(jac.joints.size());
  }
}

namespace {

// d vec(R_m) / d theta_m (9 x 3, row-major vec) for the pose blend shapes.
std::vector<Eigen::Matrix<double, 9, 3>> feature_derivatives(const BodyModel& model,
                                                             const Kinematics& kin) {
  const std::size_t J = model.parents.size();
  std::vector<Eigen::Matrix<double, 9, 3>> d(J, Eigen::Matrix<double, 9, 3>::Zero());
  for (std::size_t m = 1; m < J; ++m) {
    const Mat3d Jl = kin.world[std::size_t(model.parents[m])].transpose() * kin.angular[m];
    for (int a = 0; a < 3; ++a) {
      const Mat3d dR = geometry::skew(Jl.col(a)) * kin.local[m];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) d[m](3 * r + c, a) = dR(r, c);
    }
  }
  return d;
}

}  // namespace

void vertex_jacobian(const BodyModel& model, const ShapedBody& shaped, const Kinematics& kin,
                     std::span<const std::uint32_t> indices, PosedPoints& out) {
  const std::size_t J = model.parents.size();
  if (J > 64) {
    vertex_jacobian_reference(model, shaped, kin, indices, out);
    return;
  }
  const auto V = static_cast<std::uint32_t>(model.v_template.rows());
  MOGRAS_CHECK(model.influences.offsets.size() == std::size_t(V) + 1,
               model.source << ": body model used before finalize()");
  MOGRAS_CHECK(kin.skinning.size() == J && shaped.vertices.rows() == model.v_template.rows(),
               "kinematics or shaped body do not match the model");
  for (std::uint32_t v : indices)
    MOGRAS_CHECK(v < V, "vertex index " << v << " out of range (" << V << " vertices)");
  const SkinInfluences& in = model.influences;
  const bool blend = model.posedirs.size() > 0;
  const auto dfeature =
      blend ? feature_derivatives(model, kin) : std::vector<Eigen::Matrix<double, 9, 3>>{};
  const Eigen::Map<const Eigen::VectorXd> feature(kin.pose_feature.data(),
                                                  Eigen::Index(kin.pose_feature.size()));
  // Ancestor-or-self bit masks: the joints a vertex depends on are the union over its
  // influences, visited in increasing order by counting trailing zeros.
  std::uint64_t anc[64];
  for (std::size_t j = 0; j < J; ++j) {
    const int p = model.parents[j];
    anc[j] = (std::uint64_t{1} << j) | (p < 0 ? 0 : anc[std::size_t(p)]);
  }
  const std::uint64_t all = J == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << J) - 1;

  const std::size_t N = indices.size();
  PointJacobian& jac = out.jacobian;
  jac.offsets.resize(N + 1);
  jac.offsets[0] = 0;
  for (std::size_t i = 0; i < N; ++i) {
    const std::uint32_t v = indices[i];
    std::uint64_t mask = blend ? all : 0;
    for (std::uint32_t e = in.offsets[v]; e < in.offsets[v + 1]; ++e) mask |= anc[in.joints[e]];
    jac.offsets[i + 1] = jac.offsets[i] + std::uint32_t(std::popcount(mask));
  }
  jac.joints.resize(jac.offsets[N]);
  jac.blocks.resize(jac.offsets[N]);
  out.positions.resize(Eigen::Index(N), 3);

  Vec3d xs[64];
  double ws[64];
  std::uint64_t am[64];
  for (std::size_t i = 0; i < N; ++i) {
    const std::uint32_t v = indices[i];
    Eigen::Vector4d xh;
    xh.head<3>() = shaped.vertices.row(v).transpose();
    if (blend) xh.head<3>() += model.posedirs.middleRows(3 * Eigen::Index(v), 3) * feature;
    xh[3] = 1.0;
    const std::uint32_t e0 = in.offsets[v];
    const int n = int(in.offsets[v + 1] - e0);
    Mat34d M = Mat34d::Zero();
    std::uint64_t mask = blend ? all : 0;
    for (int e = 0; e < n; ++e) {
      const std::size_t k = in.joints[e0 + std::uint32_t(e)];
      ws[e] = in.weights[e0 + std::uint32_t(e)];
      am[e] = anc[k];
      mask |= am[e];
      xs[e] = kin.skinning[k] * xh;
      M += ws[e] * kin.skinning[k];
    }
    out.positions.row(Eigen::Index(i)) = (M * xh).transpose();
    const Mat3d B = M.leftCols<3>();
    std::uint32_t slot = jac.offsets[i];
    for (std::uint64_t rest = mask; rest != 0; rest &= rest - 1, ++slot) {
      const int m = std::countr_zero(rest);
      // lever = sum over influences in the subtree of m of w_e (x_e - p_m).
      Vec3d S = Vec3d::Zero();
      double wsum = 0.0;
      for (int e = 0; e < n; ++e) {
        const double w = double((am[e] >> m) & 1u) * ws[e];
        S += w * xs[e];
        wsum += w;
      }
      const Vec3d lever = S - wsum * kin.positions[std::size_t(m)];
      const Mat3d& Om = kin.angular[std::size_t(m)];
      Mat3d& b = jac.blocks[slot];
      for (int a = 0; a < 3; ++a) b.col(a) = Om.col(a).cross(lever);
      if (blend && m >= 1)
        b.noalias() += B * (model.posedirs.block<3, 9>(3 * Eigen::Index(v), 9 * (m - 1)) *
                            dfeature[std::size_t(m)]);
      jac.joints[slot] = static_cast<std::uint16_t>(m);
    }
  }
}

PosedPoints joints_with_jacobian(const BodyModel& model, const BodyPose& pose) {
  PosedPoints out;
  joint_jacobian(model, pose_kinematics(model, pose).kin, out);
  return out;
}

PosedPoints vertices_with_jacobian(const BodyModel& model, const BodyPose& pose,
                                   std::span<const std::uint32_t> indices) {
  const PoseKinematics p = pose_kinematics(model, pose);
  PosedPoints out;
  vertex_jacobian(model, p.shaped, p.kin, indices, out);
  return out;
}

std::vector<PosedPoints> vertex_jacobian_batch(const BodyModel& model, const ShapedBody& shaped,
                                               std::span<const FullPose> poses,
                                               std::span<const std::uint32_t> indices) {
  std::vector<PosedPoints> out;
  vertex_jacobian_batch(model, shaped, poses, indices, out);
  return out;
}

void vertex_jacobian_batch(const BodyModel& model, const ShapedBody& shaped,
                           std::span<const FullPose> poses, std::span<const std::uint32_t> indices,
                           std::vector<PosedPoints>& out) {
  const auto V = static_cast<std::uint32_t>(model.v_template.rows());
  for (std::uint32_t v : indices)
    MOGRAS_CHECK(v < V, "vertex index " << v << " out of range (" << V << " vertices)");
  for (const FullPose& p : poses)
    MOGRAS_CHECK(p.rotations.size() == model.parents.size(),
                 "pose has " << p.rotations.size() << " rotations, the model "
                             << model.parents.size() << " joints");
  MOGRAS_CHECK(model.influences.offsets.size() == std::size_t(V) + 1 &&
                   shaped.vertices.rows() == model.v_template.rows() &&
                   shaped.joints.size() == model.parents.size(),
               model.source << ": model not finalized or shaped body does not match");
  out.resize(poses.size());
  const auto n = static_cast<std::int64_t>(poses.size());
#pragma omp parallel
  {
    Kinematics k;
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      forward_kinematics(model, shaped, poses[std::size_t(i)], k);
      vertex_jacobian(model, shaped, k, indices, out[std::size_t(i)]);
    }
  }
}

}  // namespace mogras::body
