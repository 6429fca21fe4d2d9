#include "mogras/motion/retarget.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <span>
#include <string>

#include "mogras/body/jacobian.hpp"
#include "mogras/body/joint_limits.hpp"
#include "mogras/body/reposing.hpp"
#include "mogras/body/skeleton.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/geometry/rotation.hpp"

// The rules in full (moved here from mogras/motion/retarget.hpp; docs/ has the
// user-facing description).
//
// Retargeting a tracked skeleton onto the body model: fit the model's pose (transl,
// global_orient, the 21 body joints) to target positions of some of its joints, frame by
// frame, by Levenberg-Marquardt on the analytic joint Jacobian (body/jacobian.hpp).
//
// Why directions: the source skeleton's bone lengths and proportions differ from the model's
// (CMU's thorax is short, its hip joints sit forward of the pelvis, ...), so fitting absolute
// positions would bend the model's limbs to make up for the length differences (a longer
// source leg straightens the model's knee). Instead the fit matches, for every mapped segment,
// the model segment to the source segment's DIRECTION at the model's own length, and only the
// pelvis to a position. Residuals (metres), per frame:
//   root       w_root (p_pelvis - s q_pelvis)
//   segment    (p_b - p_a) - |J_b - J_a| unit(q_b - q_a)    for each mapped joint b, a its
//              nearest mapped ancestor in the SMPL-X tree; the two hips (when both are mapped
//              under the pelvis) form one segment right_hip -> left_hip instead, so a source
//              whose hip joints sit forward of or below its root does not tilt the pelvis.
//              Segments whose source length is below 1e-6 m in a frame are skipped there.
//              Feet (ankle -> foot) with a source rest pose: skeletons put the foot joint at
//              different heights (CMU's toe base is 10 deg below its ankle at rest, SMPL-X's
//              ~20 deg), so both rest poses are taken as flat-footed and the source direction's
//              elevation is raised by (model rest elevation - source rest elevation), keeping
//              its heading; otherwise the model's soles would tilt toe-up by the difference.
//   prior      sqrt(pose_prior) theta_k, k = 1..21 (keeps undetermined twists and unmapped
//              joints near the rest pose)
// p = posed model joints, J = shaped rest joints, q = source positions, s = body_scale (the
// model's leg length / the source's, hip-knee-ankle over both sides at frame 0; all mapped
// segments if the legs are not mapped), so the pelvis trajectory is scaled like the legs and
// the feet do not slide. Joint limits: after every step each body joint's axis-angle is
// clamped into body::smplx_joint_limits() (projected LM). Frame 0 starts from the rest pose
// rigidly aligned to the targets (Kabsch over the mapped joints about the pelvis); every later
// frame starts from the previous frame's solution, translated by the pelvis target's motion.
//
// Floor: after the fit the clip is shifted along z so that the lowest sole vertex over the
// planted frames is at z = 0. A foot is planted in a frame when the horizontal speed of its
// sole vertices' centroid (central differences) is below planted_speed. If no frame is planted
// the lowest sole vertex of all frames is used, with a warning. Before the shift, a tilted
// capture floor is levelled (level_floor): a line z = a + b t is fitted by least squares to
// the lowest sole points of the planted feet, t their coordinate along the main horizontal
// direction u of those points, and the whole clip is turned by atan(b) about the horizontal
// axis z x u through their centroid (body::move_rigidly), when the points spread over at
// least level_min_extent along u and the tilt is at most level_max_tilt. (The CMU example
// walk's floor rises ~5 cm over its 3.7 m: ~0.8 deg.) The planted flags are recomputed after
// the turn. Then the clip is shifted so the lowest planted sole vertex is at z = 0, and a
// second pass (contact_weight > 0) refits every frame from its first-pass pose with one more
// residual per planted foot, contact_weight * z of its lowest sole vertex (vertex Jacobian),
// to the targets moved like the clip; the shift is then recomputed over the same planted set
// (the final shift puts the lowest planted sole vertex at z = 0 again). The source's pelvis
// height and leg lengths rarely agree with the model's to the centimetre through a stance,
// which the first pass alone leaves as feet floating or sinking by a few centimetres.

