#include "mogras/grasp/grasp_synthesis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <utility>

#include "mogras/body/joint_limits.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/parallel_for.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/geometry/rotation.hpp"

// The rules in full (moved here from mogras/grasp/grasp_synthesis.hpp).
//
// Multi-start grasp synthesis with scene-aware selection and a contact consistency check
// (docs/grasp-synthesis.md). World frame: +Z up, floor at z = 0, metres.
//
// Starts (grasp_starts): approach directions x postures, all from the given start pose (the
// walk's last frame):
// - approaches: the horizontal direction a0 from the start root (pelvis) to the object centre,
//   rotated about +Z by each of approach_offsets (default 0, -30, +30 deg); plus a top-down
//   approach (-Z) when the object is low (its top below top_down_max_top) or flat (height <
//   top_down_flatness x its grasp width).
// - postures: stand (the start pose), lean (spine flexed forward by lean_spine, split over
//   spine1..3, with the pelvis pitched forward by lean_pelvis and the hips extended by the
//   same amount, so the legs stay put), crouch (hips flexed by crouch_hip, knees by
//   crouch_knee, ankles by crouch_hip - crouch_knee so the feet stay flat, spine forward by
//   crouch_spine) - crouch only when the object centre is below crouch_max_height, lean only
//   below lean_max_height. Lean and crouch are clamped into the joint limits and re-grounded:
//   transl.z moves the lowest sole vertex to z = 0 (stand is the start pose as it is). Each start's
//   pose prior is its own posture; the root target is the start's transl. Order: postures outer
//   (stand, lean, crouch), approaches inner (offsets in order, then top-down); candidate ids follow
//   that order.
// Hand-scene rows: the scene residuals (kBodyScene) use GraspBody::collision_vertices, a
// subset spread over the body by area that holds few hand vertices, so fingers sink into a
// table top between the samples. synthesize_grasp therefore solves with a copy of the body
// whose collision list also holds hand_scene_samples right-hand vertices (with_hand_samples:
// farthest-point sampling over the rest hand, starting from its lowest-index vertex).
// Floor: the local floor surface h(x, y) (scene.floor_surface, scene/floor_surface.hpp; the
// plane z = 0 without one) is the floor of the sole and floor rows, of the posture starts
// (regrounded onto it), of the snap and of the limits.
// Floor snap: after each solve, the body is lifted (transl.z) so that its lowest foot vertex
// (feet_lower_legs), measured as z - h(x, y), is 1e-6 m above the surface when it lies below
// by at most floor_snap_max (1 cm; the sole rows settle a hinge width below the floor),
// before the limits are checked.
// Solve: every start as a GraspProblem (grasp_problem.hpp), one batch: solve_grasps (two LM
// stages: pre-grasp, then the full weights) with backend lm, or solve_batch (one stage) with
// backend tao. The hand re-solve below is always LM (solve.lm, hand_iterations iterations).
// Hard limits (check_hard_limits, from eval::grasp_metrics of the full posed body):
//   scene penetration  > max_scene_penetration (fraction of vertices in occupied voxels)
//   floor penetration  > max_floor_penetration (fraction of foot vertices below the surface)
//                      or max_floor_depth (the deepest foot vertex below it, m)
//   feet height        > max_feet_height (the worse foot's lowest sole vertex, |z - h|)
//   hand contact       < min_fingertips fingertips, or no palm when require_palm (5 mm)
//   hand-object depth  > max_hand_depth (deepest right-hand vertex inside the object)
// Contact consistency (FLEX-style, contact_check): a candidate that passes the scene, floor
// and feet limits but has a template contact (fingertip of the template's finger set, or the
// palm for templates with the palm) farther than contact_gap from the surface is re-solved
// with the right wrist and right-hand joints free only (body fixed, same residuals), then
// re-checked; the re-solved pose replaces the candidate's when it violates no more limits
// than before.
// Selection: among candidates meeting every limit, the lowest final cost (ties: lower id);
// success = such a candidate exists. Otherwise the candidate with the fewest violated limits
// (then lowest cost) is returned with success = false.
// Determinism: the result does not depend on the thread count (per-candidate work is
// independent and written to fixed slots).

