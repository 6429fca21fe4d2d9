#include "mogras/body/lbs.hpp"

#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "mogras/core/error.hpp"
#include "mogras/geometry/rotation.hpp"

namespace mogras::body {

namespace {

std::string shape_text(Eigen::Index r, Eigen::Index c) {
  std::ostringstream os;
  os << "(" << r << ", " << c << ")";
  return os.str();
}

void expect_shape(const BodyModel& m, const char* name, Eigen::Index rows, Eigen::Index cols,
                  Eigen::Index want_rows, Eigen::Index want_cols) {
  if (rows != want_rows || cols != want_cols)
    throw InputError(
        m.source, name,
        "expected shape " + shape_text(want_rows, want_cols) + ", got " + shape_text(rows, cols));
}

template <class M>
void expect_finite(const BodyModel& m, const char* name, const M& a) {
  if (!a.allFinite()) throw InputError(m.source, name, "expected finite values");
}

}  // namespace

int BodyModel::num_betas() const {
  return num_shape_space < 0 ? static_cast<int>(shapedirs.cols()) : num_shape_space;
}

int BodyModel::num_expression() const {
  return static_cast<int>(shapedirs.cols()) - num_betas();
}

void finalize(BodyModel& m) {
  const Eigen::Index V = m.v_template.rows();
  const Eigen::Index J = static_cast<Eigen::Index>(m.parents.size());
  if (V == 0) throw InputError(m.source, "v_template", "expected at least one vertex");
  if (J == 0 || J > 65535)
    throw InputError(m.source, "kintree_table",
                     "expected 1 to 65535 joints, got " + std::to_string(J));
  expect_finite(m, "v_template", m.v_template);
  if (m.parents[0] >= 0 && m.parents[0] < J)
    throw InputError(m.source, "kintree_table",
                     "joint 0 must be the root (parent -1 or out of range), got parent " +
                         std::to_string(m.parents[0]));
  m.parents[0] = -1;
  for (Eigen::Index j = 1; j < J; ++j) {
    const int p = m.parents[static_cast<std::size_t>(j)];
    if (p < 0 || p >= j)
      throw InputError(
          m.source, "kintree_table column " + std::to_string(j),
          "expected a parent index in [0, " + std::to_string(j) + "), got " + std::to_string(p));
  }
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (std::uint32_t i : m.faces[f])
      if (i >= V)
        throw InputError(m.source, "f row " + std::to_string(f),
                         "vertex index " + std::to_string(i) + " >= " + std::to_string(V));
  expect_shape(m, "J_regressor", m.J_regressor.rows(), m.J_regressor.cols(), J, V);
  for (Eigen::Index r = 0; r < m.J_regressor.outerSize(); ++r)
    for (SparseRowMatd::InnerIterator it(m.J_regressor, r); it; ++it)
      if (!std::isfinite(it.value()))
        throw InputError(m.source, "J_regressor", "expected finite values");
  expect_shape(m, "weights", m.weights.rows(), m.weights.cols(), V, J);
  expect_finite(m, "weights", m.weights);
  for (Eigen::Index v = 0; v < V; ++v) {
    const double sum = m.weights.row(v).sum();
    if (m.weights.row(v).minCoeff() < -1e-6 || std::abs(sum - 1.0) > 1e-4)
      throw InputError(m.source, "weights row " + std::to_string(v),
                       "expected non-negative weights summing to 1, sum is " + std::to_string(sum));
  }
  if (m.shapedirs.size() > 0) {
    expect_shape(m, "shapedirs", m.shapedirs.rows(), m.shapedirs.cols(), 3 * V, m.shapedirs.cols());
    expect_finite(m, "shapedirs", m.shapedirs);
  }
  if (m.num_shape_space < -1 || m.num_shape_space > m.shapedirs.cols())
    throw InputError(m.source, "shapedirs",
                     "number of shape components " + std::to_string(m.num_shape_space) +
                         " exceeds the " + std::to_string(m.shapedirs.cols()) + " columns");
  if (m.posedirs.size() > 0) {
    expect_shape(m, "posedirs", m.posedirs.rows(), m.posedirs.cols(), 3 * V, 9 * (J - 1));
    expect_finite(m, "posedirs", m.posedirs);
  }
  const auto check_hand = [&](const char* cname, const Eigen::MatrixXd& c, const char* mname,
                              const Eigen::VectorXd& mean) {
    if (c.size() > 0) {
      expect_shape(m, cname, c.rows(), c.cols(), 45, 45);
      expect_finite(m, cname, c);
    }
    if (mean.size() > 0) {
      expect_shape(m, mname, mean.rows(), 1, 45, 1);
      expect_finite(m, mname, mean);
    }
  };
  check_hand("hands_componentsl", m.hands_components_l, "hands_meanl", m.hands_mean_l);
  check_hand("hands_componentsr", m.hands_components_r, "hands_meanr", m.hands_mean_r);

  SkinInfluences& s = m.influences;
  s.width = 0;
  s.offsets.assign(1, 0);
  s.joints.clear();
  s.weights.clear();
  for (Eigen::Index v = 0; v < V; ++v) {
    for (Eigen::Index j = 0; j < J; ++j)
      if (m.weights(v, j) != 0.0) {
        s.joints.push_back(static_cast<std::uint16_t>(j));
        s.weights.push_back(m.weights(v, j));
      }
    s.offsets.push_back(static_cast<std::uint32_t>(s.joints.size()));
    s.width = std::max(s.width, int(s.offsets[std::size_t(v) + 1] - s.offsets[std::size_t(v)]));
  }
  s.padded_joints.clear();
  s.padded_weights.clear();
  if (s.width <= SkinInfluences::kMaxPaddedInfluences) {
    const auto w = std::size_t(s.width);
    s.padded_joints.assign(std::size_t(V) * w, 0);
    s.padded_weights.assign(std::size_t(V) * w, 0.0);
    for (std::size_t v = 0; v < std::size_t(V); ++v)
      for (std::uint32_t e = s.offsets[v]; e < s.offsets[v + 1]; ++e) {
        s.padded_joints[v * w + (e - s.offsets[v])] = s.joints[e];
        s.padded_weights[v * w + (e - s.offsets[v])] = s.weights[e];
      }
  }
}

FullPose full_pose(const BodyPose& p) {
  FullPose f;
  f.transl = p.transl;
  f.rotations.reserve(kNumJoints);
  f.rotations.push_back(p.global_orient);
  for (const auto& r : p.body) f.rotations.push_back(r);
  f.rotations.push_back(p.jaw);
  f.rotations.push_back(p.leye);
  f.rotations.push_back(p.reye);
  for (const auto& r : p.left_hand) f.rotations.push_back(r);
  for (const auto& r : p.right_hand) f.rotations.push_back(r);
  return f;
}

BodyPose body_pose(const FullPose& f) {
  MOGRAS_CHECK(f.rotations.size() == kNumJoints,
               "an SMPL-X pose has " << kNumJoints << " rotations, got " << f.rotations.size());
  BodyPose p;
  p.transl = f.transl;
  p.global_orient = f.rotations[0];
  for (int i = 0; i < kNumBodyJoints; ++i) p.body[i] = f.rotations[1 + i];
  p.jaw = f.rotations[kJaw];
  p.leye = f.rotations[kLeftEye];
  p.reye = f.rotations[kRightEye];
  for (int i = 0; i < kNumHandJoints; ++i) {
    p.left_hand[i] = f.rotations[kLeftHandFirst + i];
    p.right_hand[i] = f.rotations[kRightHandFirst + i];
  }
  return p;
}

Eigen::VectorXd to_vector(const FullPose& pose) {
  Eigen::VectorXd x(3 + 3 * pose.rotations.size());
  x.head<3>() = pose.transl;
  for (std::size_t k = 0; k < pose.rotations.size(); ++k)
    x.segment<3>(3 + 3 * k) = pose.rotations[k];
  return x;
}

FullPose from_vector(const Eigen::VectorXd& x) {
  MOGRAS_CHECK(x.size() >= 3 && x.size() % 3 == 0,
               "a pose vector has 3 + 3 J entries, got " << x.size());
  FullPose p;
  p.transl = x.head<3>();
  for (Eigen::Index i = 3; i < x.size(); i += 3) p.rotations.push_back(x.segment<3>(i));
  return p;
}

namespace {
const Eigen::MatrixXd& hand_components(const BodyModel& m, Side side) {
  const Eigen::MatrixXd& c = side == Side::left ? m.hands_components_l : m.hands_components_r;
  MOGRAS_CHECK(c.rows() == 45 && c.cols() == 45, m.source << ": the model has no "
                                                          << (side == Side::left ? "left" : "right")
                                                          << " hand PCA components");
  return c;
}
Eigen::VectorXd hand_mean(const BodyModel& m, Side side, bool add_mean) {
  if (!add_mean) return Eigen::VectorXd::Zero(45);
  const Eigen::VectorXd& mean = side == Side::left ? m.hands_mean_l : m.hands_mean_r;
  MOGRAS_CHECK(mean.size() == 45, m.source << ": the model has no hand mean");
  return mean;
}
}  // namespace

std::array<Vec3d, kNumHandJoints> hand_pose_from_pca(const BodyModel& model, Side side,
                                                     std::span<const double> coeffs,
                                                     bool add_mean) {
  const Eigen::MatrixXd& c = hand_components(model, side);
  MOGRAS_CHECK(coeffs.size() <= 45, "at most 45 hand PCA coefficients, got " << coeffs.size());
  Eigen::VectorXd theta = hand_mean(model, side, add_mean);
  for (std::size_t i = 0; i < coeffs.size(); ++i)
    theta += coeffs[i] * c.row(static_cast<Eigen::Index>(i)).transpose();
  std::array<Vec3d, kNumHandJoints> out;
  for (int j = 0; j < kNumHandJoints; ++j) out[j] = theta.segment<3>(3 * j);
  return out;
}

std::vector<double> hand_pca_from_pose(const BodyModel& model, Side side,
                                       const std::array<Vec3d, kNumHandJoints>& hand,
                                       int num_coeffs, bool add_mean) {
  const Eigen::MatrixXd& c = hand_components(model, side);
  MOGRAS_CHECK(num_coeffs >= 1 && num_coeffs <= 45,
               "number of hand PCA coefficients " << num_coeffs << " outside 1..45");
  Eigen::VectorXd theta(45);
  for (int j = 0; j < kNumHandJoints; ++j) theta.segment<3>(3 * j) = hand[j];
  theta -= hand_mean(model, side, add_mean);
  const Eigen::MatrixXd basis = c.topRows(num_coeffs).transpose();  // 45 x n
  const Eigen::VectorXd x = basis.colPivHouseholderQr().solve(theta);
  return std::vector<double>(x.data(), x.data() + x.size());
}

ShapedBody shape_body(const BodyModel& m, std::span<const double> betas,
                      std::span<const double> expression) {
  ShapedBody s;
  shape_body(m, betas, expression, s);
  return s;
}

void shape_body(const BodyModel& m, std::span<const double> betas,
                std::span<const double> expression, ShapedBody& s) {
  const int nb = m.num_betas(), ne = m.num_expression();
  MOGRAS_CHECK(betas.size() <= static_cast<std::size_t>(nb),
               m.source << ": " << betas.size() << " betas given, the model has " << nb);
  MOGRAS_CHECK(expression.size() <= static_cast<std::size_t>(ne),
               m.source << ": " << expression.size()
                        << " expression coefficients given, the model has " << ne);
  s.vertices = m.v_template;
  // v_shaped[v, c] += shapedirs[3 v + c, :n] . betas + shapedirs[3 v + c, nb : nb + e] . expr
  if (!betas.empty() || !expression.empty()) {
    const Eigen::Index rows = m.shapedirs.rows(), cols = m.shapedirs.cols();
    const double* sd = m.shapedirs.data();
    double* out = s.vertices.data();
    for (Eigen::Index r = 0; r < rows; ++r) {
      const double* row = sd + r * cols;
      double acc = 0.0;
      for (std::size_t i = 0; i < betas.size(); ++i) acc += row[i] * betas[i];
      for (std::size_t i = 0; i < expression.size(); ++i)
        acc += row[nb + Eigen::Index(i)] * expression[i];
      out[r] += acc;
    }
  }
  s.joints.resize(static_cast<std::size_t>(m.J_regressor.rows()));
  for (Eigen::Index j = 0; j < m.J_regressor.outerSize(); ++j) {
    Vec3d acc = Vec3d::Zero();
    for (SparseRowMatd::InnerIterator it(m.J_regressor, j); it; ++it)
      acc += it.value() * s.vertices.row(it.col()).transpose();
    s.joints[static_cast<std::size_t>(j)] = acc;
  }
}

void forward_kinematics(const BodyModel& m, const ShapedBody& shaped, const FullPose& pose,
                        Kinematics& k) {
  const std::size_t J = m.parents.size();
  MOGRAS_CHECK(pose.rotations.size() == J,
               "pose has " << pose.rotations.size() << " rotations, the model " << J << " joints");
  MOGRAS_CHECK(shaped.joints.size() == J, "shaped body does not match the model");
  k.local.resize(J);
  k.world.resize(J);
  k.positions.resize(J);
  k.skinning.resize(J);
  k.angular.resize(J);
  k.pose_feature.resize(9 * (J - 1));
  k.transl = pose.transl;
  for (std::size_t j = 0; j < J; ++j) {
    const Vec3d& theta = pose.rotations[j];
    const Mat3d R = geometry::rodrigues(theta);
    const Mat3d Jl = geometry::left_jacobian(theta);
    k.local[j] = R;
    const int p = m.parents[j];
    if (p < 0) {
      k.world[j] = R;
      k.positions[j] = shaped.joints[j];
      k.angular[j] = Jl;
    } else {
      const auto pj = static_cast<std::size_t>(p);
      k.world[j] = k.world[pj] * R;
      // Parent positions already include transl.
      k.positions[j] = k.positions[pj] + k.world[pj] * (shaped.joints[j] - shaped.joints[pj]);
      k.angular[j] = k.world[pj] * Jl;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          k.pose_feature[9 * (j - 1) + 3 * r + c] = R(r, c) - (r == c ? 1.0 : 0.0);
    }
    if (p < 0) k.positions[j] += pose.transl;
    k.skinning[j].leftCols<3>() = k.world[j];
    k.skinning[j].col(3) = k.positions[j] - k.world[j] * shaped.joints[j];
  }
}

PoseKinematics pose_kinematics(const BodyModel& model, const BodyPose& pose) {
  PoseKinematics p;
  p.shaped = shape_body(model, pose.betas, pose.expression);
  forward_kinematics(model, p.shaped, full_pose(pose), p.kin);
  return p;
}

std::vector<Vec3d> pose_joints(const BodyModel& model, const BodyPose& pose) {
  return pose_kinematics(model, pose).kin.positions;
}

namespace {

// The blended transform of vertex v and its posed position (CSR: any number of influences).
inline Vec3d skin_vertex(const SkinInfluences& in, const std::vector<Mat34d>& A, std::size_t v,
                         const Vec3d& x) {
  Mat34d M = Mat34d::Zero();
  for (std::uint32_t i = in.offsets[v]; i < in.offsets[v + 1]; ++i)
    M += in.weights[i] * A[in.joints[i]];
  return M.leftCols<3>() * x + M.col(3);
}

// The same over the padded influences, K per vertex, without branches. Padding adds 0 * A_0,
// so the result equals skin_vertex's up to the rounding of the
// summation order.
template <int K>
inline Vec3d skin_vertex_padded(const SkinInfluences& in, const std::vector<Mat34d>& A,
                                std::size_t v, const Vec3d& x) {
  const std::uint16_t* j = in.padded_joints.data() + v * K;
  const double* w = in.padded_weights.data() + v * K;
  // M = sum_i w_i A_i over the 12 column-major entries, then M [x; 1].
  double M[12];
  const double* a0 = A[j[0]].data();
  for (int t = 0; t < 12; ++t) M[t] = w[0] * a0[t];
  for (int i = 1; i < K; ++i) {
    const double* ai = A[j[i]].data();
    for (int t = 0; t < 12; ++t) M[t] += w[i] * ai[t];
  }
  return Vec3d(M[0] * x[0] + M[3] * x[1] + M[6] * x[2] + M[9],
               M[1] * x[0] + M[4] * x[1] + M[7] * x[2] + M[10],
               M[2] * x[0] + M[5] * x[1] + M[8] * x[2] + M[11]);
}

// Calls f(skin) with skin(v, x) the fastest skinning kernel for the model.
template <class F>
void with_skinning(const SkinInfluences& in, const std::vector<Mat34d>& A, F&& f) {
  const auto padded = [&]<int K>() {
    f([&](std::size_t v, const Vec3d& x) { return skin_vertex_padded<K>(in, A, v, x); });
  };
  switch (in.padded_joints.empty() ? 0 : in.width) {
    case 1:
      padded.template operator()<1>();
      break;
    case 2:
      padded.template operator()<2>();
      break;
    case 3:
      padded.template operator()<3>();
      break;
    case 4:
      padded.template operator()<4>();
      break;
    case 5:
      padded.template operator()<5>();
      break;
    case 6:
      padded.template operator()<6>();
      break;
    case 7:
      padded.template operator()<7>();
      break;
    case 8:
      padded.template operator()<8>();
      break;
    default:
      f([&](std::size_t v, const Vec3d& x) { return skin_vertex(in, A, v, x); });
  }
}

void check_ready(const BodyModel& m, const ShapedBody& s) {
  MOGRAS_CHECK(m.influences.offsets.size() == static_cast<std::size_t>(m.num_vertices()) + 1,
               m.source << ": body model used before finalize()");
  MOGRAS_CHECK(s.vertices.rows() == m.v_template.rows(), "shaped body does not match the model");
}

}  // namespace

void pose_vertices(const BodyModel& m, const ShapedBody& s, const Kinematics& k, RowMatX3d& out) {
  check_ready(m, s);
  const Eigen::Index V = m.v_template.rows();
  out.resize(V, 3);
  Eigen::VectorXd offset;
  if (m.posedirs.size() > 0) {
    const Eigen::Map<const Eigen::VectorXd> f(k.pose_feature.data(),
                                              Eigen::Index(k.pose_feature.size()));
    offset = m.posedirs * f;
  }
  with_skinning(m.influences, k.skinning, [&](auto&& skin) {
    if (offset.size() > 0) {
      for (Eigen::Index v = 0; v < V; ++v)
        out.row(v) = skin(std::size_t(v), s.vertices.row(v).transpose() + offset.segment<3>(3 * v))
                         .transpose();
    } else {
      for (Eigen::Index v = 0; v < V; ++v)
        out.row(v) = skin(std::size_t(v), s.vertices.row(v).transpose()).transpose();
    }
  });
}

void pose_vertices(const BodyModel& m, const ShapedBody& s, const Kinematics& k,
                   std::span<const std::uint32_t> indices, RowMatX3d& out) {
  check_ready(m, s);
  const auto V = static_cast<std::uint32_t>(m.v_template.rows());
  for (std::uint32_t v : indices)
    MOGRAS_CHECK(v < V, "vertex index " << v << " out of range (" << V << " vertices)");
  out.resize(Eigen::Index(indices.size()), 3);
  const bool blend = m.posedirs.size() > 0;
  const Eigen::Map<const Eigen::VectorXd> f(k.pose_feature.data(),
                                            Eigen::Index(k.pose_feature.size()));
  with_skinning(m.influences, k.skinning, [&](auto&& skin) {
    for (std::size_t i = 0; i < indices.size(); ++i) {
      const std::uint32_t v = indices[i];
      Vec3d x = s.vertices.row(v).transpose();
      if (blend) x += m.posedirs.middleRows(3 * Eigen::Index(v), 3) * f;
      out.row(Eigen::Index(i)) = skin(v, x).transpose();
    }
  });
}

RowMatX3d pose_vertices(const BodyModel& model, const BodyPose& pose) {
  const PoseKinematics p = pose_kinematics(model, pose);
  RowMatX3d out;
  pose_vertices(model, p.shaped, p.kin, out);
  return out;
}

RowMatX3d pose_vertices(const BodyModel& model, const BodyPose& pose,
                        std::span<const std::uint32_t> indices) {
  const PoseKinematics p = pose_kinematics(model, pose);
  RowMatX3d out;
  pose_vertices(model, p.shaped, p.kin, indices, out);
  return out;
}

std::vector<RowMatX3d> pose_vertices_batch(const BodyModel& model, const ShapedBody& shaped,
                                           std::span<const FullPose> poses) {
  std::vector<RowMatX3d> out;
  pose_vertices_batch(model, shaped, poses, out);
  return out;
}

void pose_vertices_batch(const BodyModel& model, const ShapedBody& shaped,
                         std::span<const FullPose> poses, std::vector<RowMatX3d>& out) {
  check_ready(model, shaped);
  for (const FullPose& p : poses)
    MOGRAS_CHECK(p.rotations.size() == model.parents.size(),
                 "pose has " << p.rotations.size() << " rotations, the model "
                             << model.parents.size() << " joints");
  out.resize(poses.size());
  const auto n = static_cast<std::int64_t>(poses.size());
#pragma omp parallel
  {
    Kinematics k;
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      forward_kinematics(model, shaped, poses[std::size_t(i)], k);
      pose_vertices(model, shaped, k, out[std::size_t(i)]);
    }
  }
}

