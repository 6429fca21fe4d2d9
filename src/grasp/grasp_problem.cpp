#include "mogras/grasp/grasp_problem.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include "mogras/body/joint_limits.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/parallel_for.hpp"
#include "mogras/core/timer.hpp"

// The rules in full (moved here from mogras/grasp/grasp_problem.hpp; docs/ has the
// user-facing description).
//
// Scene-aware full-body grasp synthesis as one bounded nonlinear least-squares problem
// (least_squares.hpp) over the free pose parameters of pose_parameters.hpp (transl, global
// orientation, 21 body joints, the right hand's 15 joints; the left hand, jaw and eyes stay at
// the start pose). World frame: +Z up, floor at z = 0, metres.
//
// Residual blocks, in row order (w = the block's weight in GraspWeights; h = smooth hinge
// h(s) = 0 (s <= 0), s^2 / (2 d) (0 < s < d), s - d / 2 (s >= d), d = hinge_width; phi_o =
// object SDF (negative inside), phi_s = scene SDF; v = posed vertex in the world):
//  contact          per template contact vertex c:  w phi_o(v_c)
//  palm_target       3 rows: w (v_palm - p*), the pre-grasp point p* = centre - a (t_s +
//                    pregrasp_offset[template]), t_s the distance from the object centre to
//                    its surface along -a (zero weight by default: used by the pre-grasp
//                    stage of solve_grasps)
//  hand_object       per right-hand vertex:           w h(hand_margin - phi_o(v))
//  body_object       per collision vertex off the right hand: w h(body_margin - phi_o(v))
//  body_scene        per collision vertex:            w h(scene_margin - phi_s(v)) (no rows
//                    without a scene field)
//  floor_contact     per sole sample (standing only): w (v_z - f(v_x, v_y))
//  floor_penetration per collision vertex:            w h(f(v_x, v_y) - v_z)
//  with f the local floor surface (inputs.floor_surface, bilinear; 0 without one)
//  prior            per free rotation component:     w_j (theta - theta_prior), w_j by joint
//                    class (global orientation, reaching arm, other arm, other body joints, hand)
//  gaze             3 rows: w (d_head - u), d_head = the head joint's rotation applied to its
//                    rest +Z, u = unit vector from the posed gaze origin to the object centre
//  wrist            3 rows: w (n_palm - a), n_palm = the right wrist's rotation applied to the
//                    rest palm normal, a = the approach direction
//  balance          1 row: w h(|c_xy - f_xy| - support_radius), c = centre of mass (joint
//                    masses of grasp_body.hpp), f = mean of the ankle and foot joints
//  continuity       2 rows: w (transl_xy - root_target_xy)
//  self_penetration  per capsule pair: w h(r_a + r_b - segment distance)
// Every Jacobian is analytic (body/jacobian.hpp for vertices; rotations of attached vectors
// and points from Kinematics::angular). Joint limits (body::smplx_joint_limits) are box bounds
// of the solver when options.joint_limits. Rows of inactive hinges are zero with no entries.