namespace mogras::grasp {

using body::FullPose;

std::string_view to_string(Posture p) {
  switch (p) {
    case Posture::stand:
      return "stand";
    case Posture::lean:
      return "lean";
    case Posture::crouch:
      return "crouch";
  }
  return "?";
}

std::string StartKind::name() const {
  std::string s(to_string(posture));
  if (top_down) return s + "/top";
  char buf[32];
  std::snprintf(buf, sizeof buf, "/%+.0f", degrees(yaw_offset));
  return s + buf;
}

void validate(const SynthesisOptions& o) {
  const OptionCheck check("grasp");
  // Problem weights and margins.
  const GraspWeights& w = o.grasp.weights;
  for (const auto& [key, value] : {std::pair<const char*, double>{"contact", w.contact},
                                   {"palm_target", w.palm_target},
                                   {"hand_object", w.hand_object},
                                   {"body_object", w.body_object},
                                   {"body_scene", w.body_scene},
                                   {"floor_contact", w.floor_contact},
                                   {"floor_penetration", w.floor_penetration},
                                   {"prior_global", w.prior_global},
                                   {"prior_reach_arm", w.prior_reach_arm},
                                   {"prior_body", w.prior_body},
                                   {"prior_other_arm", w.prior_other_arm},
                                   {"prior_hand", w.prior_hand},
                                   {"gaze", w.gaze},
                                   {"wrist", w.wrist},
                                   {"balance", w.balance},
                                   {"continuity", w.continuity},
                                   {"self_penetration", w.self_penetration}})
    check.non_negative(std::string("grasp.weights.") + key, value);
  check.positive("grasp.hinge_width", o.grasp.hinge_width, "m");
  check.finite("grasp.hand_margin", o.grasp.hand_margin);
  check.finite("grasp.body_margin", o.grasp.body_margin);
  check.finite("grasp.scene_margin", o.grasp.scene_margin);
  check.non_negative("grasp.support_radius", o.grasp.support_radius, "m");
  check.in_closed("grasp.min_knee_flexion", o.grasp.min_knee_flexion, -kPi, kPi, "rad");
  for (double offset : o.grasp.pregrasp_offset) check.finite("grasp.pregrasp_offset", offset);
  // Solver stages.
  check.at_least("solve.lm.max_iterations", o.solve.lm.max_iterations, 1);
  check.at_least("solve.pregrasp_lm.max_iterations", o.solve.pregrasp_lm.max_iterations, 0);
  check.non_negative("solve.pregrasp_contact_scale", o.solve.pregrasp_contact_scale);
  check.non_negative("solve.pregrasp_palm_target", o.solve.pregrasp_palm_target);
  check.at_least("solver.max_iterations", o.solver.max_iterations, 1);
  check.non_negative("choice.pinch_max_width", o.choice.pinch_max_width, "m");
  check.non_negative("choice.tripod_max_width", o.choice.tripod_max_width, "m");
  // Starts.
  for (double offset : o.approach_offsets)
    check.in_closed("approach_offsets", offset, -kPi, kPi, "rad");
  check.finite("top_down_max_top", o.top_down_max_top);
  check.non_negative("top_down_flatness", o.top_down_flatness);
  check.finite("lean_max_height", o.lean_max_height);
  check.finite("crouch_max_height", o.crouch_max_height);
  check.finite("lean_spine", o.lean_spine);
  check.finite("lean_pelvis", o.lean_pelvis);
  check.finite("crouch_hip", o.crouch_hip);
  check.finite("crouch_knee", o.crouch_knee);
  check.finite("crouch_spine", o.crouch_spine);
  check.at_least("hand_scene_samples", o.hand_scene_samples, 0);
  check.non_negative("floor_snap_max", o.floor_snap_max, "m");
  // Hard limits, contact check, metrics.
  check.in_closed("limits.max_scene_penetration", o.limits.max_scene_penetration, 0.0, 1.0,
                  "(fraction of body vertices)");
  check.in_closed("limits.max_floor_penetration", o.limits.max_floor_penetration, 0.0, 1.0,
                  "(fraction of foot vertices)");
  check.non_negative("limits.max_feet_height", o.limits.max_feet_height, "m");
  check.non_negative("limits.max_floor_depth", o.limits.max_floor_depth, "m");
  check.in_closed("limits.min_fingertips", o.limits.min_fingertips, 0, 5);
  check.non_negative("limits.max_hand_depth", o.limits.max_hand_depth, "m");
  check.non_negative("contact_gap", o.contact_gap, "m");
  check.at_least("hand_iterations", o.hand_iterations, 0);
  check.positive("metrics.contact_distance", o.metrics.contact_distance, "m");
  check.non_negative("metrics.object_contact_band", o.metrics.object_contact_band, "m");
  check.non_negative("metrics.floor_contact_band", o.metrics.floor_contact_band, "m");
}

std::vector<StartKind> grasp_starts(const GraspObject& object, const SynthesisOptions& options) {
  const double centre_z = object.centre.z();
  const Vec3d size = object.bounds.size();
  const bool low = object.bounds.hi.z() < options.top_down_max_top;
  const bool flat = size.z() < options.top_down_flatness * grasp_width(object.bounds);
  std::vector<Posture> postures = {Posture::stand};
  if (options.lean && centre_z < options.lean_max_height) postures.push_back(Posture::lean);
  if (options.crouch && centre_z < options.crouch_max_height) postures.push_back(Posture::crouch);
  std::vector<StartKind> out;
  for (Posture p : postures) {
    for (double offset : options.approach_offsets) out.push_back({p, false, offset});
    if (options.top_down && (low || flat)) out.push_back({p, true, 0.0});
  }
  return out;
}

namespace {

// theta_j <- theta_j composed with a rotation about the joint's local X (the body's left
// axis in the canonical frame: positive rotates +Y toward +Z, i.e. flexes the trunk forward).
void add_pitch(FullPose& p, int joint, double angle) {
  p.rotations[joint] = geometry::compose(p.rotations[joint], Vec3d(angle, 0, 0));
}

// Lowest z - h(x, y) over the rows of v (h = 0 without a surface).
double lowest_above(const body::RowMatX3d& v, const geometry::HeightMap* floor) {
  double lowest = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < v.rows(); ++i)
    lowest = std::min(lowest, v(i, 2) - (floor ? floor->height(v(i, 0), v(i, 1)) : 0.0));
  return lowest;
}

void reground(const GraspBody& gb, FullPose& p, const geometry::HeightMap* floor) {
  body::Kinematics kin;
  body::forward_kinematics(*gb.model, gb.shaped, p, kin);
  body::VertexList soles = gb.groups.soles[0];
  soles.insert(soles.end(), gb.groups.soles[1].begin(), gb.groups.soles[1].end());
  body::RowMatX3d v;
  body::pose_vertices(*gb.model, gb.shaped, kin, soles, v);
  p.transl.z() -= lowest_above(v, floor);
}

}  // namespace

