#include "mogras/dataset/sequence_stage.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "mogras/body/skeleton.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/parallel_for.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/motion/clip.hpp"

// The rules in full (docs/sequences.md has the user-facing description).
//
// A sample is an approach with a grasp. With require_grasp_success, a grasp that fails a hard
// limit drops the sample (grasp_limits) before any infill. Otherwise the grasp candidates are
// tried in order - the chosen one, then (other_candidates) every other candidate that meets
// the hard limits, in the synthesis' ranking - and for each the boundary frames latest first:
// motion::choose_boundary gives the latest qualifying frame; its infill is checked frame by
// frame against the scene - the collision subset's deepest vertex, then all vertices:
// deepest (SDF) <= max_scene_depth and the fraction in occupied voxels < max_inside_fraction
// (the walk's limits) - the grasp frame (the last) first, then the others, which are also
// checked against the object (deepest vertex <= max_object_depth); a failure re-plans from
// the next earlier qualifying frame, at most max_repairs times per candidate (none when the
// grasp frame itself fails: the next candidate is tried). The first infill that passes is used:
// forward_correction 2 when it belongs to another candidate (which becomes the grasp), else 1 when
// its boundary lies before the walk's last double-support frame (the walk was trimmed), else 0.
// When none passes, the sample is dropped with the first candidate's last reason. The motion: walk
// frames 0..b (segment 0), infill frames 1..m-1 (segment 1), then max(1, round(grasp_hold fps))
// frames of the grasp pose (segment 2). Every frame is posed (LBS, the clip's betas); contact
// labels per frame (eval::frame_contacts; exact object distances within the contact band); metrics
// (eval::motion_quality): floor penetration, floating, skating and jumps over the infill window [b,
// end of infill + 1] (the boundary and the grasp's first frame included), walk skating over [0, b];
// the velocity jump at b and at the grasp's first frame, and the walk's own largest jump over
// frames 1 .. b - 1; on the local floor surface h (CollisionFields::floor_surface) over every
// distinct frame [0, grasp frame]: the deepest foot vertex below it, the fraction of foot
// vertex-frames below it and the largest gap of the lower sole above it. The filter then checks,
// in order: floor_penetration (the deepest below the surface > max_floor_penetration),
// foot_floating (floating infill frames > max_floating_frames, or the sole gap > max_sole_gap),
// foot_skating, velocity_jump (the largest jump above max_velocity_jump, or the jump at either end
// above the walk's own). Kept samples store their frames and contacts.
// Floor: the walk rests on the surface already (alignment's per-frame floor correction). The
// infill is planned from the corrected walk to the grasp (settled on the surface); its frames
// 1 .. m-1 are then moved vertically by l_i = max over foot vertices (feet_lower_legs) of h - z,
// plus 1e-6 m (the placement floor): the lowest foot vertex onto the surface, up or down. l (with l
// = 0 at the boundary and the grasp frame, which do not move) is smoothed as the walk's correction,
// motion::smooth_floor_offsets over +-round(floor_smoothing fps) frames with the slack
// max_sole_gap / 2 (never below the raw value: nothing sinks), before the scene checks.

