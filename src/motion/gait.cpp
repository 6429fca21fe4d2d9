#include "mogras/motion/gait.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/geometry/rotation.hpp"

// The rules in full (moved here from mogras/motion/gait.hpp; docs/ has the
// user-facing description).
//
// Procedural walks: a parametric gait on the body model's own skeleton (rest joints of
// body::shape_body(model, betas)), returned as a motion::Clip in a Z-up world.
//
// World and facing. global_orient = Rz(heading) * Rz(90 deg) * Rx(90 deg) * (pelvis yaw
// oscillation): Rz(90) Rx(90) is the canonical rotation taking SMPL-X's +Y up to +Z and its
// facing +Z to world +X, so heading 0 walks along +X; the heading grows at turn_rate (rad/s,
// positive = counter-clockwise seen from above = turning left) along a constant-curvature path
// of the pelvis centre line that starts at the origin at t = 0 (frame 0 is at the origin up to
// the lateral sway). The floor is z = 0: the lowest rest vertex of the shaped body touches it
// when the foot is flat.
//
// Timing. step length L (m) and speed v (m/s) fix the step time L / v, the stride time
// T = 2 L / v and the cadence 60 v / L steps/min (or cadence given, L = 60 v / cadence).
// The left heel strikes at t = -phase T + k T, the right one half a stride later; each foot
// is planted for duty_factor T and swings for the rest.
//
// Footprints. The k-th planting of a foot is at the centre-line point of its mid-stance time
// (heel strike + duty_factor T / 2), offset sideways by +-step_width / 2, the foot turned to
// the heading there. A planted foot is flat and does not move at all: its ankle joint is
// exactly at the footprint (height: the rest ankle above the rest floor) and its world
// rotation is Rz(foot heading) * canonical. A swinging foot stays flat, rises
// foot_clearance (2 s - s^2), s = sin(pi u) (u the swing fraction), and travels to the next
// footprint during u in [lift_fraction, 1 - lift_fraction] (position and heading along a
// cubic whose end slopes make the foot start and end its travel at about the walking speed,
// so it neither trails the hip after lift-off nor waits ahead of it), so the sole leaves and
// meets the floor vertically.
//
// Legs: analytic two-bone IK (hip-knee-ankle, bone lengths of the rest skeleton) with the knee
// in the plane through the hip-ankle line and the foot's forward direction; the hip and shin
// frames come from that plane, the ankle rotation then gives the foot's target orientation.
// Pelvis height (vertical bob): at each frame, h_s = the highest pelvis for which planted foot
// s's ankle is at max_leg_extension (thigh + shin) from the hip (the rigid-leg arc over the
// foot), h = soft-min(rest pelvis height, h_s over the planted feet) with
// softmin(x) = min - k log sum exp(-(x_i - min) / k), k = 1 cm (smooth, never above any h_s);
// then h <- h_low + bob_fraction (h - h_low), h_low the lowest h of the clip. So planted ankles
// are always reached exactly (ConfigError if a step is too long for the leg), the pelvis is
// highest at mid-stance and lowest in double support (two bobs per stride), and the stance
// knee stays nearly at one flexion (which keeps the shin, and the sole vertices skinned to
// it, from sweeping the floor).
//
// Pelvis: lateral sway toward the planted foot sway_amplitude cos(2 pi (t - m_left) / T), yaw
// oscillation (the hip of the forward leg forward). The spine turns the thorax against the
// pelvis, the neck keeps the head on the heading. Arms: lowered by arm_down from the T-pose,
// swinging about the lateral axis with amplitude arm_swing, opposite to the leg of their side
// (left arm forward when the right heel strikes), elbows flexed by elbow_flexion (more when
// the arm is forward). Fingers, jaw and eyes stay at zero.

namespace mogras::motion {

namespace {

using geometry::rot_x;
using geometry::rot_y;
using geometry::rot_z;

/// Canonical SMPL-X frame (+Y up, facing +Z) -> world (+Z up, facing +X).
Mat3d canonical_to_world() {
  return rot_z(kPi / 2) * rot_x(kPi / 2);
}

/// Unit component of v perpendicular to the unit vector axis.
Vec3d perpendicular(const Vec3d& v, const Vec3d& axis) {
  return (v - v.dot(axis) * axis).normalized();
}

/// Orthonormal frame [bone, forward', bone x forward'] with forward' the part of `forward`
/// perpendicular to the bone.
Mat3d bone_frame(const Vec3d& bone, const Vec3d& forward) {
  Mat3d F;
  const Vec3d f = perpendicular(forward, bone);
  F.col(0) = bone;
  F.col(1) = f;
  F.col(2) = bone.cross(f);
  return F;
}

struct Foot {
  Vec3d ankle;     ///< world
  double yaw = 0;  ///< heading of the foot
  bool planted = false;
};

/// The plan: path, timing and footprints; every quantity a function of time.
class Plan {
 public:
  Plan(const GaitOptions& o, double step_length, const std::array<double, 2>& ankle_height,
       double half_width)
      : o_(o), ankle_height_(ankle_height), half_width_(half_width) {
    T_ = 2.0 * step_length / o.speed;
    t0_ = -o.phase * T_;
  }
  double stride_time() const { return T_; }