namespace mogras::grasp {

using namespace mogras::body;

std::string_view block_name(Block b) {
  static constexpr std::array<std::string_view, kNumBlocks> names = {
      "contact",       "palm_target",       "hand_object",     "body_object", "body_scene",
      "floor_contact", "floor_penetration", "prior",           "gaze",        "wrist",
      "balance",       "continuity",        "self_penetration"};
  return names[static_cast<int>(b)];
}

double& GraspWeights::operator[](Block b) {
  switch (b) {
    case Block::contact:
      return contact;
    case Block::palm_target:
      return palm_target;
    case Block::hand_object:
      return hand_object;
    case Block::body_object:
      return body_object;
    case Block::body_scene:
      return body_scene;
    case Block::floor_contact:
      return floor_contact;
    case Block::floor_penetration:
      return floor_penetration;
    case Block::prior:
      return prior_body;
    case Block::gaze:
      return gaze;
    case Block::wrist:
      return wrist;
    case Block::balance:
      return balance;
    case Block::continuity:
      return continuity;
    case Block::self_penetration:
      return self_penetration;
  }
  return contact;
}

double GraspObject::value_and_gradient(const Vec3d& p, Vec3d& gradient) const {
  const Vec3d q = rotation.transpose() * (p - translation);
  Vec3d gq;
  const double v = sdf->value_and_gradient(q, gq);
  gradient = rotation * gq;
  return v;
}

GraspObject make_grasp_object(const geometry::TriMesh& mesh, const geometry::DistanceField& sdf,
                              const Mat3d& rotation, const Vec3d& translation) {
  MOGRAS_CHECK(!sdf.empty(), "make_grasp_object: empty object distance field");
  MOGRAS_CHECK(!mesh.vertices.empty(), "make_grasp_object: object mesh without vertices");
  GraspObject o;
  o.sdf = &sdf;
  o.rotation = rotation;
  o.translation = translation;
  Box3d local;
  for (const Vec3f& v : mesh.vertices) {
    local.extend(v.cast<double>());
    o.bounds.extend(rotation * v.cast<double>() + translation);
  }
  o.centre = rotation * (0.5 * (local.lo + local.hi)) + translation;
  return o;
}

GraspInputs default_grasp_inputs(const GraspBody& body, const FullPose& start,
                                 const GraspObject& object,
                                 const geometry::DistanceField* scene_sdf,
                                 const TemplateChoiceOptions& choice) {
  GraspInputs in;
  in.start = start;
  in.object = object;
  in.scene_sdf = scene_sdf;
  in.grasp_template = make_template(choose_grasp_kind(object.bounds, choice));
  const Vec3d root = start.transl + body.shaped.joints[kPelvis];
  in.approach = horizontal_approach(root, object.centre);
  in.root_target = start.transl;
  return in;
}

namespace {

inline double hinge(double s, double d, double& derivative) {
  if (s <= 0.0) {
    derivative = 0.0;
    return 0.0;
  }
  if (s < d) {
    derivative = s / d;
    return 0.5 * s * s / d;
  }
  derivative = 1.0;
  return s - 0.5 * d;
}

std::vector<int> local_indices(const std::vector<std::uint32_t>& sorted_union,
                               const std::vector<std::uint32_t>& list) {
  std::vector<int> out;
  out.reserve(list.size());
  for (std::uint32_t v : list)
    out.push_back(
        int(std::lower_bound(sorted_union.begin(), sorted_union.end(), v) - sorted_union.begin()));
  return out;
}

}  // namespace

GraspProblem::GraspProblem(const GraspBody& body, const GraspInputs& inputs,
                           const GraspOptions& options)
    : body_(&body), inputs_(inputs), options_(options) {
  MOGRAS_CHECK(body.model != nullptr, "GraspProblem: GraspBody without a model");
  MOGRAS_CHECK(inputs.object.sdf != nullptr && !inputs.object.sdf->empty(),
               "GraspProblem: the object has no distance field");
  MOGRAS_CHECK(inputs.start.rotations.size() == std::size_t(kNumJoints),
               "GraspProblem: the start pose must have 55 rotations");
  MOGRAS_CHECK(std::abs(inputs.approach.norm() - 1.0) < 1e-6,
               "GraspProblem: the approach direction must be a unit vector");
  MOGRAS_CHECK(options.hinge_width > 0, "GraspProblem: hinge_width must be positive");
  if (inputs_.prior.rotations.empty()) inputs_.prior = inputs_.start;
  MOGRAS_CHECK(inputs_.prior.rotations.size() == std::size_t(kNumJoints),
               "GraspProblem: the prior pose must have 55 rotations");
  params_ = grasp_pose_parameters(inputs_.start);
  const int n = params_.size();

  for (int f = 0; f < 5; ++f)
    if (inputs_.grasp_template.fingers[f]) contact_vertices_.push_back(body.fingertip_contact[f]);
  if (inputs_.grasp_template.palm) contact_vertices_.push_back(body.palm_centre);

  for (const VertexList* list :
       {static_cast<const VertexList*>(&contact_vertices_), &body.hand_vertices,
        &body.body_vertices, &body.collision_vertices, &body.sole_vertices})
    union_.insert(union_.end(), list->begin(), list->end());
  union_.push_back(body.palm_centre);
  std::sort(union_.begin(), union_.end());
  union_.erase(std::unique(union_.begin(), union_.end()), union_.end());
  contact_u_ = local_indices(union_, contact_vertices_);
  hand_u_ = local_indices(union_, body.hand_vertices);
  body_u_ = local_indices(union_, body.body_vertices);
  collision_u_ = local_indices(union_, body.collision_vertices);
  sole_u_ = local_indices(union_, body.sole_vertices);
  palm_u_ = local_indices(union_, {body.palm_centre})[0];

  // Pre-grasp point: from the object centre along -approach to the surface, then the offset.
  {
    const GraspObject& o = inputs_.object;
    Vec3d g;
    auto phi = [&](double t) { return o.value_and_gradient(o.centre - t * inputs_.approach, g); };
    double lo = 0.0, hi = 0.0;
    if (phi(0.0) < 0.0) {
      hi = 0.001;
      while (phi(hi) < 0.0 && hi < 1.0) {
        lo = hi;
        hi *= 1.5;
      }
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (phi(mid) < 0.0 ? lo : hi) = mid;
      }
    }
    const double offset = options_.pregrasp_offset[static_cast<int>(inputs_.grasp_template.kind)];
    pregrasp_point_ = o.centre - (hi + offset) * inputs_.approach;
  }