namespace mogras::dataset {

namespace {

SequenceFrame to_frame(const body::FullPose& p, std::int8_t segment) {
  SequenceFrame f;
  f.segment = segment;
  split_pose(p, f.transl, f.global_orient, f.body_pose, f.left_hand_pose, f.right_hand_pose);
  return f;
}

struct Posed {
  std::vector<body::RowMatX3d> vertices;
  std::vector<std::vector<Vec3d>> joints;
};

struct PoseWorkspace {
  body::Kinematics kin;
};

/// Poses every frame (OpenMP over frames; the result does not depend on the thread count).
Posed pose_frames(const body::BodyModel& model, const body::ShapedBody& shaped,
                  const std::vector<body::FullPose>& poses, int threads) {
  Posed out;
  out.vertices.resize(poses.size());
  out.joints.resize(poses.size());
  parallel_for_with<PoseWorkspace>(static_cast<int>(poses.size()), threads,
                                   [&](int i, PoseWorkspace& ws) {
                                     const auto u = static_cast<std::size_t>(i);
                                     body::forward_kinematics(model, shaped, poses[u], ws.kin);
                                     body::pose_vertices(model, shaped, ws.kin, out.vertices[u]);
                                     out.joints[u] = ws.kin.positions;
                                   });
  return out;
}

struct FrameCheck {
  double scene_depth = 0, inside_fraction = 0, object_depth = 0;
  SequenceDrop fail = SequenceDrop::kept;
};

/// Scene (collision subset, then all vertices) and, with check_object, object checks of posed
/// frames.
FrameCheck check_frames(std::span<const body::RowMatX3d> frames, const body::VertexGroups& groups,
                        const scene::CollisionFields& fields, const eval::PlacedObject& object,
                        const QualityLimits& lim, bool check_object) {
  FrameCheck c;
  const std::size_t count = frames.size();
  const auto& grid = *object.sdf;
  const Vec3d lo = grid.origin();
  const Vec3d hi = lo + grid.voxel_size() * Vec3d(grid.dims()[0], grid.dims()[1], grid.dims()[2]);
  for (std::size_t f = 0; f < count; ++f) {
    const body::RowMatX3d& v = frames[f];
    double subset = 0;
    for (std::uint32_t i : groups.collision)
      subset = std::max(subset, -fields.sdf.value(v.row(i).transpose()));
    c.scene_depth = std::max(c.scene_depth, subset);
    if (subset > lim.max_scene_depth) {
      c.fail = SequenceDrop::scene_penetration;
      return c;
    }
    double depth = 0;
    std::size_t inside = 0;
    double obj = 0;
    for (Eigen::Index i = 0; i < v.rows(); ++i) {
      const Vec3d p = v.row(i).transpose();
      depth = std::max(depth, -fields.sdf.value(p));
      inside += fields.occupancy.occupied(p.cast<float>()) ? 1 : 0;
      const Vec3d q = object.rotation.transpose() * (p - object.translation);
      if (check_object && (q.array() >= lo.array()).all() && (q.array() <= hi.array()).all())
        obj = std::max(obj, -object.signed_distance(p));
    }
    c.scene_depth = std::max(c.scene_depth, depth);
    const double frac = static_cast<double>(inside) / static_cast<double>(v.rows());
    c.inside_fraction = std::max(c.inside_fraction, frac);
    c.object_depth = std::max(c.object_depth, obj);
    if (depth > lim.max_scene_depth || frac >= lim.max_inside_fraction) {
      c.fail = SequenceDrop::scene_penetration;
      return c;
    }
    if (obj > lim.max_object_depth) {
      c.fail = SequenceDrop::object_penetration;
      return c;
    }
  }
  return c;
}

/// Settles the infill frames (all but the last, the grasp) on the floor surface (the rule at
/// the top); the posed vertices and joints move with them.
void lift_infill(std::vector<body::FullPose>& frames, Posed& posed,
                 const body::VertexGroups& groups, const geometry::HeightMap& floor, double fps,
                 double smoothing, double slack) {
  const int m = static_cast<int>(frames.size());
  if (m < 2 || floor.empty()) return;
  std::vector<double> raw(static_cast<std::size_t>(m + 1), 0.0);  // [boundary, 1 .. m-1, grasp]
  for (int i = 0; i + 1 < m; ++i) {
    const body::RowMatX3d& v = posed.vertices[static_cast<std::size_t>(i)];
    double lift = -std::numeric_limits<double>::infinity();
    for (int s = 0; s < 2; ++s)
      for (std::uint32_t k : groups.feet_lower_legs[s])
        lift = std::max(lift, floor.height(v(k, 0), v(k, 1)) - v(k, 2));
    raw[static_cast<std::size_t>(i + 1)] = lift + 1e-6;  // 1e-6 m above, as the grasp's snap
  }
  std::vector<double> l =
      motion::smooth_floor_offsets(raw, static_cast<int>(std::lround(smoothing * fps)), slack);
  for (int i = 0; i + 1 < m; ++i) {
    const double d = l[static_cast<std::size_t>(i + 1)];
    if (d == 0.0) continue;
    const auto u = static_cast<std::size_t>(i);
    frames[u].transl.z() += d;
    posed.vertices[u].col(2).array() += d;
    for (Vec3d& p : posed.joints[u]) p.z() += d;
  }
}

}  // namespace

void validate(const QualityLimits& l) {
  const OptionCheck check("quality");
  check.in_closed("max_scene_depth", l.max_scene_depth, 0.0, 1.0, "m");
  check.in_left_open("max_inside_fraction", l.max_inside_fraction, 0.0, 1.0);
  check.in_closed("max_object_depth", l.max_object_depth, 0.0, 0.5, "m");
  check.in_closed("max_floor_penetration", l.max_floor_penetration, 0.0, 1.0, "m");
  check.in_closed("max_sole_gap", l.max_sole_gap, 0.0, 1.0, "m");
  check.in_closed("max_floating_frames", static_cast<double>(l.max_floating_frames), 0.0, 1.0e6);
  check.in_closed("max_skating", l.max_skating, 0.0, 10.0, "m/s");
  check.in_closed("max_velocity_jump", l.max_velocity_jump, 0.0, 100.0, "m/s");
}

void validate(const SequenceOptions& o) {
  motion::validate(o.infill);
  eval::validate(o.contacts);
  validate(o.limits);
  const OptionCheck check("sequences");
  check.in_closed("grasp_hold", o.grasp_hold, 0.0, 10.0, "s");
  check.in_closed("floor_smoothing", o.floor_smoothing, 0.0, 1.0, "s");
  check.in_closed("max_repairs", static_cast<double>(o.max_repairs), 0.0, 100.0);
  eval::validate(o.quality);
}

void build_sequence(const motion::Alignment& a, const ApproachRow& row, grasp::GraspResult& g,
                    const scene::CollisionFields& fields, const RunResources& res,
                    const SequenceOptions& opt, std::int32_t approach, std::int32_t grasp_row,
                    SceneResult& r, SequenceTimes& times) {
  Stopwatch watch;
  SequenceRow sr;
  sr.approach = approach;
  sr.grasp = grasp_row;
  sr.fps = a.moved.fps;
  ++r.alignment.sequences;
  auto finish = [&](SequenceDrop drop) {
    sr.drop = static_cast<std::int8_t>(drop);
    ++r.alignment.sequence_drops[static_cast<std::size_t>(drop)];
    if (drop == SequenceDrop::kept) ++r.alignment.sequences_kept;
    r.sequences.push_back(sr);
  };
  if (opt.require_grasp_success && !g.success) {
    sr.candidate = g.chosen;
    finish(SequenceDrop::grasp_limits);
    times.infill += watch.seconds();
    return;
  }
  const body::BodyModel& model = *res.body;
  const body::ShapedBody shaped = body::shape_body(model, a.moved.betas);
  const motion::Clip& walk = a.moved;
  const motion::WalkKinematics kin = motion::walk_kinematics(model, shaped, walk, opt.infill);
  const int last_support = motion::last_double_support(kin, walk.fps, opt.infill);

  const object::Object& obj = res.objects[static_cast<std::size_t>(row.object)];
  eval::PlacedObject placed;
  placed.sdf = &obj.sdf;
  placed.exact = res.exact[static_cast<std::size_t>(row.object)].get();
  placed.rotation = Eigen::AngleAxisd(row.object_yaw, Vec3d::UnitZ()).toRotationMatrix();
  placed.translation =
      Vec3d(row.object_position[0], row.object_position[1], row.object_position[2]);
  placed.exact_band = std::max(placed.exact_band, opt.contacts.object_band + 0.005);

  // Candidates to try: the chosen grasp, then the other accepted ones best first.
  std::vector<int> order{g.chosen};
  if (opt.other_candidates)
    for (int c : grasp::candidate_ranking(g))
      if (c != g.chosen && g.candidates[static_cast<std::size_t>(c)].accepted) order.push_back(c);

  SequenceDrop first_fail = SequenceDrop::kept;
  FrameCheck first_check;
  motion::InfillPlan plan;
  motion::BoundaryChoice boundary;
  Posed infill_posed;
  int used = -1;
  for (std::size_t k = 0; k < order.size() && used < 0; ++k) {
    const body::FullPose& pose = g.candidates[static_cast<std::size_t>(order[k])].pose;
    int latest = -1, repairs = 0;
    while (true) {
      boundary = motion::choose_boundary(model, shaped, walk, kin, pose, opt.infill, latest);
      SequenceDrop fail = SequenceDrop::kept;
      FrameCheck check;
      bool grasp_fails = false;  // the grasp pose itself: no re-planned infill can help
      if (boundary.frame < 0) {
        fail = SequenceDrop::backward;
      } else {
        plan = motion::infill(model, shaped, walk, kin, boundary.frame, pose, opt.infill);
        if (!plan.feasible) {
          fail = SequenceDrop::infill_infeasible;
        } else {
          infill_posed = pose_frames(model, shaped, plan.frames, opt.threads);
          lift_infill(plan.frames, infill_posed, res.groups, fields.placement_floor(), walk.fps,
                      opt.floor_smoothing, 0.5 * opt.limits.max_sole_gap);
          const std::span<const body::RowMatX3d> posed(infill_posed.vertices);
          // The grasp frame first (scene only: it touches the object), then the infill.
          check = check_frames(posed.last(1), res.groups, fields, placed, opt.limits, false);
          grasp_fails = check.fail != SequenceDrop::kept;
          if (!grasp_fails) {
            const FrameCheck grasp_check = check;
            check = check_frames(posed.first(posed.size() - 1), res.groups, fields, placed,
                                 opt.limits, true);
            check.scene_depth = std::max(check.scene_depth, grasp_check.scene_depth);
            check.inside_fraction = std::max(check.inside_fraction, grasp_check.inside_fraction);
          }
          fail = check.fail;
        }
      }
      if (fail == SequenceDrop::kept) {
        used = order[k];
        sr.repairs = static_cast<std::int8_t>(repairs);
        sr.scene_depth = check.scene_depth;
        sr.inside_fraction = check.inside_fraction;
        sr.object_depth = check.object_depth;
        break;
      }
      if (k == 0) {  // the first candidate's last reason explains a drop
        first_fail = fail;
        first_check = check;
        sr.forward = boundary.forward;
        sr.lateral = boundary.lateral;
        sr.turn = boundary.turn;
      }
      const bool penetrating =
          fail == SequenceDrop::scene_penetration || fail == SequenceDrop::object_penetration;
      if (!penetrating || grasp_fails || repairs >= opt.max_repairs) break;
      ++repairs;
      latest = boundary.frame - 1;
    }
  }
  if (used < 0) {
    sr.candidate = g.chosen;
    sr.scene_depth = first_check.scene_depth;
    sr.inside_fraction = first_check.inside_fraction;
    sr.object_depth = first_check.object_depth;
    finish(first_fail);
    times.infill += watch.seconds();
    return;
  }
  if (used != g.chosen) {
    grasp::choose_candidate(g, used);
    sr.forward_correction = 2;
  } else if (boundary.frame < last_support) {
    sr.forward_correction = 1;
  }
  sr.candidate = used;
  sr.forward = boundary.forward;
  sr.lateral = boundary.lateral;
  sr.turn = boundary.turn;
  sr.steps = plan.steps;
  sr.infill_duration = plan.duration;
  sr.infill_distance = plan.distance;
  sr.ik_error = plan.max_ik_error;
  const int b = boundary.frame;
  const int m = static_cast<int>(plan.frames.size());
  const int hold = std::max(1, static_cast<int>(std::lround(opt.grasp_hold * walk.fps)));
  sr.walk_frames = b + 1;
  sr.infill_frames = m - 1;
  sr.grasp_frames = hold;
  sr.trimmed_frames = walk.num_frames() - 1 - b;
  times.infill += watch.seconds();

  // The whole motion, posed.
  Stopwatch cw;
  std::vector<body::FullPose> walk_poses;
  for (int f = 0; f <= b; ++f)
    walk_poses.push_back(motion::frame_full_pose(walk.frames[static_cast<std::size_t>(f)]));
  Posed all = pose_frames(model, shaped, walk_poses, opt.threads);
  for (int i = 0; i < m; ++i) {
    all.vertices.push_back(std::move(infill_posed.vertices[static_cast<std::size_t>(i)]));
    all.joints.push_back(std::move(infill_posed.joints[static_cast<std::size_t>(i)]));
  }
  for (int h = 1; h < hold; ++h) {
    all.vertices.push_back(all.vertices.back());
    all.joints.push_back(all.joints.back());
  }
  const int n = static_cast<int>(all.vertices.size());
  const int grasp_first = b + m;  // the first grasp frame
  eval::MotionQualityOptions q = opt.quality;
  q.fps = walk.fps;
  const eval::MotionQuality infill_q = eval::motion_quality(all.vertices, all.joints, res.groups, q,
                                                            b, std::min(n - 1, grasp_first));
  const eval::MotionQuality walk_q =
      eval::motion_quality(all.vertices, all.joints, res.groups, q, 0, b);
  const eval::MotionQuality all_q =
      eval::motion_quality(all.vertices, all.joints, res.groups, q, 0, std::min(n - 1, grasp_first),
                           &fields.floor_surface);
  sr.surface_depth = all_q.surface_depth;
  sr.surface_fraction = all_q.surface_fraction;
  sr.sole_gap = all_q.sole_gap;
  sr.floor_penetration = infill_q.floor_penetration;
  sr.floating = infill_q.max_floating;
  sr.floating_frames = infill_q.floating_frames;
  sr.walk_skating = walk_q.max_skating;
  sr.infill_skating = infill_q.max_skating;
  sr.infill_mean_skating = infill_q.mean_skating;
  sr.boundary_velocity_jump = eval::velocity_jump(all.joints, b, walk.fps);
  sr.walk_velocity_jump = 0;  // the walk's own, frames 1 .. b - 1 (joints only)
  for (int f = 1; f < b; ++f)
    sr.walk_velocity_jump =
        std::max(sr.walk_velocity_jump, eval::velocity_jump(all.joints, f, walk.fps));
  sr.grasp_velocity_jump = eval::velocity_jump(all.joints, grasp_first, walk.fps);
  sr.max_velocity_jump =
      std::max({infill_q.max_velocity_jump, sr.boundary_velocity_jump, sr.grasp_velocity_jump});
  sr.max_acceleration_jump = infill_q.max_acceleration_jump;

  SequenceDrop drop = SequenceDrop::kept;
  const QualityLimits& lim = opt.limits;
  if (sr.surface_depth > lim.max_floor_penetration)
    drop = SequenceDrop::floor_penetration;
  else if (sr.floating_frames > lim.max_floating_frames || sr.sole_gap > lim.max_sole_gap)
    drop = SequenceDrop::foot_floating;
  else if (sr.infill_skating > lim.max_skating)
    drop = SequenceDrop::foot_skating;
  else if (sr.max_velocity_jump > lim.max_velocity_jump ||
           sr.boundary_velocity_jump > sr.walk_velocity_jump ||
           sr.grasp_velocity_jump > sr.walk_velocity_jump)
    drop = SequenceDrop::velocity_jump;
  if (drop != SequenceDrop::kept) {
    finish(drop);
    times.contacts += cw.seconds();
    return;
  }

  sr.first_frame = static_cast<std::int32_t>(r.sequence_frames.size());
  sr.num_frames = n;
  // Contacts per frame (OpenMP over frames, stored in frame order).
  std::vector<eval::FrameContacts> contacts(static_cast<std::size_t>(n));
  parallel_for(n, opt.threads, [&](int i) {
    const auto u = static_cast<std::size_t>(i);
    if (i > grasp_first) {
      return;  // hold frames repeat the grasp frame
    }
    contacts[u] = eval::frame_contacts(all.vertices[u], res.groups, &placed, opt.contacts,
                                       &fields.floor_surface);
  });
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const body::FullPose& pose =
        i <= b ? walk_poses[u] : plan.frames[static_cast<std::size_t>(std::min(i - b - 1, m - 1))];
    SequenceFrame fr = to_frame(pose, i <= b ? 0 : i < grasp_first ? 1 : 2);
    const eval::FrameContacts& c = contacts[static_cast<std::size_t>(std::min(i, grasp_first))];
    fr.first_contact = static_cast<std::int32_t>(r.sequence_contacts.size());
    fr.num_object_contacts = static_cast<std::int32_t>(c.object.size());
    fr.num_floor_contacts = static_cast<std::int32_t>(c.floor.size());
    r.sequence_contacts.insert(r.sequence_contacts.end(), c.object.begin(), c.object.end());
    r.sequence_contacts.insert(r.sequence_contacts.end(), c.floor.begin(), c.floor.end());
    r.sequence_frames.push_back(fr);
  }
  finish(SequenceDrop::kept);
  times.contacts += cw.seconds();
}

}  // namespace mogras::dataset