namespace mogras::motion {

namespace {

constexpr int kFitJoints = 1 + body::kNumBodyJoints;  // pelvis + 21
constexpr int kParams = 3 + 3 * kFitJoints;           // 69
using ParamVec = Eigen::Matrix<double, kParams, 1>;
using ParamMat = Eigen::Matrix<double, kParams, kParams>;

struct Segment {
  int a = 0, b = 0;    // model joints
  int ia = 0, ib = 0;  // indices into track.joints
  double length = 0;   // model rest length
  double pitch = 0;    // rad added to the source direction's elevation (feet)
};

// Unit target direction of a segment in frame q; false if the source segment is degenerate.
bool target_direction(const Segment& sg, const std::vector<Vec3d>& q, Vec3d& u) {
  const Vec3d d = q[static_cast<std::size_t>(sg.ib)] - q[static_cast<std::size_t>(sg.ia)];
  const double n = d.norm();
  if (!(n > 1e-6)) return false;
  u = d / n;
  if (sg.pitch != 0) {
    const double h = std::hypot(u.x(), u.y());
    if (h > 1e-6) {
      const double e = std::clamp(std::atan2(u.z(), h) + sg.pitch, -kPi / 2, kPi / 2);
      u = Vec3d(std::cos(e) * u.x() / h, std::cos(e) * u.y() / h, std::sin(e));
    }
  }
  return true;
}

body::FullPose pose_of(const ParamVec& x) {
  body::FullPose p;
  p.transl = x.segment<3>(0);
  p.rotations.assign(body::kNumJoints, Vec3d::Zero());
  for (int k = 0; k < kFitJoints; ++k)
    p.rotations[static_cast<std::size_t>(k)] = x.segment<3>(3 + 3 * k);
  return p;
}

// Rotation R minimising sum |R a_i - b_i|^2 (Kabsch).
Mat3d kabsch(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b) {
  Mat3d H = Mat3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) H += a[i] * b[i].transpose();
  Eigen::JacobiSVD<Mat3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3d U = svd.matrixU(), V = svd.matrixV();
  Mat3d D = Mat3d::Identity();
  D(2, 2) = (V * U.transpose()).determinant() < 0 ? -1.0 : 1.0;
  return V * D * U.transpose();
}

class FrameFitter {
 public:
  FrameFitter(const body::BodyModel& model, const body::ShapedBody& shaped,
              std::vector<Segment> segments, const RetargetOptions& options)
      : model_(model), shaped_(shaped), segments_(std::move(segments)), opt_(options) {}

  // Cost 0.5 |r|^2 (prior included) at x; fills the Gauss-Newton system when asked.
  double evaluate(const ParamVec& x, const std::vector<Vec3d>& q, double s, bool with_jacobian) {
    body::forward_kinematics(model_, shaped_, pose_of(x), kin_);
    const std::vector<Vec3d>& p = kin_.positions;
    double cost = 0;
    if (with_jacobian) {
      body::joint_jacobian(model_, kin_, jac_);
      H_.setZero();
      g_.setZero();
    }
    // Root: w (p_0 - s q_0); d p_0 / d transl = I, d p_0 / d theta = 0.
    {
      const Vec3d r = opt_.root_weight * (p[0] - s * q[0]);
      cost += 0.5 * r.squaredNorm();
      if (with_jacobian) {
        const double w2 = opt_.root_weight * opt_.root_weight;
        H_.block<3, 3>(0, 0) += w2 * Mat3d::Identity();
        g_.segment<3>(0) += opt_.root_weight * r;
      }
    }
    for (const Segment& sg : segments_) {
      Vec3d u;
      if (!target_direction(sg, q, u)) continue;
      const Vec3d r =
          (p[static_cast<std::size_t>(sg.b)] - p[static_cast<std::size_t>(sg.a)]) - sg.length * u;
      cost += 0.5 * r.squaredNorm();
      if (!with_jacobian) continue;
      // d(p_b - p_a)/dx as 3x3 blocks per rotation (transl cancels); only the two joints'
      // ancestors have non-zero blocks. Upper triangle of H; mirrored in solve().
      nz_.clear();
      add_point_jacobian(sg.b, 1.0);
      add_point_jacobian(sg.a, -1.0);
      for (std::size_t i = 0; i < nz_.size(); ++i) {
        const int k = nz_[i];
        const Mat3d& Bk = blk_[static_cast<std::size_t>(k)];
        g_.segment<3>(3 + 3 * k).noalias() += Bk.transpose() * r;
        for (std::size_t j = 0; j < nz_.size(); ++j) {
          const int l = nz_[j];
          if (l < k) continue;
          H_.block<3, 3>(3 + 3 * k, 3 + 3 * l).noalias() +=
              Bk.transpose() * blk_[static_cast<std::size_t>(l)];
        }
      }
    }
    // Contacts: w z of the lowest sole vertex of each planted foot (floor at z = 0).
    for (std::size_t side = 0; side < 2; ++side) {
      if (!contact_[side]) continue;
      body::pose_vertices(model_, shaped_, kin_, (*soles_)[side], verts_);
      Eigen::Index lowest = 0;
      verts_.col(2).minCoeff(&lowest);
      const double r = opt_.contact_weight * verts_(lowest, 2);
      cost += 0.5 * r * r;
      if (!with_jacobian) continue;
      const std::uint32_t v = (*soles_)[side][static_cast<std::size_t>(lowest)];
      body::vertex_jacobian(model_, shaped_, kin_, std::span<const std::uint32_t>(&v, 1), vjac_);
      Eigen::Matrix<double, 1, kParams> row = Eigen::Matrix<double, 1, kParams>::Zero();
      row(0, 2) = 1.0;
      const body::PointJacobian& pj = vjac_.jacobian;
      for (std::uint32_t o = pj.offsets[0]; o < pj.offsets[1]; ++o) {
        const int k = pj.joints[o];
        if (k < kFitJoints) row.block<1, 3>(0, 3 + 3 * k) += pj.blocks[o].row(2);
      }
      row *= opt_.contact_weight;
      H_.noalias() += row.transpose() * row;
      g_.noalias() += row.transpose() * r;
    }
    // Prior on the body joints (not the pelvis).
    for (int k = 1; k < kFitJoints; ++k) {
      const Vec3d th = x.segment<3>(3 + 3 * k);
      cost += 0.5 * opt_.pose_prior * th.squaredNorm();
      if (with_jacobian) {
        for (int a = 0; a < 3; ++a) H_(3 + 3 * k + a, 3 + 3 * k + a) += opt_.pose_prior;
        g_.segment<3>(3 + 3 * k) += opt_.pose_prior * th;
      }
    }
    return cost;
  }

