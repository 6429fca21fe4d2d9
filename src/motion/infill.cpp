#include "mogras/motion/infill.hpp"

#include <algorithm>
#include <cmath>

#include "mogras/body/skeleton.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/geometry/rotation.hpp"

// The rules in full (docs/sequences.md has the user-facing description).
//
// Notation: walk frames f at fps, p_f the pelvis joint, d_f the heading of frame f
// (pose_heading), v_f = (p_f - p_{f-1}) fps the walk's pelvis velocity arriving at f, R_{f,j}
// the local rotation of joint j and w_{f,j} = log(R_{f-1,j}^T R_{f,j}) fps its angular velocity
// (body frame). The grasp pose G has pelvis p_G and rotations R_{G,j}.
//
// Boundary (choose_boundary). Candidates are the walk frames f in [max(1, round(min_walk fps)),
// last] with f >= last - round(max_trim fps), latest first; f qualifies when both feet are
// planted (WalkKinematics::planted: ankle speed <= plant_speed and ankle height <= its stance
// height + plant_height, the stance height being the median height of the ankle's frames
// slower than plant_speed - not the lowest, since captured heel strikes dip below it) - or,
// when no frame of that window has both feet planted (captured walks), when one foot is
// planted at most plant_height / 3 above its stance height and the other lands again at a
// later walk frame L (landing_frame): the infill then carries that foot along the walk's own
// ankle and toe trajectory until L, where its footprint becomes its start, and the other
// foot's first step starts after L (the steps share the rest of the step time, and the
// duration grows by busy = (L - f) / fps: T (1 - settle_fraction) >= busy + steps min_swing /
// swing_fraction) -, the grasp pelvis is ahead (forward = (p_G - p_f).d_f >= 0), the
// chord's direction is within max_turn of d_f (chords below 1 cm have no direction), the
// heading change from d_f to G's heading is within max_turn, and the root curve's progress
// along d_f is monotone: with T the infill duration, v_f.d_f >= 0 and T v_f.d_f <= 3 forward
// (the monotonicity condition of a cubic Hermite segment with a zero end slope).
//
// Duration: T = max(min_duration, chord / speed, steps s / (swing_fraction (1 -
// settle_fraction))), s = max(min_swing, 1.5 d / (0.7 max_swing_speed)) for the longest step
// travel d (the swing's peak horizontal ankle speed at most max_swing_speed), rounded to whole
// frames (m = max(1, round(T fps)) frames, T = m / fps); infill frame i = 1..m is at time t_i = i /
// fps, u = i / m.
//
// Root: p(u) = h00(u) p_f + h10(u) T v_f + h01(u) p_G, per coordinate (h the cubic Hermite
// basis); transl = p - J_pelvis (SMPL-X rotates the root about the rest pelvis).
// Rotations: R_j(u) = R_{f,j} exp(h10(u) T w_{f,j} + h01(u) r_j), r_j = log(R_{f,j}^T R_{G,j}):
// the walk's angular velocity at the start, zero at the grasp. Hand joints (static in a walk)
// use h01((u - hand_delay) / (1 - hand_delay)) clamped: the fingers close late.
//
// Feet. A footprint is (ankle joint position, ankle world rotation, local rotation of the toe
// joint). Initial footprints C_s: the walk's at f; final F_s: the grasp's (forward kinematics
// of G). A foot steps when its ankle must move more than 5 mm or turn more than 5 degrees, in
// n_s = ceil(horizontal travel / max_travel) steps whose travels shrink (fractions
// proportional to n_s, n_s - 1, ..., 1; the last step lands on F_s exactly); a foot that does
// not step slides its target from C_s to F_s with h01(u) (under 5 mm). Steps alternate
// starting with the trailing foot (the one behind along d_f); n_s = ceil(2 travel / max_travel
// - 1) keeps the first (longest) step within max_travel. With N steps, tau = T (1 -
// settle_fraction) / N, each swing lasts swing_fraction tau, and step k lands when the pelvis
// has covered the same fraction of its chord as the step's footprint of the foot's way (the
// pelvis and the feet progress together), but not earlier than (1 - swing_fraction) tau after
// the previous landing nor later than leaves room for the remaining steps before the final
// stance (the last settle_fraction of the infill). A swinging ankle moves with
// g(x) = 3 x^2 - 2 x^3, x = clamp((v - 0.15) / 0.7) (v the swing fraction) horizontally and in
// its rotations (slerp; it
// travel over v in [0.15, 0.85] only, so it rises before and sets down after it travels), and
// rises clearance (2 s - s^2), s = sin(pi v), clearance = min(foot_clearance, max(1.5 cm,
// 0.4 travel)).
// Legs: from the blended pose, the knee is turned about its hinge (the thigh frame's X axis,
// SMPL-X's knee flexion axis) to the flexion psi >= 0 at which the hip-ankle distance is the
// target's (exact for any knee twist: the components along the hinge are kept; clamped to the
// reach), so the knee never bends backwards or flips; the whole leg is then turned at the hip by
// the smallest rotation taking the ankle onto the target, and the ankle's local rotation gives the
// foot its target world rotation; the toe joint takes the footprint's toe rotation. At the boundary
// and at the grasp the blended pose already meets the targets, so the change is zero there. The
// last frame is G verbatim.