  Vec2d centre(double t) const {
    const double w = o_.turn_rate, p0 = o_.heading;
    if (std::abs(w) < 1e-9) return o_.speed * t * Vec2d(std::cos(p0), std::sin(p0));
    const double r = o_.speed / w;
    return r * Vec2d(std::sin(p0 + w * t) - std::sin(p0), std::cos(p0) - std::cos(p0 + w * t));
  }
  double heading(double t) const { return o_.heading + o_.turn_rate * t; }
  static Vec2d left_of(double heading) { return {-std::sin(heading), std::cos(heading)}; }

  /// Heel strike k of side s (0 left, 1 right).
  double heel_strike(int s, long k) const { return t0_ + 0.5 * s * T_ + k * T_; }
  Foot footprint(int s, long k) const {
    const double mid = heel_strike(s, k) + 0.5 * o_.duty_factor * T_;
    const double h = heading(mid);
    const double side = s == 0 ? 1.0 : -1.0;
    const Vec2d xy = centre(mid) + side * half_width_ * left_of(h);
    Foot f;
    f.ankle = Vec3d(xy.x(), xy.y(), ankle_height_[static_cast<std::size_t>(s)]);
    f.yaw = h;
    f.planted = true;
    return f;
  }
  Foot foot(int s, double t) const {
    const long k = static_cast<long>(std::floor((t - heel_strike(s, 0)) / T_));
    const double local = t - heel_strike(s, k);
    const double stance = o_.duty_factor * T_;
    const Foot a = footprint(s, k);
    if (local < stance) return a;
    const Foot b = footprint(s, k + 1);
    const double u = std::clamp((local - stance) / (T_ - stance), 0.0, 1.0);
    const double lf = o_.lift_fraction;
    // Horizontal progress: a cubic with end slopes m such that the foot starts and ends its
    // travel at about the walking speed (so it neither trails the hip after lift-off nor waits
    // ahead of it before touch-down); m <= 1 keeps it monotone.
    const double travel = (b.ankle - a.ankle).head<2>().norm();
    const double moving = (1.0 - 2.0 * lf) * (T_ - stance);
    const double m = travel > 1e-9 ? std::clamp(o_.speed * moving / travel, 0.0, 1.0) : 0.0;
    const double x = std::clamp((u - lf) / (1.0 - 2.0 * lf), 0.0, 1.0);
    const double g = (2.0 * m - 2.0) * x * x * x + (3.0 - 3.0 * m) * x * x + m * x;
    // Vertical: clearance (2 s - s^2), s = sin(pi u): twice sin's initial rise, peak at u = 1/2.
    const double sn = std::sin(kPi * u);
    Foot f;
    f.ankle = a.ankle + g * (b.ankle - a.ankle);
    f.ankle.z() =
        a.ankle.z() + (b.ankle.z() - a.ankle.z()) * g + o_.foot_clearance * (2.0 * sn - sn * sn);
    f.yaw = a.yaw + g * (b.yaw - a.yaw);
    f.planted = false;
    return f;
  }

  /// Pelvis joint position (height relative to `height`) and world rotation.
  Vec3d pelvis(double t, double height) const {
    const double mid_left = t0_ + 0.5 * o_.duty_factor * T_;
    const double sway = o_.sway_amplitude * std::cos(2.0 * kPi * (t - mid_left) / T_);
    const Vec2d xy = centre(t) + sway * left_of(heading(t));
    return {xy.x(), xy.y(), height};
  }
  double pelvis_yaw(double t) const {
    return -o_.pelvis_yaw * std::cos(2.0 * kPi * (t - t0_) / T_);
  }
  Mat3d pelvis_rotation(double t) const {
    return rot_z(heading(t) + pelvis_yaw(t)) * canonical_to_world();
  }
  /// Forward swing of the left arm (rad); the right arm swings the opposite way.
  double arm_swing(double t) const {
    return o_.arm_swing * std::cos(2.0 * kPi * (t - heel_strike(1, 0)) / T_);
  }