  // LM from x (modified in place); returns the iterations used.
  int solve(ParamVec& x, const std::vector<Vec3d>& q, double s) {
    double cost = evaluate(x, q, s, true);
    double lambda = 1e-4;
    int it = 0;
    for (; it < opt_.max_iterations; ++it) {
      bool accepted = false;
      for (int tries = 0; tries < 12 && !accepted; ++tries) {
        ParamMat A = H_.selfadjointView<Eigen::Upper>();
        ParamVec rhs = g_;
        for (int i = 0; i < kParams; ++i) A(i, i) += lambda * H_(i, i) + 1e-12;
        // Projected Newton: components at a bound whose gradient pushes outward stay fixed.
        if (opt_.joint_limits) {
          const auto& lim = body::smplx_joint_limits();
          for (int k = 1; k < kFitJoints; ++k)
            for (int a = 0; a < 3; ++a) {
              const int i = 3 + 3 * k + a;
              const double lo = lim[static_cast<std::size_t>(k)].lower[a];
              const double hi = lim[static_cast<std::size_t>(k)].upper[a];
              if ((x[i] <= lo + 1e-12 && g_[i] > 0) || (x[i] >= hi - 1e-12 && g_[i] < 0)) {
                A.row(i).setZero();
                A.col(i).setZero();
                A(i, i) = 1.0;
                rhs[i] = 0.0;
              }
            }
        }
        const Eigen::LLT<ParamMat> llt(A);
        const ParamVec step = llt.info() == Eigen::Success ? ParamVec(-llt.solve(rhs))
                                                           : ParamVec(-A.ldlt().solve(rhs));
        ParamVec xn = x + step;
        if (opt_.joint_limits)
          for (int k = 1; k < kFitJoints; ++k)
            xn.segment<3>(3 + 3 * k) = body::clamp_to_limits(k, xn.segment<3>(3 + 3 * k));
        const double cn = evaluate(xn, q, s, false);
        if (cn <= cost) {
          const double moved = (xn - x).norm();
          x = xn;
          const double decrease = cost - cn;
          cost = evaluate(x, q, s, true);
          lambda = std::max(lambda / 3.0, 1e-9);
          accepted = true;
          if (moved < opt_.step_tolerance || decrease < 1e-7 * cost + 1e-16) return it + 1;
        } else {
          lambda *= 4.0;
        }
      }
      if (!accepted) return it + 1;
    }
    return it;
  }

  const body::Kinematics& kinematics() const { return kin_; }
  /// Feet held on z = 0 in the following solves (soles must outlive the fitter).
  void set_contacts(const std::array<body::VertexList, 2>* soles, std::array<bool, 2> on) {
    soles_ = soles;
    contact_ = soles ? on : std::array<bool, 2>{false, false};
  }