std::vector<RowMatX3d> pose_vertices_batch(const BodyModel& model,
                                           std::span<const BodyPose> poses) {
  for (const BodyPose& p : poses) {
    MOGRAS_CHECK(p.betas.size() <= std::size_t(model.num_betas()) &&
                     p.expression.size() <= std::size_t(model.num_expression()),
                 model.source << ": a pose has more shape/expression coefficients ("
                              << p.betas.size() << "/" << p.expression.size()
                              << ") than the model (" << model.num_betas() << "/"
                              << model.num_expression() << ")");
  }
  MOGRAS_CHECK(model.parents.size() == kNumJoints,
               model.source << ": SMPL-X poses need a 55-joint model");
  MOGRAS_CHECK(model.influences.offsets.size() == std::size_t(model.num_vertices()) + 1,
               model.source << ": body model used before finalize()");
  std::vector<RowMatX3d> out(poses.size());
  const auto n = static_cast<std::int64_t>(poses.size());
#pragma omp parallel
  {
    Kinematics k;
    ShapedBody s;
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      const BodyPose& p = poses[std::size_t(i)];
      shape_body(model, p.betas, p.expression, s);
      forward_kinematics(model, s, full_pose(p), k);
      pose_vertices(model, s, k, out[std::size_t(i)]);
    }
  }
  return out;
}