 private:
  const GaitOptions& o_;
  std::array<double, 2> ankle_height_;
  double half_width_ = 0;
  double T_ = 1, t0_ = 0;
};

struct Leg {
  int hip, knee, ankle;
  double l1, l2;  ///< thigh, shin
  Vec3d b0, c0;   ///< rest bone directions (canonical)
  Mat3d thigh_rest, shin_rest;
};

struct LegPose {
  Mat3d hip_world, knee_world;
};

/// Two-bone IK: the world rotations of thigh and shin putting the ankle at `target` (clamped
/// to the reach), the knee toward `forward`.
LegPose solve_leg(const Leg& leg, const Vec3d& hip, const Vec3d& target, const Vec3d& forward) {
  Vec3d dv = target - hip;
  double d = dv.norm();
  const Vec3d u = dv / d;
  const double reach = (leg.l1 + leg.l2) * (1.0 - 1e-12);
  const double inner = std::abs(leg.l1 - leg.l2) * (1.0 + 1e-9) + 1e-9;
  d = std::clamp(d, inner, reach);
  const Vec3d n = perpendicular(forward, u);
  const double cos_a =
      std::clamp((leg.l1 * leg.l1 + d * d - leg.l2 * leg.l2) / (2.0 * leg.l1 * d), -1.0, 1.0);
  const double sin_a = std::sqrt(std::max(0.0, 1.0 - cos_a * cos_a));
  const Vec3d b = cos_a * u + sin_a * n;  // thigh direction
  const Vec3d knee = hip + leg.l1 * b;
  const Vec3d c = (hip + d * u - knee).normalized();
  LegPose out;
  out.hip_world = bone_frame(b, n) * leg.thigh_rest.transpose();
  out.knee_world = bone_frame(c, n) * leg.shin_rest.transpose();
  return out;
}

}  // namespace

void validate(const GaitOptions& o) {
  const OptionCheck check("gait");
  check.in_left_open("speed", o.speed, 0.05, 3.0, "m/s");
  check.in_closed("step_length", o.step_length, 0.0, 1.5, "m (0: from cadence)");
  check.in_closed("cadence", o.cadence, 0.0, 240.0, "steps/min (0: from step_length)");
  check.require(!(o.step_length > 0 && o.cadence > 0), "cadence", o.cadence,
                "0 when step_length is given (give step_length or cadence, not both; the other "
                "follows)");
  check.require(!(o.step_length == 0 && o.cadence == 0), "cadence", o.cadence,
                "> 0 when step_length is 0 (step_length and cadence are both 0; give one of them)");
  const double L = o.step_length > 0 ? o.step_length : 60.0 * o.speed / o.cadence;
  check.in_closed("step_length (derived from cadence)", L, 0.1, 1.5, "m");
  check.in_closed("arm_swing", o.arm_swing, -1.2, 1.2, "rad");
  check.in_closed("turn_rate", o.turn_rate, -2.0, 2.0, "rad/s");
  check.in_closed("duration", o.duration, 0.2, 10.0, "s");
  check.in_closed("fps", o.fps, 1.0, 1000.0);
  check.finite("heading", o.heading);
  check.in_right_open("phase", o.phase, 0.0, 1.0);
  check.in_closed("duty_factor", o.duty_factor, 0.5, 0.8);
  check.in_closed("foot_clearance", o.foot_clearance, 0.01, 0.3, "m");
  check.in_closed("lift_fraction", o.lift_fraction, 0.0, 0.3);
  check.in_closed("step_width", o.step_width, 0.0, 0.6, "m (0: the rest ankles')");
  check.in_closed("bob_fraction", o.bob_fraction, 0.0, 1.0);
  check.in_closed("sway_amplitude", o.sway_amplitude, 0.0, 0.1, "m");
  check.in_closed("pelvis_yaw", o.pelvis_yaw, -0.5, 0.5, "rad");
  check.in_closed("arm_down", o.arm_down, 0.0, 1.6, "rad");
  check.in_closed("elbow_flexion", o.elbow_flexion, 0.0, 2.0, "rad");
  check.in_closed("max_leg_extension", o.max_leg_extension, 0.8, 0.999);
  for (double b : o.betas) check.finite("betas", b);
}

Clip make_walk(const body::BodyModel& model, const GaitOptions& o, GaitInfo* info) {
  validate(o);
  if (static_cast<int>(o.betas.size()) > model.num_betas())
    throw ConfigError(std::string("gait option betas: ") + std::to_string(o.betas.size()) +
                      " given, the body model " + model.source + " has " +
                      std::to_string(model.num_betas()));
  const body::ShapedBody shaped = body::shape_body(model, o.betas);
  const std::vector<Vec3d>& J = shaped.joints;
  const double floor_y = shaped.vertices.col(1).minCoeff();
  const double L = o.step_length > 0 ? o.step_length : 60.0 * o.speed / o.cadence;
  const Mat3d C = canonical_to_world();

  std::array<Leg, 2> legs;
  const int hips[2] = {body::kLeftHip, body::kRightHip};
  const int knees[2] = {body::kLeftKnee, body::kRightKnee};
  const int ankles[2] = {body::kLeftAnkle, body::kRightAnkle};
  std::array<double, 2> ankle_height{};
  for (int s = 0; s < 2; ++s) {
    Leg& g = legs[static_cast<std::size_t>(s)];
    g.hip = hips[s];
    g.knee = knees[s];
    g.ankle = ankles[s];
    const Vec3d thigh = J[g.knee] - J[g.hip], shin = J[g.ankle] - J[g.knee];
    g.l1 = thigh.norm();
    g.l2 = shin.norm();
    MOGRAS_CHECK(g.l1 > 1e-3 && g.l2 > 1e-3,
                 "body model " << model.source << ": degenerate leg bones");
    g.b0 = thigh / g.l1;
    g.c0 = shin / g.l2;
    g.thigh_rest = bone_frame(g.b0, Vec3d::UnitZ());
    g.shin_rest = bone_frame(g.c0, Vec3d::UnitZ());
    ankle_height[static_cast<std::size_t>(s)] = J[g.ankle].y() - floor_y;
  }
  const double half_width =
      o.step_width > 0 ? 0.5 * o.step_width
                       : 0.5 * std::abs(J[body::kLeftAnkle].x() - J[body::kRightAnkle].x());
  const Plan plan(o, L, ankle_height, half_width);

  const int n = static_cast<int>(std::lround(o.duration * o.fps)) + 1;
  std::vector<double> times(static_cast<std::size_t>(n));
  for (int f = 0; f < n; ++f) times[static_cast<std::size_t>(f)] = f / o.fps;

  // Pelvis height per frame: the soft minimum over the planted feet of the highest pelvis for
  // which that ankle is at max_leg_extension of the leg (the rigid-leg arc), capped at the
  // rest pelvis height, then blended toward its lowest value by 1 - bob_fraction.
  const Vec3d j0 = J[body::kPelvis];
  const double rest_height = j0.y() - floor_y;
  const double k_soft = 0.01;  // m, soft-minimum scale
  std::vector<double> heights(static_cast<std::size_t>(n));
  double lowest = rest_height;
  for (int f = 0; f < n; ++f) {
    const double t = times[static_cast<std::size_t>(f)];
    const Vec3d p = plan.pelvis(t, 0.0);
    const Mat3d W0 = plan.pelvis_rotation(t);
    double sum = 0.0, hmin = rest_height;
    std::array<double, 3> h{};  // rest height, then both feet
    int m = 0;
    h[static_cast<std::size_t>(m++)] = rest_height;
    for (int s = 0; s < 2; ++s) {
      const Foot ft = plan.foot(s, t);
      const Leg& g = legs[static_cast<std::size_t>(s)];
      const Vec3d hip = p + W0 * (J[g.hip] - j0);  // with pelvis height 0
      // A swinging foot may straighten the leg further (it is not fixed to the floor).
      const double reach = (ft.planted ? o.max_leg_extension : 0.999) * (g.l1 + g.l2);
      const double horiz = (hip - ft.ankle).head<2>().norm();
      if (horiz >= reach) {
        std::ostringstream os;
        os << "gait options: step_length " << L << " m is too long for the leg (thigh + shin "
           << g.l1 + g.l2 << " m): a planted ankle is " << horiz << " m from the hip horizontally";
        throw ConfigError(os.str());
      }
      h[static_cast<std::size_t>(m++)] =
          ft.ankle.z() - hip.z() + std::sqrt(reach * reach - horiz * horiz);
    }
    for (int i = 0; i < m; ++i) hmin = std::min(hmin, h[static_cast<std::size_t>(i)]);
    for (int i = 0; i < m; ++i) sum += std::exp(-(h[static_cast<std::size_t>(i)] - hmin) / k_soft);
    heights[static_cast<std::size_t>(f)] = hmin - k_soft * std::log(sum);
    lowest = std::min(lowest, heights[static_cast<std::size_t>(f)]);
  }
  double mean_height = 0.0;
  for (double& h : heights) {
    h = lowest + o.bob_fraction * (h - lowest);
    mean_height += h / n;
  }

  Clip clip;
  clip.id = "procedural";
  clip.source = "procedural";
  clip.fps = o.fps;
  clip.betas = o.betas;
  clip.frames.resize(static_cast<std::size_t>(n));
  if (info) {
    *info = GaitInfo{};
    info->step_length = L;
    info->cadence = 60.0 * o.speed / L;
    info->stride_time = plan.stride_time();
    info->pelvis_height = mean_height;
    info->floor_offset = floor_y;
  }
  auto set = [](ClipFrame& fr, int joint, const Mat3d& R) {
    fr.body[static_cast<std::size_t>(joint - 1)] = geometry::axis_angle(R);
  };
  for (int f = 0; f < n; ++f) {
    const double t = times[static_cast<std::size_t>(f)];
    ClipFrame& fr = clip.frames[static_cast<std::size_t>(f)];
    const Vec3d pelvis = plan.pelvis(t, heights[static_cast<std::size_t>(f)]);
    const Mat3d W0 = plan.pelvis_rotation(t);
    fr.transl = pelvis - j0;
    fr.global_orient = geometry::axis_angle(W0);
    const Mat3d W0r = geometry::rodrigues(fr.global_orient);

    // Trunk: thorax against the pelvis, head on the heading.
    const double yaw = plan.pelvis_yaw(t);
    set(fr, body::kSpine1, rot_y(-0.5 * yaw));
    set(fr, body::kSpine2, rot_y(-0.5 * yaw));
    set(fr, body::kSpine3, rot_y(-0.5 * yaw));
    set(fr, body::kNeck, rot_y(0.5 * yaw));

    // Arms.
    const double swing_left = plan.arm_swing(t);
    const double swings[2] = {swing_left, -swing_left};
    for (int s = 0; s < 2; ++s) {
      const double side = s == 0 ? 1.0 : -1.0;  // left arm along +X at rest
      const double sw = swings[s];
      set(fr, s == 0 ? body::kLeftShoulder : body::kRightShoulder,
          rot_x(-sw) * rot_z(-side * o.arm_down));
      const double e = o.elbow_flexion + 0.3 * std::max(sw, 0.0);
      set(fr, s == 0 ? body::kLeftElbow : body::kRightElbow, rot_y(-side * e));
    }

    // Legs.
    for (int s = 0; s < 2; ++s) {
      const Leg& g = legs[static_cast<std::size_t>(s)];
      const Foot ft = plan.foot(s, t);
      const Vec3d hip = pelvis + W0r * (J[g.hip] - j0);
      const Vec3d forward(std::cos(ft.yaw), std::sin(ft.yaw), 0.0);
      const LegPose lp = solve_leg(g, hip, ft.ankle, forward);
      const Mat3d foot_world = rot_z(ft.yaw) * C;
      set(fr, g.hip, W0r.transpose() * lp.hip_world);
      const Mat3d Rh = geometry::rodrigues(fr.body[static_cast<std::size_t>(g.hip - 1)]);
      const Mat3d Wh = W0r * Rh;
      set(fr, g.knee, Wh.transpose() * lp.knee_world);
      const Mat3d Wk = Wh * geometry::rodrigues(fr.body[static_cast<std::size_t>(g.knee - 1)]);
      set(fr, g.ankle, Wk.transpose() * foot_world);
      if (info) {
        const Vec3d knee = hip + Wh * (J[g.knee] - J[g.hip]);
        const Vec3d ankle = knee + Wk * (J[g.ankle] - J[g.knee]);
        if (ft.planted)
          info->max_planted_ik_error =
              std::max(info->max_planted_ik_error, (ankle - ft.ankle).norm());
      }
      if (info) {
        if (s == 0) {
          info->planted.push_back({false, false});
          info->ankle_target.push_back({Vec3d::Zero(), Vec3d::Zero()});
        }
        info->planted.back()[static_cast<std::size_t>(s)] = ft.planted;
        info->ankle_target.back()[static_cast<std::size_t>(s)] = ft.ankle;
      }
    }
  }
  return clip;
}

}  // namespace mogras::motion