 private:
  void add_point_jacobian(int joint, double sign) {
    const body::PointJacobian& pj = jac_.jacobian;
    const auto j = static_cast<std::size_t>(joint);
    for (std::uint32_t o = pj.offsets[j]; o < pj.offsets[j + 1]; ++o) {
      const int k = pj.joints[o];
      if (k >= kFitJoints) continue;
      auto& b = blk_[static_cast<std::size_t>(k)];
      if (std::find(nz_.begin(), nz_.end(), k) == nz_.end()) {
        nz_.push_back(k);
        b.setZero();
      }
      b += sign * pj.blocks[o];
    }
  }

  const body::BodyModel& model_;
  const body::ShapedBody& shaped_;
  std::vector<Segment> segments_;
  RetargetOptions opt_;
  body::Kinematics kin_;
  body::PosedPoints jac_;
  ParamMat H_;
  ParamVec g_;
  std::array<Mat3d, kFitJoints> blk_;
  std::vector<int> nz_;
  const std::array<body::VertexList, 2>* soles_ = nullptr;
  std::array<bool, 2> contact_{false, false};
  body::RowMatX3d verts_;
  body::PosedPoints vjac_;
};

// --- Phases of retarget_joint_track ----------------------------------------------------------

/// Track joint index per model joint (-1: no target).
using Slots = std::array<int, kFitJoints>;

/// What every phase reads.
struct FitContext {
  const body::BodyModel& model;
  const body::ShapedBody& shaped;
  const JointTrack& track;
  const std::array<body::VertexList, 2>& soles;
  const RetargetOptions& options;
};

/// How the clip was turned to level a tilted capture floor (identity: not turned).
struct Levelling {
  Mat3d R = Mat3d::Identity();
  Vec3d t = Vec3d::Zero();
};

/// Lowest sole vertex and sole centroid per frame and side.
struct SoleFrames {
  std::vector<std::array<Vec3d, 2>> lowest, centroid;
};

// 0. The track checked; its joint index per model joint.
Slots map_track_joints(const body::BodyModel& model, const JointTrack& track) {
  MOGRAS_CHECK(model.num_joints() >= kFitJoints,
               "retarget: the body model has " << model.num_joints() << " joints");
  MOGRAS_CHECK(!track.frames.empty(), "retarget: the joint track has no frames");
  MOGRAS_CHECK(track.fps > 0 && std::isfinite(track.fps), "retarget: bad fps " << track.fps);
  Slots slot;
  slot.fill(-1);
  for (std::size_t i = 0; i < track.joints.size(); ++i) {
    const int j = track.joints[i];
    MOGRAS_CHECK(j >= 0 && j < kFitJoints, "retarget: joint " << j << " is not a body joint");
    MOGRAS_CHECK(slot[static_cast<std::size_t>(j)] < 0, "retarget: joint " << j << " twice");
    slot[static_cast<std::size_t>(j)] = static_cast<int>(i);
  }
  MOGRAS_CHECK(slot[0] >= 0, "retarget: the pelvis has no target");
  for (const auto& f : track.frames)
    MOGRAS_CHECK(f.size() == track.joints.size(), "retarget: ragged joint track");
  return slot;
}

// 1. Segments: each mapped joint from its nearest mapped ancestor; the hip pair as one.
std::vector<Segment> make_segments(const Slots& slot, const std::vector<Vec3d>& J) {
  const auto& parents = body::joint_parents();
  std::vector<Segment> segments;
  const bool hip_pair = slot[body::kLeftHip] >= 0 && slot[body::kRightHip] >= 0;
  auto nearest_mapped_ancestor = [&](int j) {
    for (int a = parents[static_cast<std::size_t>(j)]; a >= 0;
         a = parents[static_cast<std::size_t>(a)])
      if (slot[static_cast<std::size_t>(a)] >= 0) return a;
    return -1;
  };
  auto make_segment = [&](int a, int b) {
    Segment sg;
    sg.a = a;
    sg.b = b;
    sg.ia = slot[static_cast<std::size_t>(a)];
    sg.ib = slot[static_cast<std::size_t>(b)];
    sg.length = (J[static_cast<std::size_t>(b)] - J[static_cast<std::size_t>(a)]).norm();
    return sg;
  };
  for (int b = 1; b < kFitJoints; ++b) {
    if (slot[static_cast<std::size_t>(b)] < 0) continue;
    const int a = nearest_mapped_ancestor(b);
    if (hip_pair && a == 0 && (b == body::kLeftHip || b == body::kRightHip)) {
      if (b == body::kLeftHip) segments.push_back(make_segment(body::kRightHip, body::kLeftHip));
      continue;
    }
    segments.push_back(make_segment(a, b));
  }
  return segments;
}

// 2. Feet: the source's rest foot direction is taken to be the model's rest foot direction.
void calibrate_feet(const JointTrack& track, const std::vector<Vec3d>& J,
                    std::vector<Segment>& segments, RetargetResult& res) {
  if (track.rest.empty()) return;
  MOGRAS_CHECK(track.rest.size() == track.joints.size(), "retarget: rest pose size");
  for (Segment& sg : segments) {
    if (!((sg.b == body::kLeftFoot && sg.a == body::kLeftAnkle) ||
          (sg.b == body::kRightFoot && sg.a == body::kRightAnkle)))
      continue;
    const Vec3d dq =
        track.rest[static_cast<std::size_t>(sg.ib)] - track.rest[static_cast<std::size_t>(sg.ia)];
    const Vec3d dm = J[static_cast<std::size_t>(sg.b)] - J[static_cast<std::size_t>(sg.a)];
    const double hq = std::hypot(dq.x(), dq.y()), hm = std::hypot(dm.x(), dm.z());
    if (!(hq > 1e-6) || !(hm > 1e-6)) continue;
    const double pitch = std::atan2(dm.y(), hm) - std::atan2(dq.z(), hq);  // model is Y-up
    if (std::abs(pitch) > kPi / 4) {
      res.warnings.push_back("rest foot directions differ by more than 45 deg: not calibrated");
      continue;
    }
    sg.pitch = pitch;
    res.foot_pitch = degrees(pitch);
  }
}

// 3. Body scale from the legs at frame 0 (options.body_scale > 0 overrides it).
double body_scale(const std::vector<Vec3d>& q0, const std::vector<Segment>& segments,
                  const RetargetOptions& options, RetargetResult& res) {
  const auto& parents = body::joint_parents();
  double lm = 0, lq = 0, am = 0, aq = 0;
  for (const Segment& sg : segments) {
    const double d =
        (q0[static_cast<std::size_t>(sg.ib)] - q0[static_cast<std::size_t>(sg.ia)]).norm();
    am += sg.length;
    aq += d;
    const bool leg = sg.b == body::kLeftKnee || sg.b == body::kRightKnee ||
                     sg.b == body::kLeftAnkle || sg.b == body::kRightAnkle;
    if (leg && (sg.a == parents[static_cast<std::size_t>(sg.b)])) {
      lm += sg.length;
      lq += d;
    }
  }
  double s = lq > 0 ? lm / lq : (aq > 0 ? am / aq : 1.0);
  if (lq <= 0) res.warnings.push_back("no leg segments mapped: body scale from all segments");
  if (options.body_scale > 0) s = options.body_scale;
  return s;
}

// 4. Rigid initial alignment of the rest pose at frame 0 (torso joints if there are 3+).
ParamVec initial_alignment(const Slots& slot, const std::vector<Vec3d>& J,
                           const std::vector<Vec3d>& q0, double s) {
  ParamVec x = ParamVec::Zero();
  std::vector<Vec3d> a, b, at, bt;
  const std::size_t i0 = static_cast<std::size_t>(slot[0]);
  for (int j = 1; j < kFitJoints; ++j) {
    const int i = slot[static_cast<std::size_t>(j)];
    if (i < 0) continue;
    const Vec3d ma = J[static_cast<std::size_t>(j)] - J[0];
    const Vec3d qb = q0[static_cast<std::size_t>(i)] - q0[i0];
    a.push_back(ma);
    b.push_back(qb);
    const bool limb = j == body::kLeftKnee || j == body::kRightKnee || j == body::kLeftAnkle ||
                      j == body::kRightAnkle || j == body::kLeftFoot || j == body::kRightFoot ||
                      j == body::kLeftElbow || j == body::kRightElbow || j == body::kLeftWrist ||
                      j == body::kRightWrist;
    if (!limb) {
      at.push_back(ma);
      bt.push_back(qb);
    }
  }
  const Mat3d R =
      at.size() >= 3 ? kabsch(at, bt) : (a.size() >= 2 ? kabsch(a, b) : Mat3d::Identity());
  x.segment<3>(3) = geometry::axis_angle(R);
  x.segment<3>(0) = s * q0[i0] - J[0];
  return x;
}

// 5. First pass: every frame from the previous frame's solution, translated by the pelvis
// target's motion. Returns the LM iterations over all frames.
double fit_frames(FrameFitter& fitter, const JointTrack& track, const Slots& slot, double s,
                  ParamVec x, std::vector<ParamVec>& xs) {
  const std::size_t nf = track.frames.size();
  double iterations = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& q = track.frames[f];
    if (f > 0) {
      const std::size_t i0 = static_cast<std::size_t>(slot[0]);
      x.segment<3>(0) += s * (q[i0] - track.frames[f - 1][i0]);
    }
    const int its = fitter.solve(x, q, s);
    iterations += its;
    xs[f] = x;
  }
  return iterations;
}