  // Prior rows: every free rotation component.
  const Eigen::VectorXd prior_full = to_vector(inputs_.prior);
  for (int k = 0; k < n; ++k) {
    const int f = params_.full_index[k];
    if (f < 3) continue;
    prior_columns_.push_back(k);
    prior_values_.push_back(prior_full[f]);
  }
  set_weights(options_.weights);

  std::array<int, kNumBlocks> counts;
  counts.fill(-1);
  auto count = [&](Block b, std::size_t c) { counts[static_cast<int>(b)] = int(c); };
  count(Block::contact, contact_u_.size());
  count(Block::palm_target, 3);
  count(Block::hand_object, hand_u_.size());
  count(Block::body_object, body_u_.size());
  count(Block::body_scene, inputs_.scene_sdf ? collision_u_.size() : 0);
  count(Block::floor_contact, options_.standing ? sole_u_.size() : 0);
  count(Block::floor_penetration, collision_u_.size());
  count(Block::prior, prior_columns_.size());
  count(Block::gaze, 3);
  count(Block::wrist, 3);
  count(Block::balance, 1);
  count(Block::continuity, 2);
  count(Block::self_penetration, body.capsule_pairs.size());
  for (int c : counts) MOGRAS_CHECK(c >= 0, "GraspProblem: a block without a row count");
  for (int b = 0; b < kNumBlocks; ++b) {
    rows_[b] = {num_rows_, num_rows_ + counts[b]};
    num_rows_ += counts[b];
  }

  const double inf = std::numeric_limits<double>::infinity();
  lower_ = Eigen::VectorXd::Constant(n, -inf);
  upper_ = Eigen::VectorXd::Constant(n, inf);
  if (options_.joint_limits) {
    const auto& limits = smplx_joint_limits();
    for (int k = 0; k < n; ++k) {
      const int f = params_.full_index[k];
      if (f < 3) continue;
      const int j = (f - 3) / 3, a = (f - 3) % 3;
      if (j == kPelvis) continue;
      lower_[k] = limits[j].lower[a];
      upper_[k] = limits[j].upper[a];
      if (a == 0 && (j == kLeftKnee || j == kRightKnee))
        lower_[k] = std::max(lower_[k], options_.min_knee_flexion);
    }
  }

  rowbuf_ = Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(n, 3);
  mark_.assign(n, 0);
  touched_.reserve(n);
  active_of_u_.assign(union_.size(), -1);
  active_.reserve(union_.size() + 64);
  vrows_.reserve(num_rows_);
}

void GraspProblem::set_weights(const GraspWeights& w) {
  options_.weights = w;
  prior_weights_.resize(prior_columns_.size());
  for (std::size_t k = 0; k < prior_columns_.size(); ++k) {
    const int j = (params_.full_index[prior_columns_[k]] - 3) / 3;
    double wj = w.prior_body;
    if (j == kPelvis)
      wj = w.prior_global;
    else if (j == kRightCollar || j == kRightShoulder || j == kRightElbow || j == kRightWrist)
      wj = w.prior_reach_arm;
    else if (j == kLeftCollar || j == kLeftShoulder || j == kLeftElbow || j == kLeftWrist)
      wj = w.prior_other_arm;
    else if (kRightHandJoints.contains(j))
      wj = w.prior_hand;
    prior_weights_[k] = wj;
  }
}

Eigen::VectorXd GraspProblem::initial_point() const {
  return params_.free_values(inputs_.start).cwiseMax(lower_).cwiseMin(upper_);
}

void GraspProblem::bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  lower = lower_;
  upper = upper_;
}