namespace mogras::motion {

namespace {

using body::kNumJoints;
constexpr int kHip[2] = {body::kLeftHip, body::kRightHip};
constexpr int kKnee[2] = {body::kLeftKnee, body::kRightKnee};
constexpr int kAnkle[2] = {body::kLeftAnkle, body::kRightAnkle};
constexpr int kToe[2] = {body::kLeftFoot, body::kRightFoot};

double h00(double u) {
  return (2 * u - 3) * u * u + 1;
}
double h10(double u) {
  return ((u - 2) * u + 1) * u;
}
double h01(double u) {
  return (3 - 2 * u) * u * u;
}

Mat3d slerp(const Mat3d& a, const Mat3d& b, double w) {
  return a * geometry::rodrigues(w * geometry::axis_angle(a.transpose() * b));
}

struct Footprint {
  Vec3d ankle = Vec3d::Zero();
  Mat3d world = Mat3d::Identity();
  Mat3d toe = Mat3d::Identity();  ///< local rotation of the toe joint
};

Footprint blend(const Footprint& a, const Footprint& b, double w) {
  Footprint f;
  f.ankle = a.ankle + w * (b.ankle - a.ankle);
  f.world = slerp(a.world, b.world, w);
  f.toe = slerp(a.toe, b.toe, w);
  return f;
}

struct Step {
  int side = 0;
  double t0 = 0, t1 = 0;  ///< swing
  double fraction = 1;    ///< of the foot's way from C to F after the step
  Footprint from, to;
  double clearance = 0;
};

/// Rest offsets and lengths of a leg.
struct LegChain {
  Vec3d hip_rest, thigh, shin;  ///< hip joint (rest), knee - hip, ankle - knee
  double l1 = 0, l2 = 0;
};

std::array<LegChain, 2> leg_chains(const body::ShapedBody& shaped) {
  std::array<LegChain, 2> legs;
  for (int s = 0; s < 2; ++s) {
    auto& c = legs[static_cast<std::size_t>(s)];
    const auto& J = shaped.joints;
    c.hip_rest = J[static_cast<std::size_t>(kHip[s])];
    c.thigh = J[static_cast<std::size_t>(kKnee[s])] - c.hip_rest;
    c.shin = J[static_cast<std::size_t>(kAnkle[s])] - J[static_cast<std::size_t>(kKnee[s])];
    c.l1 = c.thigh.norm();
    c.l2 = c.shin.norm();
    MOGRAS_CHECK(c.l1 > 1e-3 && c.l2 > 1e-3, "infill: degenerate leg bones");
  }
  return legs;
}

/// Two-bone IK as the smallest change of (Rh, Rk) and the ankle rotation giving the foot the
/// world rotation Q. Returns the ankle position reached.
Vec3d solve_leg(const LegChain& c, const Mat3d& W0, const Vec3d& hip, const Vec3d& target,
                const Mat3d& Q, Mat3d& Rh, Mat3d& Rk, Mat3d& Ra) {
  Mat3d Wh = W0 * Rh, Wk = Wh * Rk;
  const Vec3d thigh = Wh * c.thigh;
  Vec3d shin = Wk * c.shin;
  // Knee: a rotation about its hinge (the thigh frame's X axis, about which SMPL-X's knee
  // flexes) to the hip-ankle distance of the target, bending forward (psi >= 0) always.
  const Vec3d n = Wh * Vec3d::UnitX();
  const double tn = thigh.dot(n), sn = shin.dot(n);
  const Vec3d tp = thigh - tn * n, sp = shin - sn * n;
  const double a = tp.norm(), b = sp.norm();
  if (a > 1e-9 && b > 1e-9) {
    const double axial = (tn + sn) * (tn + sn);
    const double reach2 = axial + (a + b) * (a + b), inner2 = axial + (a - b) * (a - b);
    const double d2 = std::clamp((target - hip).squaredNorm(), inner2, reach2);
    const double cos_t = std::clamp((d2 - axial - a * a - b * b) / (2.0 * a * b), -1.0, 1.0);
    const double psi_t = std::acos(cos_t);
    const double psi_c = std::atan2(tp.cross(sp).dot(n), tp.dot(sp));
    Wk = Eigen::AngleAxisd(psi_t - psi_c, n).toRotationMatrix() * Wk;
    shin = Wk * c.shin;
  }
  const Vec3d cur = thigh + shin, want = target - hip;
  if (cur.norm() > 1e-9 && want.norm() > 1e-9) {
    const Mat3d S = Eigen::Quaterniond::FromTwoVectors(cur, want).toRotationMatrix();
    Wh = S * Wh;
    Wk = S * Wk;
  }
  Rh = W0.transpose() * Wh;
  Rk = Wh.transpose() * Wk;
  Ra = Wk.transpose() * Q;
  return hip + Wh * c.thigh + Wk * c.shin;
}

Vec2d heading_of(const Mat3d& R0) {
  const Vec3d f = R0 * Vec3d::UnitZ();
  const Vec2d h(f.x(), f.y());
  const double n = h.norm();
  return n > 1e-9 ? Vec2d(h / n) : Vec2d(Vec2d::UnitX());
}

double angle_between(const Vec2d& a, const Vec2d& b) {
  return std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)));
}