// The targets moved like the clip: s q' = R (s q) + t + shift z.
std::vector<std::vector<Vec3d>> moved_targets(const JointTrack& track, const Levelling& level,
                                              double s, double shift) {
  std::vector<std::vector<Vec3d>> out = track.frames;
  for (auto& fr : out)
    for (Vec3d& q : fr) q = level.R * q + (level.t + Vec3d(0, 0, shift)) / s;
  return out;
}

// 6a. Lowest sole vertex and sole centroid per frame and side of the fitted frames xs;
// planted flags into res.planted.
void measure_soles(const FitContext& c, const std::vector<ParamVec>& xs, SoleFrames& sf,
                   RetargetResult& res) {
  const std::size_t nf = xs.size();
  std::vector<std::uint32_t> sole_idx;
  for (int side = 0; side < 2; ++side)
    sole_idx.insert(sole_idx.end(), c.soles[static_cast<std::size_t>(side)].begin(),
                    c.soles[static_cast<std::size_t>(side)].end());
  const std::size_t n_left = c.soles[0].size();
  sf.lowest.resize(nf);
  sf.centroid.resize(nf);
  body::Kinematics kin;
  body::RowMatX3d verts;
  for (std::size_t f = 0; f < nf; ++f) {
    body::forward_kinematics(c.model, c.shaped, pose_of(xs[f]), kin);
    body::pose_vertices(c.model, c.shaped, kin, sole_idx, verts);
    for (std::size_t side = 0; side < 2; ++side) {
      const std::size_t b = side == 0 ? 0 : n_left, e = side == 0 ? n_left : sole_idx.size();
      Vec3d lo = Vec3d::Constant(std::numeric_limits<double>::infinity());
      Vec3d ctr = Vec3d::Zero();
      for (std::size_t v = b; v < e; ++v) {
        const Vec3d pv = verts.row(static_cast<Eigen::Index>(v)).transpose();
        if (pv.z() < lo.z()) lo = pv;
        ctr += pv;
      }
      sf.lowest[f][side] = lo;
      sf.centroid[f][side] = ctr / static_cast<double>(e - b);
    }
  }
  for (std::size_t f = 0; f < nf; ++f) {
    const std::size_t f0 = f > 0 ? f - 1 : f, f1 = f + 1 < nf ? f + 1 : f;
    const double dt = static_cast<double>(f1 - f0) / c.track.fps;
    for (std::size_t side = 0; side < 2; ++side) {
      Vec3d d = sf.centroid[f1][side] - sf.centroid[f0][side];
      d.z() = 0;
      res.planted[f][side] = dt > 0 ? d.norm() / dt < c.options.planted_speed : true;
    }
  }
}