std::array<double, kNumBlocks> GraspProblem::block_costs(const Eigen::VectorXd& r) const {
  std::array<double, kNumBlocks> c{};
  for (int b = 0; b < kNumBlocks; ++b)
    c[b] = 0.5 * r.segment(rows_[b].first, rows_[b].second - rows_[b].first).squaredNorm();
  return c;
}

// --- Jacobian row assembly: rowbuf_ holds up to 3 rows (columns of rowbuf_) ---------------

void GraspProblem::add_point(int a, const Vec3d& coeff) {
  auto acc = [&](int col, double v) {
    if (col < 0) return;
    if (!mark_[col]) {
      mark_[col] = 1;
      touched_.push_back(col);
    }
    rowbuf_(col, 0) += v;
  };
  for (int c = 0; c < 3; ++c) acc(params_.transl_column(c), coeff[c]);
  const PointJacobian& pj = vjac_.jacobian;
  for (std::uint32_t b = pj.offsets[a]; b < pj.offsets[a + 1]; ++b) {
    const Vec3d g = pj.blocks[b].transpose() * coeff;
    const int j = pj.joints[b];
    for (int i = 0; i < 3; ++i) acc(params_.rotation_column(j, i), g[i]);
  }
}

void GraspProblem::add_attached_point(int joint, const Vec3d& q, const Mat3d& M) {
  auto acc = [&](int col, const Vec3d& v) {
    if (col < 0) return;
    if (!mark_[col]) {
      mark_[col] = 1;
      touched_.push_back(col);
    }
    rowbuf_.row(col) += v.transpose();
  };
  for (int c = 0; c < 3; ++c) acc(params_.transl_column(c), M.col(c));
  const auto& parents = body_->model->parents;
  for (int k = joint; k >= 0; k = parents[k]) {
    const Vec3d arm = q - kin_.positions[k];
    for (int i = 0; i < 3; ++i) {
      const int col = params_.rotation_column(k, i);
      if (col < 0) continue;
      acc(col, M * kin_.angular[k].col(i).cross(arm));
    }
  }
}

void GraspProblem::add_attached_vector(int joint, const Vec3d& v, const Mat3d& M) {
  const auto& parents = body_->model->parents;
  for (int k = joint; k >= 0; k = parents[k]) {
    for (int i = 0; i < 3; ++i) {
      const int col = params_.rotation_column(k, i);
      if (col < 0) continue;
      if (!mark_[col]) {
        mark_[col] = 1;
        touched_.push_back(col);
      }
      rowbuf_.row(col) += (M * kin_.angular[k].col(i).cross(v)).transpose();
    }
  }
}

void GraspProblem::flush_rows(int count) {
  for (int r = 0; r < count; ++r) {
    for (int col : touched_) {
      const double v = rowbuf_(col, r);
      if (v != 0.0) jac_->add(col, v);
    }
    jac_->end_row();
  }
  for (int col : touched_) {
    rowbuf_.row(col).setZero();
    mark_[col] = 0;
  }
  touched_.clear();
}

// --- Evaluation ----------------------------------------------------------------------------
//
// One function per residual block, each computing its rows of r and its Jacobian together.
// The vertex blocks (contact .. floor_penetration) give d r / d v of their active rows
// (VertexRow); vertex_jacobian_rows chains those through the vertex Jacobian of the active
// vertices, which is computed once for all of them. The other blocks append their Jacobian rows
// directly, after the vertex rows (row order is block order).

void GraspProblem::check_rows(Block b, int end) const {
  MOGRAS_CHECK(end == rows_[static_cast<int>(b)].second, "GraspProblem: row layout");
}

void GraspProblem::contact_block(Eigen::VectorXd& r, bool jac) {
  const double w = options_.weights.contact;
  int row = rows_[int(Block::contact)].first;
  Vec3d g;
  for (int u : contact_u_) {
    const double phi = inputs_.object.value_and_gradient(posed(u), g);
    r[row] = w * phi;
    if (jac && w != 0.0) vrows_.push_back({row, u, w * g});
    ++row;
  }
  check_rows(Block::contact, row);
}

void GraspProblem::palm_target_block(Eigen::VectorXd& r, bool jac) {
  const double w = options_.weights.palm_target;
  int row = rows_[int(Block::palm_target)].first;
  const Vec3d d = posed(palm_u_) - pregrasp_point_;
  for (int c = 0; c < 3; ++c) {
    r[row] = w * d[c];
    if (jac && w != 0.0) vrows_.push_back({row, palm_u_, w * Vec3d::Unit(c)});
    ++row;
  }
  check_rows(Block::palm_target, row);
}