std::vector<Mat3d> local_rotations(const body::FullPose& p) {
  std::vector<Mat3d> R(p.rotations.size());
  for (std::size_t j = 0; j < R.size(); ++j) R[j] = geometry::rodrigues(p.rotations[j]);
  return R;
}

/// Steps of the plan from the boundary footprints to the final ones.
struct StepPlan {
  std::vector<Step> steps;
  std::array<bool, 2> slides{};  ///< feet that do not step (target slides C -> F)
  double swing = 0;              ///< s, the longest step's shortest swing (max_swing_speed)
};

StepPlan plan_steps(const std::array<Footprint, 2>& C, const std::array<Footprint, 2>& F,
                    int trailing, const InfillOptions& o) {
  StepPlan plan;
  std::array<int, 2> n{};
  for (int s = 0; s < 2; ++s) {
    const auto& c = C[static_cast<std::size_t>(s)];
    const auto& f = F[static_cast<std::size_t>(s)];
    const double travel = (f.ankle - c.ankle).head<2>().norm();
    const double dz = std::abs(f.ankle.z() - c.ankle.z());
    const double turn = geometry::axis_angle(c.world.transpose() * f.world).norm();
    const bool needs = travel > 0.005 || dz > 0.005 || turn > radians(5.0);
    n[static_cast<std::size_t>(s)] =
        needs ? std::max(1, static_cast<int>(std::ceil(2.0 * travel / o.max_travel - 1.0 - 1e-12)))
              : 0;
    plan.slides[static_cast<std::size_t>(s)] = !needs;
  }
  std::array<int, 2> done{};
  std::array<Footprint, 2> at = C;
  int side = trailing;
  while (done[0] < n[0] || done[1] < n[1]) {
    const auto us = static_cast<std::size_t>(side);
    if (done[us] < n[us]) {
      const int ns = n[us];
      const int i = ++done[us];
      // Cumulative fraction of the travel after step i: sum_{j<=i} (ns - j + 1) / sum_all.
      double num = 0, den = 0;
      for (int j = 1; j <= ns; ++j) {
        den += ns - j + 1;
        if (j <= i) num += ns - j + 1;
      }
      Step st;
      st.side = side;
      st.fraction = num / den;
      st.from = at[us];
      st.to = i == ns ? F[us] : blend(C[us], F[us], num / den);
      const double travel = (st.to.ankle - st.from.ankle).head<2>().norm();
      st.clearance = std::min(o.foot_clearance, std::max(0.015, 0.4 * travel));
      plan.swing = std::max(plan.swing, 1.5 * travel / (0.7 * o.max_swing_speed));
      at[us] = st.to;
      plan.steps.push_back(st);
    }
    side ^= 1;
  }
  return plan;
}

std::array<Footprint, 2> footprints(const body::FullPose& pose, const std::vector<Vec3d>& joints,
                                    const std::array<Mat3d, 2>& ankle_world) {
  std::array<Footprint, 2> fp;
  for (int s = 0; s < 2; ++s) {
    auto& f = fp[static_cast<std::size_t>(s)];
    f.ankle = joints[static_cast<std::size_t>(kAnkle[s])];
    f.world = ankle_world[static_cast<std::size_t>(s)];
    f.toe = geometry::rodrigues(pose.rotations[static_cast<std::size_t>(kToe[s])]);
  }
  return fp;
}