// 6b. Level a tilted capture floor: fit z = a + b t to the planted lowest sole points, t along
// their main horizontal direction u, and turn the clip about the horizontal axis z x u through
// their centroid by atan(b). True when the clip was turned (xs, level and res.floor_tilt set).
bool level_floor(const FitContext& c, const SoleFrames& sf, const std::vector<Vec3d>& J,
                 std::vector<ParamVec>& xs, Levelling& level, RetargetResult& res) {
  const std::size_t nf = xs.size();
  std::vector<Vec3d> pts;
  for (std::size_t f = 0; f < nf; ++f)
    for (std::size_t side = 0; side < 2; ++side)
      if (res.planted[f][side]) pts.push_back(sf.lowest[f][side]);
  if (pts.size() < 4) return false;
  Vec3d ctr = Vec3d::Zero();
  for (const Vec3d& p : pts) ctr += p;
  ctr /= static_cast<double>(pts.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Vec3d& p : pts) {
    const Vec2d d(p.x() - ctr.x(), p.y() - ctr.y());
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  const Vec2d u2 = es.eigenvectors().col(1);
  const Vec3d u(u2.x(), u2.y(), 0.0);
  double stt = 0, stz = 0, tmin = 0, tmax = 0;
  for (const Vec3d& p : pts) {
    const double t = u.dot(p - ctr);
    stt += t * t;
    stz += t * (p.z() - ctr.z());
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }
  const double slope = stt > 0 ? stz / stt : 0.0;
  const double tilt = std::atan(slope);
  if (tmax - tmin >= c.options.level_min_extent && std::abs(tilt) <= c.options.level_max_tilt) {
    const Vec3d axis = Vec3d::UnitZ().cross(u).normalized();
    const Mat3d R = Eigen::AngleAxisd(tilt, axis).toRotationMatrix();
    const Vec3d t = ctr - R * ctr;
    level.R = R;
    level.t = t;
    for (ParamVec& xf : xs) {
      Vec3d tr = xf.segment<3>(0), go = xf.segment<3>(3);
      body::move_rigidly(J[0], R, t, tr, go);
      xf.segment<3>(0) = tr;
      xf.segment<3>(3) = go;
    }
    res.floor_tilt = degrees(tilt);
    return true;
  }
  if (std::abs(tilt) > c.options.level_max_tilt)
    res.warnings.push_back("planted soles tilted by " + std::to_string(degrees(tilt)) +
                           " deg along the walk (more than level_max_tilt): not levelled");
  return false;
}

// 6c. Lowest planted sole (or all soles) z.
double floor_level(const SoleFrames& sf, const RetargetResult& res) {
  double lo_planted = std::numeric_limits<double>::infinity();
  double lo_all = std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < sf.lowest.size(); ++f)
    for (std::size_t side = 0; side < 2; ++side) {
      lo_all = std::min(lo_all, sf.lowest[f][side].z());
      if (res.planted[f][side]) lo_planted = std::min(lo_planted, sf.lowest[f][side].z());
    }
  return std::isfinite(lo_planted) ? lo_planted : lo_all;
}