template <class Field>
void GraspProblem::penetration_block(Block b, const std::vector<int>& vertices, double margin,
                                     const Field& field, Eigen::VectorXd& r, bool jac) {
  // r = w h(margin - phi(v)): d r / d v = -w h' grad phi. A block of weight 0 has zero rows
  // (not evaluated).
  const double w = options_.weights[b];
  int row = rows_[static_cast<int>(b)].first;
  if (w == 0.0) {
    check_rows(b, row + int(vertices.size()));
    return;
  }
  Vec3d g;
  for (int u : vertices) {
    const double phi = field(posed(u), g);
    double dh;
    r[row] = w * hinge(margin - phi, options_.hinge_width, dh);
    if (jac && dh != 0.0) vrows_.push_back({row, u, -w * dh * g});
    ++row;
  }
  check_rows(b, row);
}

void GraspProblem::floor_contact_block(Eigen::VectorXd& r, bool jac) {
  const double w = options_.weights.floor_contact;
  int row = rows_[int(Block::floor_contact)].first;
  if (options_.standing) {
    const geometry::HeightMap plane;
    const geometry::HeightMap& floor = inputs_.floor_surface ? *inputs_.floor_surface : plane;
    for (int u : sole_u_) {
      const Vec3d p = posed(u);
      Vec2d g;
      const double f = floor.height(p.x(), p.y(), g);
      r[row] = w * (p.z() - f);
      if (jac && w != 0.0) vrows_.push_back({row, u, Vec3d(-w * g.x(), -w * g.y(), w)});
      ++row;
    }
  }
  check_rows(Block::floor_contact, row);
}

void GraspProblem::vertex_jacobian_rows() {
  // Vertex Jacobians of the active vertices only.
  std::fill(active_of_u_.begin(), active_of_u_.end(), -1);
  for (const VertexRow& vr : vrows_) active_of_u_[vr.u] = 0;
  active_.clear();
  for (std::size_t u = 0; u < union_.size(); ++u)
    if (active_of_u_[u] == 0) {
      active_of_u_[u] = int(active_.size());
      active_.push_back(union_[u]);
    }
  // Padded (with the first used vertex) to a non-decreasing multiple of 64 so that the
  // Jacobian's storage keeps its size from one evaluation to the next (no reallocation).
  const std::size_t used = active_.size();
  active_capacity_ = std::max(active_capacity_, (used + 63) / 64 * 64);
  active_.resize(active_capacity_, union_.empty() ? 0u : union_[0]);
  vertex_jacobian(*body_->model, body_->shaped, kin_, active_, vjac_);
  active_.resize(used);

  std::size_t vi = 0;
  const int vertex_end = rows_[int(Block::floor_penetration)].second;
  for (int i = 0; i < vertex_end; ++i) {
    if (vi < vrows_.size() && vrows_[vi].row == i) {
      add_point(active_of_u_[vrows_[vi].u], vrows_[vi].coeff);
      ++vi;
    }
    flush_rows(1);
  }
}

void GraspProblem::prior_block(const Eigen::VectorXd& x, Eigen::VectorXd& r,
                               JacobianRows* jacobian) {
  int row = rows_[int(Block::prior)].first;
  for (std::size_t k = 0; k < prior_columns_.size(); ++k)
    r[row++] = prior_weights_[k] * (x[prior_columns_[k]] - prior_values_[k]);
  check_rows(Block::prior, row);
  if (!jacobian) return;
  for (std::size_t k = 0; k < prior_columns_.size(); ++k) {
    jacobian->add(prior_columns_[k], prior_weights_[k]);
    jacobian->end_row();
  }
}

void GraspProblem::gaze_block(Eigen::VectorXd& r, JacobianRows* jacobian) {
  const GraspBody& gb = *body_;
  const double w = options_.weights.gaze;
  const int row = rows_[int(Block::gaze)].first;
  const int hj = gb.groups.gaze_joint;
  const Mat3d& W = kin_.world[hj];
  const Vec3d origin = W * (gb.groups.gaze_origin_rest - gb.shaped.joints[hj]) + kin_.positions[hj];
  const Vec3d dir = W.col(2);
  const Vec3d to = inputs_.object.centre - origin;
  const double length = std::max(to.norm(), 1e-6);
  const Vec3d u = to / length;
  r.segment<3>(row) = w * (dir - u);
  check_rows(Block::gaze, row + 3);
  if (!jacobian) return;
  add_attached_vector(hj, dir, w * Mat3d::Identity());
  add_attached_point(hj, origin, w * (Mat3d::Identity() - u * u.transpose()) / length);
  flush_rows(3);
}