int trailing_foot(const std::vector<Vec3d>& joints, const Vec2d& heading) {
  const double a = joints[static_cast<std::size_t>(kAnkle[0])].head<2>().dot(heading);
  const double b = joints[static_cast<std::size_t>(kAnkle[1])].head<2>().dot(heading);
  return a <= b ? 0 : 1;
}

struct GraspFeet {
  std::vector<Vec3d> joints;
  std::array<Mat3d, 2> ankle_world;
};

GraspFeet grasp_feet(const body::BodyModel& model, const body::ShapedBody& shaped,
                     const body::FullPose& grasp) {
  body::Kinematics k;
  body::forward_kinematics(model, shaped, grasp, k);
  GraspFeet g;
  g.joints = k.positions;
  for (int s = 0; s < 2; ++s)
    g.ankle_world[static_cast<std::size_t>(s)] = k.world[static_cast<std::size_t>(kAnkle[s])];
  return g;
}

/// The feet at a boundary frame: both planted, or one planted and the other swinging until it
/// lands at walk frame `landing` (busy = (landing - frame) / fps seconds).
struct Support {
  bool ok = false;
  int swinging = -1, landing = -1;
  double busy = 0;
};

Support support_at(const WalkKinematics& kin, int f, double fps, bool single, double plant_height) {
  Support s;
  const auto& p = kin.planted[static_cast<std::size_t>(f)];
  if (p[0] && p[1]) {
    s.ok = true;
    return s;
  }
  if (!single || p[0] == p[1]) return s;
  s.swinging = p[0] ? 1 : 0;
  // The planted foot flat at its stance height (not rolling onto its toes: it is held as it is
  // until it steps), within a third of plant_height.
  const int planted = 1 - s.swinging;
  if (kin.joints[static_cast<std::size_t>(f)][static_cast<std::size_t>(kAnkle[planted])].z() >
      kin.stance_height[static_cast<std::size_t>(planted)] + plant_height / 3.0)
    return s;
  s.landing = landing_frame(kin, f, s.swinging);
  s.ok = s.landing >= 0;
  s.busy = s.ok ? (s.landing - f) / fps : 0.0;
  return s;
}

/// Whether the window [earliest, last] has a double-support frame.
bool has_double_support(const WalkKinematics& kin, int earliest, int last) {
  for (int f = earliest; f <= last; ++f)
    if (kin.planted[static_cast<std::size_t>(f)][0] && kin.planted[static_cast<std::size_t>(f)][1])
      return true;
  return false;
}

/// The footprints the step plan starts from (a swinging foot's where it lands) and the foot
/// that steps first (the planted one when the other is swinging, else the trailing one).
std::pair<std::array<Footprint, 2>, int> start_footprints(const Clip& walk,
                                                          const WalkKinematics& kin, int f,
                                                          const Support& sup, const Vec2d& d) {
  const auto uf = static_cast<std::size_t>(f);
  auto C = footprints(frame_full_pose(walk.frames[uf]), kin.joints[uf], kin.ankle_world[uf]);
  if (sup.swinging < 0) return {C, trailing_foot(kin.joints[uf], d)};
  const auto ul = static_cast<std::size_t>(sup.landing);
  const auto L = footprints(frame_full_pose(walk.frames[ul]), kin.joints[ul], kin.ankle_world[ul]);
  C[static_cast<std::size_t>(sup.swinging)] = L[static_cast<std::size_t>(sup.swinging)];
  return {C, 1 - sup.swinging};
}

int boundary_window_start(int last, double fps, const InfillOptions& o) {
  return std::max({1, static_cast<int>(std::lround(o.min_walk * fps)),
                   last - static_cast<int>(std::lround(o.max_trim * fps))});
}

}  // namespace

int landing_frame(const WalkKinematics& kin, int frame, int side) {
  const int n = static_cast<int>(kin.planted.size());
  for (int f = frame + 1; f < n; ++f)
    if (kin.planted[static_cast<std::size_t>(f)][static_cast<std::size_t>(side)]) return f;
  return -1;
}