// 6d. Second pass with the planted feet held on the floor, to the targets moved like the clip;
// then the shift recomputed over the same planted set. Returns the final shift.
double hold_feet_on_floor(const FitContext& c, FrameFitter& fitter, const Levelling& level,
                          double s, double shift, std::vector<ParamVec>& xs, SoleFrames& sf,
                          RetargetResult& res) {
  const std::size_t nf = xs.size();
  const auto targets = moved_targets(c.track, level, s, shift);
  double its = 0;
  bool walks = false;  // any planted foot: the clip stands or walks on the floor
  for (const auto& pf : res.planted) walks = walks || pf[0] || pf[1];
  for (std::size_t f = 0; f < nf; ++f) {
    // A walk always touches the ground: a frame with no planted foot whose lower foot is
    // near the floor (a retargeting artefact around heel strike) holds that foot on it.
    std::array<bool, 2> on = res.planted[f];
    const std::size_t low = sf.lowest[f][0].z() <= sf.lowest[f][1].z() ? 0 : 1;
    if (walks && !on[0] && !on[1] && sf.lowest[f][low].z() + shift < c.options.ground_max_height)
      on[low] = true;
    fitter.set_contacts(&c.soles, on);
    its += fitter.solve(xs[f], targets[f], s);
  }
  fitter.set_contacts(nullptr, {false, false});
  res.mean_iterations += its / static_cast<double>(nf);
  const auto held = res.planted;  // the planted set stays the one held on the floor
  measure_soles(c, xs, sf, res);
  res.planted = held;
  const double more = -floor_level(sf, res);
  for (ParamVec& xf : xs) xf[2] += more;
  shift += more;
  for (auto& fr : sf.lowest)
    for (Vec3d& p : fr) p.z() += more;
  return shift;
}

// 6. Floor: level, shift, second pass; sole heights and planted flags. Returns how the clip
// was turned.
Levelling put_on_floor(const FitContext& c, FrameFitter& fitter, const std::vector<Vec3d>& J,
                       double s, std::vector<ParamVec>& xs, RetargetResult& res) {
  const std::size_t nf = xs.size();
  Levelling level;
  res.sole_height.assign(nf, {0.0, 0.0});
  res.planted.assign(nf, {false, false});
  const bool floor = c.options.floor && !c.soles[0].empty() && !c.soles[1].empty();
  if (c.options.floor && !floor)
    res.warnings.push_back("no sole vertices: the clip is not put on the floor");
  if (!floor) return level;
  SoleFrames sf;
  measure_soles(c, xs, sf, res);
  if (c.options.level_floor && level_floor(c, sf, J, xs, level, res)) measure_soles(c, xs, sf, res);
  double shift = -floor_level(sf, res);
  for (ParamVec& xf : xs) xf[2] += shift;
  if (c.options.contact_weight > 0) {
    shift = hold_feet_on_floor(c, fitter, level, s, shift, xs, sf, res);
  } else {
    for (auto& fr : sf.lowest)
      for (Vec3d& p : fr) p.z() += shift;
  }
  res.floor_shift = shift;
  bool any_planted = false;
  for (std::size_t f = 0; f < nf; ++f) {
    bool any = false;
    for (std::size_t side = 0; side < 2; ++side) {
      res.sole_height[f][side] = sf.lowest[f][side].z();
      any = any || res.planted[f][side];
    }
    res.planted_frames += any ? 1 : 0;
    any_planted = any_planted || any;
  }
  if (!any_planted)
    res.warnings.push_back(
        "no planted foot in any frame: floor from the lowest sole vertex of all frames");
  return level;
}