FullPose posture_pose(const GraspBody& gb, const FullPose& start, Posture posture,
                      const SynthesisOptions& o, const geometry::HeightMap* floor) {
  MOGRAS_CHECK(start.rotations.size() == std::size_t(body::kNumJoints),
               "posture_pose: the start pose must have 55 rotations");
  FullPose p = start;
  if (posture == Posture::stand) return p;
  if (posture == Posture::lean) {
    add_pitch(p, body::kPelvis, o.lean_pelvis);
    add_pitch(p, body::kLeftHip, -o.lean_pelvis);
    add_pitch(p, body::kRightHip, -o.lean_pelvis);
    for (int j : {body::kSpine1, body::kSpine2, body::kSpine3}) add_pitch(p, j, o.lean_spine / 3);
  } else {
    for (int side = 0; side < 2; ++side) {
      add_pitch(p, side ? body::kRightHip : body::kLeftHip, -o.crouch_hip);
      add_pitch(p, side ? body::kRightKnee : body::kLeftKnee, o.crouch_knee);
      add_pitch(p, side ? body::kRightAnkle : body::kLeftAnkle, o.crouch_hip - o.crouch_knee);
    }
    for (int j : {body::kSpine1, body::kSpine2, body::kSpine3}) add_pitch(p, j, o.crouch_spine / 3);
  }
  p = body::clamp_to_limits(p);
  reground(gb, p, floor);
  return p;
}