void validate(const InfillOptions& o) {
  const OptionCheck check("infill");
  check.in_closed("speed", o.speed, 0.05, 3.0, "m/s");
  check.in_closed("min_duration", o.min_duration, 1.0 / 30.0, 10.0, "s");
  check.in_closed("max_duration", o.max_duration, 0.1, 30.0, "s");
  check.require(o.max_duration >= o.min_duration, "max_duration", o.max_duration,
                ">= min_duration");
  check.in_closed("max_travel", o.max_travel, 0.1, 2.0, "m");
  check.in_closed("min_swing", o.min_swing, 0.05, 2.0, "s");
  check.in_closed("max_swing_speed", o.max_swing_speed, 0.5, 20.0, "m/s");
  check.in_closed("swing_fraction", o.swing_fraction, 0.2, 1.0);
  check.in_right_open("settle_fraction", o.settle_fraction, 0.0, 0.9);
  check.in_closed("foot_clearance", o.foot_clearance, 0.0, 0.3, "m");
  check.in_right_open("hand_delay", o.hand_delay, 0.0, 1.0);
  check.in_left_open("arm_lead", o.arm_lead, 0.0, 1.0);
  check.in_closed("max_turn", o.max_turn, 0.0, kPi, "rad");
  check.in_closed("max_trim", o.max_trim, 0.0, 30.0, "s");
  check.in_closed("min_walk", o.min_walk, 0.0, 30.0, "s");
  check.in_closed("plant_speed", o.plant_speed, 0.0, 5.0, "m/s");
  check.in_closed("plant_height", o.plant_height, 0.0, 0.5, "m");
}

Vec2d pose_heading(const body::FullPose& pose) {
  MOGRAS_CHECK(!pose.rotations.empty(), "pose_heading: pose without rotations");
  return heading_of(geometry::rodrigues(pose.rotations[0]));
}

WalkKinematics walk_kinematics(const body::BodyModel& model, const body::ShapedBody& shaped,
                               const Clip& walk, const InfillOptions& o) {
  WalkKinematics w;
  const int n = walk.num_frames();
  w.joints.resize(static_cast<std::size_t>(n));
  w.ankle_world.resize(static_cast<std::size_t>(n));
  w.planted.resize(static_cast<std::size_t>(n));
  body::Kinematics k;
  for (int f = 0; f < n; ++f) {
    body::forward_kinematics(model, shaped,
                             frame_full_pose(walk.frames[static_cast<std::size_t>(f)]), k);
    w.joints[static_cast<std::size_t>(f)] = k.positions;
    for (int s = 0; s < 2; ++s)
      w.ankle_world[static_cast<std::size_t>(f)][static_cast<std::size_t>(s)] =
          k.world[static_cast<std::size_t>(kAnkle[s])];
  }
  for (int s = 0; s < 2; ++s) {
    const auto a = static_cast<std::size_t>(kAnkle[s]);
    std::vector<double> speed(static_cast<std::size_t>(n));
    for (int f = 0; f < n; ++f) {
      const int f0 = std::max(0, f - 1), f1 = std::min(n - 1, f + 1);
      const auto u0 = static_cast<std::size_t>(f0), u1 = static_cast<std::size_t>(f1);
      speed[static_cast<std::size_t>(f)] = f1 > f0 ? (w.joints[u1][a] - w.joints[u0][a]).norm() *
                                                         walk.fps / static_cast<double>(f1 - f0)
                                                   : 0.0;
    }
    // Stance height: the median ankle height of the slow frames (the lowest frame when none is
    // slow). Not the lowest: captured heel strikes dip a few cm below the stance height.
    std::vector<double> slow;
    double lowest = INFINITY;
    for (int f = 0; f < n; ++f) {
      const double z = w.joints[static_cast<std::size_t>(f)][a].z();
      lowest = std::min(lowest, z);
      if (speed[static_cast<std::size_t>(f)] <= o.plant_speed) slow.push_back(z);
    }
    double stance = lowest;
    if (!slow.empty()) {
      const auto mid = slow.begin() + static_cast<std::ptrdiff_t>(slow.size() / 2);
      std::nth_element(slow.begin(), mid, slow.end());
      stance = *mid;
    }
    w.stance_height[static_cast<std::size_t>(s)] = stance;
    for (int f = 0; f < n; ++f) {
      const double z = w.joints[static_cast<std::size_t>(f)][a].z();
      w.planted[static_cast<std::size_t>(f)][static_cast<std::size_t>(s)] =
          speed[static_cast<std::size_t>(f)] <= o.plant_speed && z <= stance + o.plant_height;
    }
  }
  return w;
}

double infill_duration(double distance, int steps, double fps, const InfillOptions& o, double busy,
                       double swing) {
  const double sw = swing > 0 ? std::max(swing, o.min_swing) : o.min_swing;
  double T = std::max(o.min_duration, distance / o.speed);
  if (steps > 0 && busy <= 0)
    T = std::max(T, steps * sw / (o.swing_fraction * (1.0 - o.settle_fraction)));
  else if (steps > 0)
    T = std::max(T, (busy + steps * sw / o.swing_fraction) / (1.0 - o.settle_fraction));
  else if (busy > 0)
    T = std::max(T, busy / (1.0 - o.settle_fraction));
  const long m = std::max(1L, std::lround(T * fps));
  return static_cast<double>(m) / fps;
}