void GraspProblem::wrist_block(Eigen::VectorXd& r, JacobianRows* jacobian) {
  const double w = options_.weights.wrist;
  const int row = rows_[int(Block::wrist)].first;
  const Vec3d palm_normal = kin_.world[kRightWrist] * body_->palm_normal_rest;
  r.segment<3>(row) = w * (palm_normal - inputs_.approach);
  check_rows(Block::wrist, row + 3);
  if (!jacobian) return;
  add_attached_vector(kRightWrist, palm_normal, w * Mat3d::Identity());
  flush_rows(3);
}

void GraspProblem::balance_block(Eigen::VectorXd& r, JacobianRows* jacobian) {
  const GraspBody& gb = *body_;
  const double w = options_.weights.balance;
  const int row = rows_[int(Block::balance)].first;
  Vec3d com = Vec3d::Zero();
  for (int j = 0; j < kNumJoints; ++j) com += gb.joint_mass[j] * kin_.positions[j];
  const Vec3d feet = 0.25 * (kin_.positions[kLeftAnkle] + kin_.positions[kRightAnkle] +
                             kin_.positions[kLeftFoot] + kin_.positions[kRightFoot]);
  Vec3d offset(com.x() - feet.x(), com.y() - feet.y(), 0.0);
  const double d = offset.norm();
  double dh = 0.0;
  r[row] = w * hinge(d - options_.support_radius, options_.hinge_width, dh);
  if (d > 0) offset /= d;
  check_rows(Block::balance, row + 1);
  if (!jacobian) return;
  if (dh != 0.0) {
    // r = w h(|c - f|_xy - R): d r / d p_j = w h' (m_j - f_j) e^T, e the unit xy offset.
    for (int j = 0; j < kNumJoints; ++j) {
      double c = gb.joint_mass[j];
      if (j == kLeftAnkle || j == kRightAnkle || j == kLeftFoot || j == kRightFoot) c -= 0.25;
      if (c == 0.0) continue;
      Mat3d M = Mat3d::Zero();
      M.row(0) = w * dh * c * offset.transpose();
      add_attached_point(j, kin_.positions[j], M);
    }
  }
  flush_rows(1);
}

void GraspProblem::continuity_block(Eigen::VectorXd& r, JacobianRows* jacobian) {
  const double w = options_.weights.continuity;
  int row = rows_[int(Block::continuity)].first;
  r[row++] = w * (pose_.transl.x() - inputs_.root_target.x());
  r[row++] = w * (pose_.transl.y() - inputs_.root_target.y());
  check_rows(Block::continuity, row);
  if (!jacobian) return;
  for (int a = 0; a < 2; ++a) {
    const int col = params_.transl_column(a);
    if (col >= 0) jacobian->add(col, w);
    jacobian->end_row();
  }
}

void GraspProblem::self_penetration_block(Eigen::VectorXd& r, JacobianRows* jacobian) {
  const GraspBody& gb = *body_;
  const double w = options_.weights.self_penetration;
  int row = rows_[int(Block::self_penetration)].first;
  for (std::size_t p = 0; p < gb.capsule_pairs.size(); ++p) {
    const Capsule& A = gb.capsules[gb.capsule_pairs[p][0]];
    const Capsule& B = gb.capsules[gb.capsule_pairs[p][1]];
    double s, t, dh;
    const double d = segment_distance(kin_.positions[A.a], kin_.positions[A.b], kin_.positions[B.a],
                                      kin_.positions[B.b], s, t);
    r[row++] = w * hinge(A.radius + B.radius - d, options_.hinge_width, dh);
    if (!jacobian) continue;
    if (dh != 0.0 && d > 1e-12) {
      const Vec3d PA = (1 - s) * kin_.positions[A.a] + s * kin_.positions[A.b];
      const Vec3d PB = (1 - t) * kin_.positions[B.a] + t * kin_.positions[B.b];
      const Vec3d nrm = (PA - PB) / d;
      // r = w h(rA + rB - |PA - PB|): d r = -w h' n^T (dPA - dPB).
      const double c = -w * dh;
      auto point = [&](int joint, double factor) {
        Mat3d M = Mat3d::Zero();
        M.row(0) = c * factor * nrm.transpose();
        add_attached_point(joint, kin_.positions[joint], M);
      };
      point(A.a, 1 - s);
      point(A.b, s);
      point(B.a, -(1 - t));
      point(B.b, -t);
    }
    flush_rows(1);
  }
  check_rows(Block::self_penetration, row);
}