LimitCheck check_hard_limits(const eval::GraspMetrics& m, const HardLimits& l) {
  LimitCheck c;
  c.scene_penetration = m.scene_penetration;
  c.floor_penetration = m.surface_penetration;
  c.floor_depth = m.surface_depth;
  c.feet_height = m.feet_surface_height;
  c.hand_depth = m.hand_max_depth;
  c.fingertips = m.fingertips_in_contact;
  c.palm = m.palm_contact;
  char buf[96];
  auto fail = [&](const char* text, LimitBit bit) {
    if (!c.reason.empty()) c.reason += "; ";
    c.reason += text;
    ++c.violations;
    c.failed |= bit;
  };
  if (c.scene_penetration > l.max_scene_penetration) {
    std::snprintf(buf, sizeof buf, "scene penetration %.2f%% > %.2f%%", 100 * c.scene_penetration,
                  100 * l.max_scene_penetration);
    fail(buf, kLimitScenePenetration);
  }
  if (c.floor_penetration > l.max_floor_penetration) {
    std::snprintf(buf, sizeof buf, "floor penetration %.3f%% > %.3f%%", 100 * c.floor_penetration,
                  100 * l.max_floor_penetration);
    fail(buf, kLimitFloorPenetration);
  } else if (c.floor_depth > l.max_floor_depth) {
    std::snprintf(buf, sizeof buf, "foot %.1f mm below the floor > %.1f mm", 1e3 * c.floor_depth,
                  1e3 * l.max_floor_depth);
    fail(buf, kLimitFloorPenetration);
  }
  if (c.feet_height > l.max_feet_height) {
    std::snprintf(buf, sizeof buf, "feet %.1f mm from the floor > %.1f mm", 1e3 * c.feet_height,
                  1e3 * l.max_feet_height);
    fail(buf, kLimitFeetHeight);
  }
  if (c.fingertips < l.min_fingertips || (l.require_palm && !c.palm)) {
    std::snprintf(buf, sizeof buf, "hand not in contact (%d fingertips%s)", c.fingertips,
                  c.palm ? " + palm" : ", no palm");
    fail(buf, kLimitHandContact);
  }
  if (c.hand_depth > l.max_hand_depth) {
    std::snprintf(buf, sizeof buf, "hand %.2f mm inside the object > %.2f mm", 1e3 * c.hand_depth,
                  1e3 * l.max_hand_depth);
    fail(buf, kLimitHandDepth);
  }
  return c;
}

GraspBody with_hand_samples(const GraspBody& gb, int samples) {
  GraspBody out = gb;
  const body::VertexList& hand = gb.hand_vertices;
  if (samples <= 0 || hand.empty()) return out;
  const int k = std::min<int>(samples, int(hand.size()));
  std::vector<double> d(hand.size(), std::numeric_limits<double>::infinity());
  std::size_t next = 0;
  for (int s = 0; s < k; ++s) {
    const std::uint32_t v = hand[next];
    out.collision_vertices.push_back(v);
    const Vec3d p = gb.shaped.vertices.row(v).transpose();
    std::size_t far = 0;
    for (std::size_t i = 0; i < hand.size(); ++i) {
      d[i] = std::min(d[i], (Vec3d(gb.shaped.vertices.row(hand[i]).transpose()) - p).squaredNorm());
      if (d[i] > d[far]) far = i;
    }
    next = far;
  }
  std::sort(out.collision_vertices.begin(), out.collision_vertices.end());
  out.collision_vertices.erase(
      std::unique(out.collision_vertices.begin(), out.collision_vertices.end()),
      out.collision_vertices.end());
  return out;
}