RowMatX3d pose_vertices_reference(const BodyModel& m, const FullPose& pose,
                                  std::span<const double> betas) {
  const Eigen::Index V = m.v_template.rows();
  const Eigen::Index J = Eigen::Index(m.parents.size());
  MOGRAS_CHECK(Eigen::Index(pose.rotations.size()) == J, "pose does not match the model");
  MOGRAS_CHECK(Eigen::Index(betas.size()) <= m.shapedirs.cols(), "too many betas");
  // Shape blend shapes over every column (betas then expression, zero-padded).
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m.shapedirs.cols());
  for (std::size_t i = 0; i < betas.size(); ++i) b[Eigen::Index(i)] = betas[i];
  Eigen::MatrixXd v_shaped = m.v_template;
  if (m.shapedirs.cols() > 0) {
    const Eigen::VectorXd d = m.shapedirs * b;
    for (Eigen::Index v = 0; v < V; ++v)
      for (int c = 0; c < 3; ++c) v_shaped(v, c) += d[3 * v + c];
  }
  const Eigen::MatrixXd Jr = Eigen::MatrixXd(m.J_regressor) * v_shaped;
  std::vector<Mat3d> R(static_cast<std::size_t>(J));
  for (Eigen::Index j = 0; j < J; ++j) {
    const Vec3d& t = pose.rotations[std::size_t(j)];
    const double angle = t.norm();
    R[std::size_t(j)] =
        angle > 0.0 ? Mat3d(Eigen::AngleAxisd(angle, t / angle)) : Mat3d::Identity();
  }
  Eigen::MatrixXd v_posed = v_shaped;
  if (m.posedirs.size() > 0) {
    Eigen::VectorXd feature(9 * (J - 1));
    for (Eigen::Index j = 1; j < J; ++j)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          feature[9 * (j - 1) + 3 * r + c] = R[std::size_t(j)](r, c) - (r == c ? 1.0 : 0.0);
    const Eigen::VectorXd d = m.posedirs * feature;
    for (Eigen::Index v = 0; v < V; ++v)
      for (int c = 0; c < 3; ++c) v_posed(v, c) += d[3 * v + c];
  }
  std::vector<Mat4d> G(static_cast<std::size_t>(J)), A(static_cast<std::size_t>(J));
  for (Eigen::Index j = 0; j < J; ++j) {
    const int p = m.parents[std::size_t(j)];
    Mat4d T = Mat4d::Identity();
    T.topLeftCorner<3, 3>() = R[std::size_t(j)];
    const Vec3d rel =
        p < 0 ? Vec3d(Jr.row(j).transpose()) : Vec3d((Jr.row(j) - Jr.row(p)).transpose());
    T.topRightCorner<3, 1>() = rel;
    G[std::size_t(j)] = p < 0 ? T : Mat4d(G[std::size_t(p)] * T);
    Eigen::Vector4d jh;
    jh << Jr.row(j).transpose(), 0.0;
    A[std::size_t(j)] = G[std::size_t(j)];
    A[std::size_t(j)].col(3) -= G[std::size_t(j)] * jh;
  }
  RowMatX3d out(V, 3);
  for (Eigen::Index v = 0; v < V; ++v) {
    Mat4d T = Mat4d::Zero();
    for (Eigen::Index j = 0; j < J; ++j) T += m.weights(v, j) * A[std::size_t(j)];
    Eigen::Vector4d x;
    x << v_posed.row(v).transpose(), 1.0;
    out.row(v) = ((T * x).head<3>() + pose.transl).transpose();
  }
  return out;
}

RowMatX3d pose_vertices_reference(const BodyModel& model, const BodyPose& pose) {
  // Expression coefficients sit after the shape space in shapedirs.
  std::vector<double> b(std::size_t(model.num_betas()) + pose.expression.size(), 0.0);
  MOGRAS_CHECK(pose.betas.size() <= std::size_t(model.num_betas()), "too many betas");
  std::copy(pose.betas.begin(), pose.betas.end(), b.begin());
  std::copy(pose.expression.begin(), pose.expression.end(),
            b.begin() + std::ptrdiff_t(model.num_betas()));
  return pose_vertices_reference(model, full_pose(pose), b);
}

}  // namespace mogras::body