void GraspProblem::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, JacobianRows* jacobian) {
  const BodyModel& model = *body_->model;
  const GraspBody& gb = *body_;
  const int n = params_.size();
  MOGRAS_CHECK(x.size() == n, "GraspProblem::evaluate: wrong number of parameters");

  params_.pose(x, pose_);
  forward_kinematics(model, gb.shaped, pose_, kin_);
  pose_vertices(model, gb.shaped, kin_, union_, positions_);
  if (r.size() != num_rows_) r.resize(num_rows_);
  r.setZero();
  vrows_.clear();
  jac_ = jacobian;
  const bool jac = jacobian != nullptr;

  // Vertex blocks: residuals and d r / d v.
  contact_block(r, jac);
  palm_target_block(r, jac);
  const auto object_field = [this](const Vec3d& p, Vec3d& grad) {
    return inputs_.object.value_and_gradient(p, grad);
  };
  penetration_block(Block::hand_object, hand_u_, options_.hand_margin, object_field, r, jac);
  penetration_block(Block::body_object, body_u_, options_.body_margin, object_field, r, jac);
  if (inputs_.scene_sdf) {
    const geometry::DistanceField& scene = *inputs_.scene_sdf;
    penetration_block(
        Block::body_scene, collision_u_, options_.scene_margin,
        [&scene](const Vec3d& p, Vec3d& grad) { return scene.value_and_gradient(p, grad); }, r,
        jac);
  }
  floor_contact_block(r, jac);
  {
    const geometry::HeightMap plane;
    const geometry::HeightMap& floor = inputs_.floor_surface ? *inputs_.floor_surface : plane;
    penetration_block(
        Block::floor_penetration, collision_u_, 0.0,
        [&floor](const Vec3d& p, Vec3d& grad) {
          Vec2d g;
          const double f = floor.height(p.x(), p.y(), g);
          grad = Vec3d(-g.x(), -g.y(), 1.0);
          return p.z() - f;
        },
        r, jac);
  }
  if (jacobian) {
    jacobian->begin(n);
    vertex_jacobian_rows();
  }

  // The other blocks: residuals and Jacobian rows.
  prior_block(x, r, jacobian);
  gaze_block(r, jacobian);
  wrist_block(r, jacobian);
  balance_block(r, jacobian);
  continuity_block(r, jacobian);
  self_penetration_block(r, jacobian);
  MOGRAS_ASSERT(!jacobian || jacobian->num_rows() == num_rows_);
}

GraspSolution solve_grasp(GraspProblem& problem, const GraspSolveOptions& options,
                          LmWorkspace& ws) {
  Stopwatch clock;
  GraspSolution out;
  Eigen::VectorXd x = problem.initial_point();
  if (options.pregrasp_stage) {
    const GraspWeights original = problem.options().weights;
    GraspWeights stage = original;
    stage.contact *= options.pregrasp_contact_scale;
    stage.palm_target = options.pregrasp_palm_target;
    problem.set_weights(stage);
    try {
      out.pregrasp = solve_lm(problem, x, options.pregrasp_lm, ws);
    } catch (...) {
      problem.set_weights(original);
      throw;
    }
    problem.set_weights(original);
    x = out.pregrasp.x;
  }
  out.solve = solve_lm(problem, x, options.lm, ws);
  out.pose = problem.parameters().pose(out.solve.x);
  Eigen::VectorXd r;
  problem.evaluate(out.solve.x, r, nullptr);
  out.block_costs = problem.block_costs(r);
  out.seconds = clock.seconds();
  return out;
}

std::vector<GraspSolution> solve_grasps(std::span<GraspProblem> problems,
                                        const GraspSolveOptions& options, int threads) {
  std::vector<GraspSolution> out(problems.size());
  parallel_for_with<LmWorkspace>(
      static_cast<int>(problems.size()), threads,
      [&](int i, LmWorkspace& ws) { out[i] = solve_grasp(problems[i], options, ws); });
  return out;
}

}  // namespace mogras::grasp