// ---------------------------------------------------------------------------------------------
// Hand-only problem.

HandOnlyProblem::HandOnlyProblem(GraspProblem& inner) : inner_(&inner) {
  const PoseParameters& params = inner.parameters();
  local_of_.assign(params.size(), -1);
  std::vector<int> joints = {body::kRightWrist};
  for (int j = body::kRightHandJoints.begin; j < body::kRightHandJoints.end; ++j)
    joints.push_back(j);
  for (int j : joints)
    for (int a = 0; a < 3; ++a) {
      const int col = params.rotation_column(j, a);
      MOGRAS_CHECK(col >= 0, "HandOnlyProblem: a right-hand joint is not free in the problem");
      columns_.push_back(col);
    }
  std::sort(columns_.begin(), columns_.end());
  for (std::size_t k = 0; k < columns_.size(); ++k) local_of_[columns_[k]] = int(k);
  x0_ = inner.initial_point();
  full_ = x0_;
}

Eigen::VectorXd HandOnlyProblem::initial_point() const {
  Eigen::VectorXd x(columns_.size());
  for (std::size_t k = 0; k < columns_.size(); ++k) x[k] = x0_[columns_[k]];
  return x;
}

void HandOnlyProblem::bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  Eigen::VectorXd lo, hi;
  inner_->bounds(lo, hi);
  lower.resize(columns_.size());
  upper.resize(columns_.size());
  for (std::size_t k = 0; k < columns_.size(); ++k) {
    lower[k] = lo[columns_[k]];
    upper[k] = hi[columns_[k]];
  }
}

Eigen::VectorXd HandOnlyProblem::inner_point(const Eigen::VectorXd& x) const {
  Eigen::VectorXd full = x0_;
  for (std::size_t k = 0; k < columns_.size(); ++k) full[columns_[k]] = x[k];
  return full;
}

void HandOnlyProblem::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& residuals,
                               JacobianRows* jacobian) {
  for (std::size_t k = 0; k < columns_.size(); ++k) full_[columns_[k]] = x[k];
  inner_->evaluate(full_, residuals, jacobian ? &inner_jac_ : nullptr);
  if (!jacobian) return;
  jacobian->begin(num_parameters());
  for (int r = 0; r < inner_jac_.num_rows(); ++r) {
    for (int e = inner_jac_.offsets[r]; e < inner_jac_.offsets[r + 1]; ++e) {
      const int local = local_of_[inner_jac_.cols[e]];
      if (local >= 0) jacobian->add(local, inner_jac_.values[e]);
    }
    jacobian->end_row();
  }
}

// ---------------------------------------------------------------------------------------------

namespace {

struct Evaluated {
  eval::GraspMetrics metrics;
  LimitCheck limits;
  double gap = 0.0;  // largest template contact gap (0 if all within)
};

Evaluated evaluate_pose(const GraspBody& gb, const FullPose& pose, const GraspTemplate& tmpl,
                        const eval::PlacedObject& placed, const SceneFieldsView& scene,
                        const SynthesisOptions& o) {
  body::Kinematics kin;
  body::forward_kinematics(*gb.model, gb.shaped, pose, kin);
  body::RowMatX3d v;
  body::pose_vertices(*gb.model, gb.shaped, kin, v);
  Evaluated e;
  e.metrics =
      eval::grasp_metrics(v, gb.groups, placed, scene.occupancy, o.metrics, scene.floor_surface);
  e.limits = check_hard_limits(e.metrics, o.limits);
  for (int f = 0; f < 5; ++f)
    if (tmpl.fingers[f]) e.gap = std::max(e.gap, e.metrics.fingertip_distance[f]);
  if (tmpl.palm) e.gap = std::max(e.gap, e.metrics.palm_distance);
  return e;
}

// Lifts the body so that its lowest foot vertex is at z = 0 when it is below by at most
// max_lift.
void floor_snap(const GraspBody& gb, FullPose& pose, double max_lift,
                const geometry::HeightMap* floor) {
  if (max_lift <= 0) return;
  body::VertexList feet = gb.groups.feet_lower_legs[0];
  feet.insert(feet.end(), gb.groups.feet_lower_legs[1].begin(), gb.groups.feet_lower_legs[1].end());
  body::Kinematics kin;
  body::forward_kinematics(*gb.model, gb.shaped, pose, kin);
  body::RowMatX3d v;
  body::pose_vertices(*gb.model, gb.shaped, kin, feet, v);
  const double lowest = lowest_above(v, floor);
  if (lowest < 0.0 && lowest >= -max_lift) pose.transl.z() += -lowest + 1e-6;
}

bool body_limits_hold(const LimitCheck& c, const HardLimits& l) {
  return c.scene_penetration <= l.max_scene_penetration &&
         c.floor_penetration <= l.max_floor_penetration && c.floor_depth <= l.max_floor_depth &&
         c.feet_height <= l.max_feet_height;
}

}  // namespace