BoundaryChoice choose_boundary(const body::BodyModel& model, const body::ShapedBody& shaped,
                               const Clip& walk, const WalkKinematics& kin,
                               const body::FullPose& grasp, const InfillOptions& o, int latest) {
  MOGRAS_CHECK(static_cast<int>(kin.joints.size()) == walk.num_frames(),
               "choose_boundary: walk kinematics of another clip");
  MOGRAS_CHECK(grasp.rotations.size() == static_cast<std::size_t>(kNumJoints),
               "choose_boundary: the grasp pose needs 55 rotations");
  BoundaryChoice out;
  const int last = walk.num_frames() - 1;
  const double fps = walk.fps;
  const int earliest = boundary_window_start(last, fps, o);
  const GraspFeet gf = grasp_feet(model, shaped, grasp);
  const Vec3d pG = gf.joints[0];
  const Vec2d hG = pose_heading(grasp);
  const auto F = footprints(grasp, gf.joints, gf.ankle_world);
  // Single support only when the whole window has no double support (a procedural walk has).
  const bool single = !has_double_support(kin, earliest, last);
  // The first failed rule of the latest supported frame explains a failure.
  std::string first_reason;
  bool any_support = false;
  for (int f = latest >= 0 ? std::min(latest, last) : last; f >= earliest; --f) {
    const auto uf = static_cast<std::size_t>(f);
    const Support sup = support_at(kin, f, fps, single, o.plant_height);
    if (!sup.ok) continue;
    any_support = true;
    const Vec3d pf = kin.joints[uf][0];
    const Vec2d df = forward_direction(walk.frames[uf]);
    const Vec2d delta = (pG - pf).head<2>();
    const double forward = delta.dot(df);
    const double lateral = df.x() * delta.y() - df.y() * delta.x();
    const double chord = delta.norm();
    auto fail = [&](const std::string& why) {
      if (first_reason.empty()) first_reason = why;
    };
    if (forward < 0) {
      fail("the grasp pelvis is behind the walker");
      continue;
    }
    if (chord > 0.01 && std::atan2(std::abs(lateral), forward) > o.max_turn) {
      fail("the grasp pelvis lies too far to the side");
      continue;
    }
    const double turn = angle_between(df, hG);
    if (turn > o.max_turn) {
      fail("the grasp needs a turn above max_turn");
      continue;
    }
    const double vf = (pf - kin.joints[uf - 1][0]).head<2>().dot(df) * fps;
    const auto [C, first] = start_footprints(walk, kin, f, sup, df);
    const StepPlan plan = plan_steps(C, F, first, o);
    const double T = infill_duration(chord, static_cast<int>(plan.steps.size()), fps, o, sup.busy);
    if (T > o.max_duration + 1e-9) {
      fail("the infill would exceed max_duration");
      continue;
    }
    if (vf < 0 || T * vf > 3.0 * forward + 1e-9) {
      fail("the walker cannot stop before the grasp moving forward only");
      continue;
    }
    out.frame = f;
    out.forward = forward;
    out.lateral = lateral;
    out.turn = turn;
    return out;
  }
  out.reason = any_support ? first_reason
                           : "no double- or single-support frame with a landing in the last "
                             "max_trim seconds of the walk";
  return out;
}

int last_double_support(const WalkKinematics& kin, double fps, const InfillOptions& o) {
  const int last = static_cast<int>(kin.joints.size()) - 1;
  const int earliest = boundary_window_start(last, fps, o);
  const bool single = !has_double_support(kin, earliest, last);
  for (int f = last; f >= earliest; --f)
    if (support_at(kin, f, fps, single, o.plant_height).ok) return f;
  return -1;
}