// 7. Errors against the targets moved like the clip.
void measure_errors(const FitContext& c, const std::vector<Segment>& segments,
                    const std::vector<ParamVec>& xs, const Levelling& level, double s,
                    RetargetResult& res) {
  double err_sum = 0, dir_sum = 0;
  long err_n = 0, dir_n = 0;
  const auto final_targets = moved_targets(c.track, level, s, res.floor_shift);
  body::Kinematics kin;
  for (std::size_t f = 0; f < xs.size(); ++f) {
    body::forward_kinematics(c.model, c.shaped, pose_of(xs[f]), kin);
    const auto& q = final_targets[f];
    for (std::size_t i = 0; i < c.track.joints.size(); ++i) {
      const double e =
          (kin.positions[static_cast<std::size_t>(c.track.joints[i])] - s * q[i]).norm();
      err_sum += e;
      res.max_error = std::max(res.max_error, e);
      ++err_n;
    }
    for (const Segment& sg : segments) {
      Vec3d d;
      const Vec3d m = kin.positions[static_cast<std::size_t>(sg.b)] -
                      kin.positions[static_cast<std::size_t>(sg.a)];
      if (!target_direction(sg, q, d) || !(m.norm() > 1e-9)) continue;
      const double ang = degrees(std::atan2(d.cross(m).norm(), d.dot(m)));
      dir_sum += ang;
      res.max_direction_error = std::max(res.max_direction_error, ang);
      ++dir_n;
    }
  }
  res.mean_error = err_n ? err_sum / static_cast<double>(err_n) : 0.0;
  res.mean_direction_error = dir_n ? dir_sum / static_cast<double>(dir_n) : 0.0;
}

// 8. The clip frames.
std::vector<ClipFrame> clip_frames(const std::vector<ParamVec>& xs) {
  std::vector<ClipFrame> frames(xs.size());
  for (std::size_t f = 0; f < xs.size(); ++f) {
    ClipFrame& fr = frames[f];
    fr.transl = xs[f].segment<3>(0);
    fr.global_orient = xs[f].segment<3>(3);
    for (int k = 0; k < body::kNumBodyJoints; ++k)
      fr.body[static_cast<std::size_t>(k)] = xs[f].segment<3>(6 + 3 * k);
  }
  return frames;
}

}  // namespace

void validate(const RetargetOptions& o) {
  const OptionCheck check("retarget");
  check.at_least("max_iterations", o.max_iterations, 1);
  check.non_negative("pose_prior", o.pose_prior);
  check.positive("root_weight", o.root_weight);
  check.non_negative("body_scale", o.body_scale, "(0: measured)");
  check.positive("planted_speed", o.planted_speed, "m/s");
}

RetargetResult retarget_joint_track(const body::BodyModel& model, std::span<const double> betas,
                                    const JointTrack& track,
                                    const std::array<body::VertexList, 2>& soles,
                                    const RetargetOptions& options) {
  const Slots slot = map_track_joints(model, track);
  validate(options);
  const body::ShapedBody shaped = body::shape_body(model, betas);
  const auto& J = shaped.joints;
  const FitContext c{model, shaped, track, soles, options};

  RetargetResult res;
  std::vector<Segment> segments = make_segments(slot, J);
  calibrate_feet(track, J, segments, res);
  res.body_scale = body_scale(track.frames[0], segments, options, res);
  const double s = res.body_scale;

  FrameFitter fitter(model, shaped, segments, options);
  const std::size_t nf = track.frames.size();
  std::vector<ParamVec> xs(nf);
  const double iterations =
      fit_frames(fitter, track, slot, s, initial_alignment(slot, J, track.frames[0], s), xs);
  res.mean_iterations = iterations / static_cast<double>(nf);

  const Levelling level = put_on_floor(c, fitter, J, s, xs, res);
  measure_errors(c, segments, xs, level, s, res);
  res.frames = clip_frames(xs);
  return res;
}

}  // namespace mogras::motion