GraspResult synthesize_grasp(const GraspBody& body_in, const FullPose& start,
                             const GraspObject& object, const SceneFieldsView& scene,
                             const SynthesisOptions& o) {
  Stopwatch total;
  validate(o);
  MOGRAS_CHECK(body_in.model != nullptr, "synthesize_grasp: GraspBody without a model");
  MOGRAS_CHECK(object.sdf != nullptr && !object.sdf->empty(),
               "synthesize_grasp: the object has no distance field");
  MOGRAS_CHECK(start.rotations.size() == std::size_t(body::kNumJoints),
               "synthesize_grasp: the start pose must have 55 rotations");
  GraspResult result;
  const GraspBody gb = with_hand_samples(body_in, o.hand_scene_samples);
  const std::vector<StartKind> starts = grasp_starts(object, o);
  const int n = int(starts.size());
  MOGRAS_CHECK(n > 0, "synthesize_grasp: no starts (empty approach_offsets and no top-down)");

  // Problems.
  std::array<FullPose, 3> postures;
  for (int p = 0; p < 3; ++p)
    postures[p] = posture_pose(gb, start, Posture(p), o, scene.floor_surface);
  const Vec3d root = start.transl + gb.shaped.joints[body::kPelvis];
  const Vec3d a0 = horizontal_approach(root, object.centre);
  std::vector<GraspProblem> problems;
  problems.reserve(n);
  for (const StartKind& s : starts) {
    const FullPose& pose = postures[int(s.posture)];
    GraspInputs in = default_grasp_inputs(gb, pose, object, scene.sdf, o.choice);
    in.floor_surface = scene.floor_surface;
    in.approach =
        s.top_down ? Vec3d(0, 0, -1) : Eigen::AngleAxisd(s.yaw_offset, Vec3d::UnitZ()) * a0;
    in.root_target = start.transl;
    in.prior = pose;
    problems.emplace_back(gb, in, o.grasp);
  }
  result.kind = problems.front().inputs().grasp_template.kind;
  const GraspTemplate tmpl = problems.front().inputs().grasp_template;

  // Batch solve.
  std::vector<CandidateDiagnostics>& cands = result.candidates;
  cands.resize(n);
  if (o.solver.backend == SolverBackend::lm) {
    const std::vector<GraspSolution> sols = solve_grasps(problems, o.solve, o.threads);
    for (int i = 0; i < n; ++i) {
      cands[i].pose = sols[i].pose;
      cands[i].iterations = sols[i].pregrasp.iterations + sols[i].solve.iterations;
      cands[i].initial_cost =
          sols[i].pregrasp.iterations ? sols[i].pregrasp.initial_cost : sols[i].solve.initial_cost;
      cands[i].cost = sols[i].solve.cost;
      cands[i].block_costs = sols[i].block_costs;
      cands[i].seconds = sols[i].seconds;
    }
  } else {
    std::vector<LeastSquaresProblem*> ptrs;
    for (GraspProblem& p : problems) ptrs.push_back(&p);
    SolverOptions so = o.solver;
    so.threads = o.threads;
    const std::vector<LmResult> res = solve_batch(ptrs, so);
    Eigen::VectorXd r;
    for (int i = 0; i < n; ++i) {
      cands[i].pose = problems[i].parameters().pose(res[i].x);
      cands[i].iterations = res[i].iterations;
      cands[i].initial_cost = res[i].initial_cost;
      cands[i].cost = res[i].cost;
      problems[i].evaluate(res[i].x, r, nullptr);
      cands[i].block_costs = problems[i].block_costs(r);
      cands[i].seconds = res[i].seconds;
    }
  }

  eval::PlacedObject placed;
  placed.sdf = object.sdf;
  placed.exact = object.exact;
  placed.rotation = object.rotation;
  placed.translation = object.translation;

  // Metrics, hard limits, contact re-solve: independent per candidate.
  std::vector<eval::GraspMetrics> metrics(n);
  parallel_for(n, o.threads, [&](int i) {
    Stopwatch watch;
    CandidateDiagnostics& c = cands[i];
    c.start = starts[i];
    c.kind = problems[i].inputs().grasp_template.kind;
    floor_snap(gb, c.pose, o.floor_snap_max, scene.floor_surface);
    Evaluated e = evaluate_pose(gb, c.pose, tmpl, placed, scene, o);
    c.gap_before = c.gap_after = e.gap;
    if (o.contact_check && e.gap > o.contact_gap && body_limits_hold(e.limits, o.limits)) {
      c.contact_resolved = true;
      GraspInputs in = problems[i].inputs();
      in.start = c.pose;
      GraspProblem inner(gb, in, o.grasp);
      HandOnlyProblem hand(inner);
      LmOptions lm = o.solve.lm;
      lm.max_iterations = o.hand_iterations;
      LmWorkspace ws;
      const LmResult res = solve_lm(hand, hand.initial_point(), lm, ws);
      const FullPose pose = inner.parameters().pose(hand.inner_point(res.x));
      Evaluated e2 = evaluate_pose(gb, pose, tmpl, placed, scene, o);
      c.iterations += res.iterations;
      c.gap_after = e2.gap;
      if (e2.limits.violations <= e.limits.violations) {
        c.contact_adopted = true;
        c.pose = pose;
        c.cost = res.cost;
        Eigen::VectorXd r;
        inner.evaluate(hand.inner_point(res.x), r, nullptr);
        c.block_costs = inner.block_costs(r);
        e = std::move(e2);
      }
    }
    c.limits = e.limits;
    c.accepted = e.limits.violations == 0;
    metrics[i] = std::move(e.metrics);
    c.seconds += watch.seconds();
  });

  // Selection.
  result.candidate_metrics = std::move(metrics);
  choose_candidate(result, candidate_ranking(result).front());
  result.seconds = total.seconds();
  return result;
}

std::vector<int> candidate_ranking(const GraspResult& result) {
  const auto& c = result.candidates;
  std::vector<int> order(c.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&c](int i, int j) {
    const auto &a = c[static_cast<std::size_t>(i)], &b = c[static_cast<std::size_t>(j)];
    if (a.limits.violations != b.limits.violations)
      return a.limits.violations < b.limits.violations;
    return a.cost < b.cost;
  });
  return order;
}

void choose_candidate(GraspResult& result, int index) {
  MOGRAS_CHECK(index >= 0 && static_cast<std::size_t>(index) < result.candidates.size() &&
                   result.candidate_metrics.size() == result.candidates.size(),
               "choose_candidate: no candidate " << index);
  const auto i = static_cast<std::size_t>(index);
  result.chosen = index;
  result.success = result.candidates[i].accepted;
  result.pose = result.candidates[i].pose;
  result.kind = result.candidates[i].kind;
  result.metrics = result.candidate_metrics[i];
  result.contact_vertices = result.metrics.object_contact;
}

}  // namespace mogras::grasp