InfillPlan infill(const body::BodyModel& model, const body::ShapedBody& shaped, const Clip& walk,
                  const WalkKinematics& kin, int boundary, const body::FullPose& grasp,
                  const InfillOptions& o) {
  validate(o);
  MOGRAS_CHECK(boundary >= 1 && boundary < walk.num_frames(), "infill: boundary frame "
                                                                  << boundary << " outside [1, "
                                                                  << walk.num_frames() - 1 << "]");
  MOGRAS_CHECK(grasp.rotations.size() == static_cast<std::size_t>(kNumJoints),
               "infill: the grasp pose needs 55 rotations");
  const auto ub = static_cast<std::size_t>(boundary);
  const double fps = walk.fps;
  InfillPlan plan;
  plan.boundary = boundary;
  const body::FullPose P0 = frame_full_pose(walk.frames[ub]);
  const body::FullPose Pm = frame_full_pose(walk.frames[ub - 1]);
  const Vec3d J0 = shaped.joints[0];
  const Vec3d pf = kin.joints[ub][0], pm = kin.joints[ub - 1][0];
  const Vec3d vf = (pf - pm) * fps;
  const Vec2d df = forward_direction(walk.frames[ub]);
  const GraspFeet gf = grasp_feet(model, shaped, grasp);
  const Vec3d pG = gf.joints[0];

  const auto F = footprints(grasp, gf.joints, gf.ankle_world);
  const int last = walk.num_frames() - 1;
  Support sup = support_at(kin, boundary, fps,
                           !has_double_support(kin, boundary_window_start(last, fps, o), last),
                           o.plant_height);
  if (!sup.ok) sup = Support{};  // treated as double support (the caller chose the frame)
  const auto [C, first] = start_footprints(walk, kin, boundary, sup, df);
  const StepPlan sp = plan_steps(C, F, first, o);
  const int N = static_cast<int>(sp.steps.size());
  plan.distance = (pG - pf).head<2>().norm();
  // The swing-speed cap lengthens the infill only as far as the forward-only root and
  // max_duration allow (the boundary was chosen with the shorter duration).
  const double T0 = infill_duration(plan.distance, N, fps, o, sup.busy);
  double T = T0;
  {
    const double Ts = infill_duration(plan.distance, N, fps, o, sup.busy, sp.swing);
    const double ahead = (pG - pf).head<2>().dot(df), vdf = vf.head<2>().dot(df);
    const double cap = std::min(o.max_duration, vdf > 1e-9 ? 3.0 * ahead / vdf : INFINITY);
    const double cap_frames = std::floor(cap * fps + 1e-9) / fps;
    if (Ts > T0) T = std::max(T0, std::min(Ts, cap_frames));
  }
  plan.duration = T;
  plan.steps = N;
  if (T > o.max_duration + 1e-9) {
    plan.reason = "the infill would exceed max_duration";
    return plan;
  }
  const int m = static_cast<int>(std::lround(T * fps));
  std::vector<Step> steps = sp.steps;
  // Step timing follows the pelvis: step k lands when the pelvis has covered the fraction of
  // its chord that the step's footprint covers of the foot's way (never before the previous
  // swing has ended plus a double support, all swings within T (1 - settle_fraction)).
  const double tau = N > 0 ? (T * (1.0 - o.settle_fraction) - sup.busy) / N : 0.0;
  const double swing = o.swing_fraction * tau, gap = tau - swing;
  if (N > 0 && swing > 0) plan.swing_speed = sp.swing * o.max_swing_speed / swing;
  {
    const Vec2d chord = (pG - pf).head<2>();
    const double D = chord.norm();
    const Vec2d cdir = D > 1e-9 ? Vec2d(chord / D) : df;
    const double vc = D > 1e-9 ? std::clamp(vf.head<2>().dot(cdir) * T / D, 0.0, 3.0) : 0.0;
    auto progress_time = [&](double w) {  // t with h10(u) vc + h01(u) = w (monotone in u)
      double lo = 0, hi = 1;
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        (h10(mid) * vc + h01(mid) < w ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi) * T;
    };
    const double end = T * (1.0 - o.settle_fraction);
    double earliest = sup.busy > 0 ? sup.busy + gap : 0.0;
    for (int k = 0; k < N; ++k) {
      auto& st = steps[static_cast<std::size_t>(k)];
      const double latest_end = end - (N - 1 - k) * tau;  // room for the remaining steps
      double t1 = std::clamp(progress_time(st.fraction), earliest + swing, latest_end);
      st.t1 = t1;
      st.t0 = t1 - swing;
      earliest = t1 + gap;
    }
  }

  // Rotation channels: R_f, the walk's angular velocity and the offset to the grasp.
  const std::vector<Mat3d> Rf = local_rotations(P0), Rm = local_rotations(Pm);
  std::vector<Vec3d> w(kNumJoints), r(kNumJoints);
  for (int j = 0; j < kNumJoints; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    w[uj] = geometry::axis_angle(Rm[uj].transpose() * Rf[uj]) * fps;
    r[uj] = geometry::axis_angle(Rf[uj].transpose() * geometry::rodrigues(grasp.rotations[uj]));
  }
  const auto legs = leg_chains(shaped);
  plan.frames.resize(static_cast<std::size_t>(m));
  plan.planted.resize(static_cast<std::size_t>(m));
  plan.min_progress_rate = INFINITY;
  Vec3d prev = pf;
  for (int i = 1; i <= m; ++i) {
    const double u = static_cast<double>(i) / m, t = u * T;
    body::FullPose& out = plan.frames[static_cast<std::size_t>(i - 1)];
    if (i == m) {
      out = grasp;
      plan.planted[static_cast<std::size_t>(i - 1)] = {true, true};
    } else {
      const Vec3d p_root = h00(u) * pf + h10(u) * T * vf + h01(u) * pG;
      out.rotations.resize(kNumJoints);
      std::vector<Mat3d> R(kNumJoints);
      const double uh = std::clamp((u - o.hand_delay) / (1.0 - o.hand_delay), 0.0, 1.0);
      const double ua = std::min(1.0, u / o.arm_lead);
      for (int j = 0; j < kNumJoints; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        const bool hand = j >= body::kLeftHandJoints.begin;
        const bool arm = j >= body::kLeftCollar && j <= body::kRightWrist && j != body::kNeck &&
                         j != body::kHead;
        const Vec3d d = hand  ? Vec3d(h01(uh) * r[uj])
                        : arm ? Vec3d(h10(ua) * o.arm_lead * T * w[uj] + h01(ua) * r[uj])
                              : Vec3d(h10(u) * T * w[uj] + h01(u) * r[uj]);
        R[uj] = Rf[uj] * geometry::rodrigues(d);
      }
      const Mat3d W0 = R[0];
      std::array<Footprint, 2> targets;
      std::array<bool, 2> planted_now{};
      for (int s = 0; s < 2; ++s) {
        const auto us = static_cast<std::size_t>(s);
        Footprint target = C[us];
        bool planted = true;
        if (s == sup.swinging && boundary + i < sup.landing) {
          // Finishing the walk's swing along its own trajectory.
          const auto uw = static_cast<std::size_t>(boundary + i);
          target =
              footprints(frame_full_pose(walk.frames[uw]), kin.joints[uw], kin.ankle_world[uw])[us];
          planted = false;
        } else if (sp.slides[us]) {
          target = blend(C[us], F[us], h01(u));
        } else {
          for (const Step& st : steps) {
            if (st.side != s || t < st.t0) continue;
            if (t >= st.t1) {
              target = st.to;
              continue;
            }
            const double v = (t - st.t0) / (st.t1 - st.t0);
            // The foot rises before it travels and sets down after (lift fraction 15 %).
            const double x = std::clamp((v - 0.15) / 0.7, 0.0, 1.0);
            const double g = (3.0 - 2.0 * x) * x * x;
            target = blend(st.from, st.to, g);
            const double sn = std::sin(kPi * v);
            target.ankle.z() += st.clearance * (2.0 * sn - sn * sn);
            planted = false;
          }
        }
        targets[us] = target;
        planted_now[us] = planted;
      }
      // The pelvis no higher than both legs reach (the rigid-leg arc over each target).
      Vec3d p = p_root;
      for (int s = 0; s < 2; ++s) {
        const auto us = static_cast<std::size_t>(s);
        const LegChain& c = legs[us];
        const Vec3d offset = W0 * (c.hip_rest - J0);
        const double reach = (c.l1 + c.l2) * (1.0 - 1e-9);
        const double horiz = (p.head<2>() + offset.head<2>() - targets[us].ankle.head<2>()).norm();
        if (horiz < reach)
          p.z() = std::min(
              p.z(), targets[us].ankle.z() + std::sqrt(reach * reach - horiz * horiz) - offset.z());
      }
      out.transl = p - J0;
      for (int s = 0; s < 2; ++s) {
        const auto us = static_cast<std::size_t>(s);
        const Footprint& target = targets[us];
        const LegChain& c = legs[us];
        const Vec3d hip = p + W0 * (c.hip_rest - J0);
        const auto ih = static_cast<std::size_t>(kHip[s]), ik = static_cast<std::size_t>(kKnee[s]),
                   ia = static_cast<std::size_t>(kAnkle[s]);
        const Vec3d reached =
            solve_leg(c, W0, hip, target.ankle, target.world, R[ih], R[ik], R[ia]);
        R[static_cast<std::size_t>(kToe[s])] = target.toe;
        plan.planted[static_cast<std::size_t>(i - 1)][us] = planted_now[us];
        if (planted_now[us])
          plan.max_ik_error = std::max(plan.max_ik_error, (reached - target.ankle).norm());
      }
      for (int j = 0; j < kNumJoints; ++j)
        out.rotations[static_cast<std::size_t>(j)] =
            geometry::axis_angle(R[static_cast<std::size_t>(j)]);
    }
    const Vec3d p = out.transl + J0;
    plan.min_progress_rate = std::min(plan.min_progress_rate, (p - prev).head<2>().dot(df) * fps);
    prev = p;
  }
  plan.feasible = true;
  return plan;
}

}  // namespace mogras::motion
