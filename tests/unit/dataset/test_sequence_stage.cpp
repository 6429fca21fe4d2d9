// The sequence stage on a constructed approach: a floor and a table, the built-in body, a
// procedural walk aligned to the table by the real alignment search, a can placed on the table
// and a grasp synthesised from the walk's end, chained as the approach stage chains them
// (placement -> grasp -> build_sequence -> append_grasp_row). A kept sample is checked against
// the rules of docs/sequences.md with everything recomputed independently from the stored
// parameters (posed with body::pose_vertices / pose_joints): the segments and their counts, the
// walk and grasp frames verbatim, forward-only pelvis progress, the contact CSR and labels
// (eval::frame_contacts_reference), the metrics (eval::motion_quality) and the velocity jumps
// at both ends. Then the filter (an impossible limit, a platform the grasp stands in, a failed
// grasp), and determinism (repeated runs, 1 vs 2 threads).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <span>

#include "box_scene.hpp"
#include "builtin_body.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/dataset/alignment_stage.hpp"
#include "mogras/dataset/grasp_stage.hpp"
#include "mogras/dataset/placement_stage.hpp"
#include "mogras/dataset/sequence_stage.hpp"
#include "mogras/eval/frame_contacts.hpp"
#include "mogras/eval/motion_quality.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/gait.hpp"
#include "mogras/motion/infill.hpp"
#include "mogras/object/placement.hpp"
#include "mogras/object/procedural_objects.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/receptacles.hpp"
#include "table_approach.hpp"

namespace mogras::dataset {
namespace {

using test::add_box;

constexpr std::int32_t kApproach = 4, kGraspRow = 2;  // stored as given, not assumed

/// A floor slab (20 cm thick: its bottom face lies below the free-space map's floor band) and a
/// solid table 0.8 m x 1 m, 75 cm high; with `platform`, a 6 cm high box (not floor: the
/// collision fields leave the floor out) covering the floor in front of the table.
scene::Scene table_scene(bool platform = false) {
  scene::Scene s;
  s.id = "sequence_table";
  add_box(s, Vec3d(-1.5, -2, -0.2), Vec3d(4.5, 2, 0), scene::nyu40::floor);
  add_box(s, Vec3d(2.8, -0.5, 0), Vec3d(3.6, 0.5, 0.75), scene::nyu40::table);
  if (platform) add_box(s, Vec3d(-1.5, -2, 0), Vec3d(2.8, 2, 0.06), scene::nyu40::otherprop);
  return s;
}

scene::CollisionFields fields_of(const scene::Scene& s) {
  scene::CollisionOptions co;
  co.voxel_size = 0.03;
  return scene::build_collision_fields(s, co);
}

using Fixture = test::TableApproach;  // g as synthesised (build_sequence gets copies)

/// Built once (about 3.5 s, the body model most of it).
const Fixture& fixture() {
  static const Fixture* f = [] {
    auto* x = new Fixture;
    x->scene = table_scene();
    test::build_table_approach(*x);
    return x;
  }();
  return *f;
}

/// A scene result with rows, frames and contacts of an earlier sample already in it.
SceneResult prefilled() {
  SceneResult r;
  r.sequences.resize(1);
  r.sequence_frames.resize(3);
  r.sequence_contacts = {5, 6, 7, 8, 9};
  r.alignment.sequences = 1;
  r.alignment.sequences_kept = 1;
  r.alignment.sequence_drops[0] = 1;
  r.alignment.sequence_drops[static_cast<std::size_t>(SequenceDrop::backward)] = 3;
  return r;
}

struct Run {
  SceneResult r = prefilled();
  grasp::GraspResult g;
};

Run run(const SequenceOptions& opt, const grasp::GraspResult& g,
        const scene::CollisionFields* fields = nullptr) {
  const Fixture& f = fixture();
  Run out;
  out.g = g;
  SequenceTimes t;
  build_sequence(f.a, f.row, out.g, fields ? *fields : f.fields, f.res, opt, kApproach, kGraspRow,
                 out.r, t);
  return out;
}

// ---- bitwise comparisons ------------------------------------------------------------------

bool same(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
template <std::size_t N>
bool same(const std::array<double, N>& a, const std::array<double, N>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * N) == 0;
}

/// Every field but drop, first_frame and num_frames (those the filter changes).
void expect_same_metrics(const SequenceRow& a, const SequenceRow& b) {
  EXPECT_EQ(a.approach, b.approach);
  EXPECT_EQ(a.grasp, b.grasp);
  EXPECT_EQ(a.forward_correction, b.forward_correction);
  EXPECT_EQ(a.repairs, b.repairs);
  EXPECT_EQ(a.candidate, b.candidate);
  EXPECT_EQ(a.walk_frames, b.walk_frames);
  EXPECT_EQ(a.infill_frames, b.infill_frames);
  EXPECT_EQ(a.grasp_frames, b.grasp_frames);
  EXPECT_EQ(a.trimmed_frames, b.trimmed_frames);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.floating_frames, b.floating_frames);
  const double SequenceRow::*fields[] = {&SequenceRow::fps,
                                         &SequenceRow::infill_duration,
                                         &SequenceRow::infill_distance,
                                         &SequenceRow::forward,
                                         &SequenceRow::lateral,
                                         &SequenceRow::turn,
                                         &SequenceRow::scene_depth,
                                         &SequenceRow::inside_fraction,
                                         &SequenceRow::object_depth,
                                         &SequenceRow::floor_penetration,
                                         &SequenceRow::floating,
                                         &SequenceRow::walk_skating,
                                         &SequenceRow::infill_skating,
                                         &SequenceRow::infill_mean_skating,
                                         &SequenceRow::boundary_velocity_jump,
                                         &SequenceRow::grasp_velocity_jump,
                                         &SequenceRow::walk_velocity_jump,
                                         &SequenceRow::max_velocity_jump,
                                         &SequenceRow::max_acceleration_jump,
                                         &SequenceRow::ik_error};
  for (std::size_t k = 0; k < std::size(fields); ++k)
    EXPECT_TRUE(same(a.*fields[k], b.*fields[k]))
        << "field " << k << ": " << a.*fields[k] << " vs " << b.*fields[k];
}

void expect_same_rows(const SequenceRow& a, const SequenceRow& b) {
  expect_same_metrics(a, b);
  EXPECT_EQ(a.drop, b.drop);
  EXPECT_EQ(a.first_frame, b.first_frame);
  EXPECT_EQ(a.num_frames, b.num_frames);
}

void expect_same_results(const SceneResult& a, const SceneResult& b) {
  ASSERT_EQ(a.sequences.size(), b.sequences.size());
  for (std::size_t i = 0; i < a.sequences.size(); ++i)
    expect_same_rows(a.sequences[i], b.sequences[i]);
  ASSERT_EQ(a.sequence_frames.size(), b.sequence_frames.size());
  for (std::size_t i = 0; i < a.sequence_frames.size(); ++i) {
    const SequenceFrame &x = a.sequence_frames[i], &y = b.sequence_frames[i];
    EXPECT_EQ(x.segment, y.segment) << "frame " << i;
    EXPECT_TRUE(same(x.transl, y.transl) && same(x.global_orient, y.global_orient) &&
                same(x.body_pose, y.body_pose) && same(x.left_hand_pose, y.left_hand_pose) &&
                same(x.right_hand_pose, y.right_hand_pose))
        << "frame " << i;
    EXPECT_EQ(x.first_contact, y.first_contact) << "frame " << i;
    EXPECT_EQ(x.num_object_contacts, y.num_object_contacts) << "frame " << i;
    EXPECT_EQ(x.num_floor_contacts, y.num_floor_contacts) << "frame " << i;
  }
  EXPECT_EQ(a.sequence_contacts, b.sequence_contacts);
  EXPECT_EQ(a.alignment.sequences, b.alignment.sequences);
  EXPECT_EQ(a.alignment.sequences_kept, b.alignment.sequences_kept);
  EXPECT_EQ(a.alignment.sequence_drops, b.alignment.sequence_drops);
}

// ---- independent posing -------------------------------------------------------------------

body::BodyPose pose_of(const SequenceFrame& fr, const std::vector<double>& betas) {
  body::BodyPose p;
  p.transl = Vec3d(fr.transl[0], fr.transl[1], fr.transl[2]);
  p.global_orient = Vec3d(fr.global_orient[0], fr.global_orient[1], fr.global_orient[2]);
  for (std::size_t j = 0; j < p.body.size(); ++j)
    p.body[j] = Vec3d(fr.body_pose[3 * j], fr.body_pose[3 * j + 1], fr.body_pose[3 * j + 2]);
  for (std::size_t j = 0; j < p.left_hand.size(); ++j) {
    p.left_hand[j] =
        Vec3d(fr.left_hand_pose[3 * j], fr.left_hand_pose[3 * j + 1], fr.left_hand_pose[3 * j + 2]);
    p.right_hand[j] = Vec3d(fr.right_hand_pose[3 * j], fr.right_hand_pose[3 * j + 1],
                            fr.right_hand_pose[3 * j + 2]);
  }
  p.betas = betas;
  return p;
}

/// The stored frame's parameters equal the pose's exactly.
void expect_frame_is(const SequenceFrame& fr, const std::array<double, 3>& transl,
                     const std::array<double, 3>& orient, const std::array<double, 63>& body,
                     const std::array<double, 45>& left, const std::array<double, 45>& right) {
  EXPECT_TRUE(same(fr.transl, transl));
  EXPECT_TRUE(same(fr.global_orient, orient));
  EXPECT_TRUE(same(fr.body_pose, body));
  EXPECT_TRUE(same(fr.left_hand_pose, left));
  EXPECT_TRUE(same(fr.right_hand_pose, right));
}

std::vector<std::uint32_t> stored(const SceneResult& r, const SequenceFrame& fr, bool object) {
  const auto b =
      r.sequence_contacts.begin() + fr.first_contact + (object ? 0 : fr.num_object_contacts);
  return {b, b + (object ? fr.num_object_contacts : fr.num_floor_contacts)};
}

eval::PlacedObject placed_object(const Fixture& f, const SequenceOptions& opt) {
  eval::PlacedObject p;
  p.sdf = &f.res.objects[0].sdf;
  p.exact = f.res.exact[0].get();
  p.rotation = Eigen::AngleAxisd(f.row.object_yaw, Vec3d::UnitZ()).toRotationMatrix();
  p.translation =
      Vec3d(f.row.object_position[0], f.row.object_position[1], f.row.object_position[2]);
  p.exact_band = opt.contacts.object_band + 0.005;  // exact labels (docs/sequence-metrics.md)
  return p;
}

// ---- the checks ---------------------------------------------------------------------------

struct Kept {
  Run run;
  SequenceOptions opt;
};
const Kept& kept() {
  static const Kept k = [] {
    Kept x;
    x.run = run(x.opt, fixture().g);
    return x;
  }();
  return k;
}

void kept_sample_rows_and_segments() {
  const Fixture& f = fixture();
  const Kept& k = kept();
  const SceneResult& r = k.run.r;
  ASSERT_EQ(r.sequences.size(), 2u);  // exactly one row appended
  const SequenceRow& sr = r.sequences[1];
  ASSERT_EQ(sr.drop, static_cast<std::int8_t>(SequenceDrop::kept));
  EXPECT_EQ(sr.approach, kApproach);
  EXPECT_EQ(sr.grasp, kGraspRow);
  EXPECT_EQ(sr.fps, f.a.moved.fps);
  // The candidate used is the result's chosen one (another becomes chosen with correction 2).
  EXPECT_EQ(sr.candidate, k.run.g.chosen);
  if (sr.forward_correction != 2) {
    EXPECT_EQ(k.run.g.chosen, f.g.chosen);
  }
  // Counts: one more sequence, kept (sequence_drops[0] counts the kept ones).
  EXPECT_EQ(r.alignment.sequences, 2);
  EXPECT_EQ(r.alignment.sequences_kept, 2);
  EXPECT_EQ(r.alignment.sequence_drops[0], 2);
  EXPECT_EQ(r.alignment.sequence_drops[static_cast<std::size_t>(SequenceDrop::backward)], 3);
  for (int d = 2; d < kNumSequenceDrops; ++d)
    if (d != static_cast<int>(SequenceDrop::backward)) {
      EXPECT_EQ(r.alignment.sequence_drops[static_cast<std::size_t>(d)], 0) << d;
    }

  // Frames appended after the earlier ones: walk, infill, grasp, in that order.
  const int b = sr.walk_frames - 1;
  const int n = sr.walk_frames + sr.infill_frames + sr.grasp_frames;
  EXPECT_EQ(sr.first_frame, 3);
  EXPECT_EQ(sr.num_frames, n);
  ASSERT_EQ(static_cast<int>(r.sequence_frames.size()), 3 + n);
  EXPECT_GE(b, 1);
  EXPECT_GE(sr.infill_frames, 1);
  EXPECT_EQ(sr.grasp_frames,
            std::max(1, static_cast<int>(std::lround(k.opt.grasp_hold * f.a.moved.fps))));
  EXPECT_EQ(sr.trimmed_frames, f.a.moved.num_frames() - 1 - b);
  for (int i = 0; i < n; ++i) {
    const int expect = i <= b ? 0 : i < b + 1 + sr.infill_frames ? 1 : 2;
    EXPECT_EQ(r.sequence_frames[static_cast<std::size_t>(3 + i)].segment, expect) << "frame " << i;
  }
  // The correction: 1 exactly when the boundary lies before the walk's last double support.
  if (sr.forward_correction != 2) {
    const body::ShapedBody shaped = body::shape_body(*f.res.body, f.a.moved.betas);
    const auto wk = motion::walk_kinematics(*f.res.body, shaped, f.a.moved, k.opt.infill);
    const int last = motion::last_double_support(wk, f.a.moved.fps, k.opt.infill);
    EXPECT_EQ(sr.forward_correction, b < last ? 1 : 0);
  }

  // Walk frames: the approach's (moved) clip frames 0..b verbatim, hands at rest.
  const std::array<double, 45> zero{};
  for (int i = 0; i <= b; ++i) {
    SCOPED_TRACE(testing::Message() << "walk frame " << i);
    const motion::ClipFrame& cf = f.a.moved.frames[static_cast<std::size_t>(i)];
    std::array<double, 63> body{};
    for (std::size_t j = 0; j < cf.body.size(); ++j)
      for (int c = 0; c < 3; ++c) body[3 * j + static_cast<std::size_t>(c)] = cf.body[j][c];
    expect_frame_is(r.sequence_frames[static_cast<std::size_t>(3 + i)],
                    {cf.transl.x(), cf.transl.y(), cf.transl.z()},
                    {cf.global_orient.x(), cf.global_orient.y(), cf.global_orient.z()}, body, zero,
                    zero);
  }
  // Grasp frames: the /grasps row's pose (the chosen candidate's) verbatim. The infill's own
  // last frame is the grasp pose; it is stored as the first grasp frame (segment 2), segment 1
  // holds the infill frames before it.
  SceneResult gr;
  append_grasp_row(k.run.g, f.fields, f.res, f.a.moved.betas, kApproach, gr);
  ASSERT_EQ(gr.grasps.size(), 1u);
  const GraspRow& row = gr.grasps[0];
  const body::FullPose& cand = k.run.g.candidates[static_cast<std::size_t>(k.run.g.chosen)].pose;
  ASSERT_EQ(cand.rotations.size(), k.run.g.pose.rotations.size());
  EXPECT_EQ(cand.transl, k.run.g.pose.transl);
  for (std::size_t j = 0; j < cand.rotations.size(); ++j)
    EXPECT_EQ(cand.rotations[j], k.run.g.pose.rotations[j]) << j;
  for (int i = b + 1 + sr.infill_frames; i < n; ++i) {
    SCOPED_TRACE(testing::Message() << "grasp frame " << i);
    expect_frame_is(r.sequence_frames[static_cast<std::size_t>(3 + i)], row.transl,
                    row.global_orient, row.body_pose, row.left_hand_pose, row.right_hand_pose);
  }
  // The last infill frame before the grasp is still on its way (not the grasp pose).
  EXPECT_FALSE(same(r.sequence_frames[static_cast<std::size_t>(3 + b + sr.infill_frames)].transl,
                    row.transl));
}

void kept_sample_motion_contacts_and_metrics() {
  const Fixture& f = fixture();
  const Kept& k = kept();
  const SceneResult& r = k.run.r;
  ASSERT_EQ(r.sequences.size(), 2u);
  const SequenceRow& sr = r.sequences[1];
  ASSERT_EQ(sr.drop, static_cast<std::int8_t>(SequenceDrop::kept));
  const body::BodyModel& model = *f.res.body;
  const int b = sr.walk_frames - 1;
  const int n = sr.num_frames;
  const int grasp_first = b + 1 + sr.infill_frames;
  const double fps = sr.fps;

  // Every frame posed independently from its stored parameters.
  std::vector<body::RowMatX3d> vertices;
  std::vector<std::vector<Vec3d>> joints;
  for (int i = 0; i < n; ++i) {
    const body::BodyPose p =
        pose_of(r.sequence_frames[static_cast<std::size_t>(sr.first_frame + i)], f.a.moved.betas);
    vertices.push_back(body::pose_vertices(model, p));
    joints.push_back(body::pose_joints(model, p));
  }

  // Forward only: the pelvis' progress along the boundary heading (the global orientation's
  // +Z, horizontal) never decreases over the infill, and the grasp pelvis lies `forward` ahead.
  const auto& bf = r.sequence_frames[static_cast<std::size_t>(sr.first_frame + b)];
  const Vec3d z =
      Eigen::AngleAxisd(
          Vec3d(bf.global_orient[0], bf.global_orient[1], bf.global_orient[2]).norm(),
          Vec3d(bf.global_orient[0], bf.global_orient[1], bf.global_orient[2]).normalized()) *
      Vec3d::UnitZ();
  const Vec2d d = z.head<2>().normalized();
  for (int i = b + 1; i <= grasp_first; ++i) {
    const Vec2d step =
        (joints[static_cast<std::size_t>(i)][0] - joints[static_cast<std::size_t>(i - 1)][0])
            .head<2>();
    EXPECT_GE(step.dot(d), -1e-9) << "frame " << i;
  }
  const Vec2d chord =
      (joints[static_cast<std::size_t>(grasp_first)][0] - joints[static_cast<std::size_t>(b)][0])
          .head<2>();
  EXPECT_NEAR(sr.forward, chord.dot(d), 1e-9);
  EXPECT_NEAR(sr.lateral, d.x() * chord.y() - d.y() * chord.x(), 1e-9);
  EXPECT_GE(sr.forward, 0.0);

  // Contact CSR: consecutive ranges from the earlier contacts on, each list ascending, floor
  // contacts among the feet and lower legs; every frame's labels those of
  // frame_contacts_reference on the independently posed frame (checked at every frame; the
  // hold frames repeat the grasp frame's).
  const eval::PlacedObject placed = placed_object(f, k.opt);
  std::vector<std::uint32_t> legs;
  for (int s = 0; s < 2; ++s)
    legs.insert(legs.end(), f.res.groups.feet_lower_legs[static_cast<std::size_t>(s)].begin(),
                f.res.groups.feet_lower_legs[static_cast<std::size_t>(s)].end());
  std::sort(legs.begin(), legs.end());
  std::int32_t next = 5;
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE(testing::Message() << "frame " << i);
    const SequenceFrame& fr = r.sequence_frames[static_cast<std::size_t>(sr.first_frame + i)];
    EXPECT_EQ(fr.first_contact, next);
    ASSERT_GE(fr.num_object_contacts, 0);
    ASSERT_GE(fr.num_floor_contacts, 0);
    next += fr.num_object_contacts + fr.num_floor_contacts;
    ASSERT_LE(static_cast<std::size_t>(next), r.sequence_contacts.size());
    const auto obj = stored(r, fr, true), floor = stored(r, fr, false);
    EXPECT_TRUE(std::is_sorted(obj.begin(), obj.end()) &&
                std::adjacent_find(obj.begin(), obj.end()) == obj.end());
    EXPECT_TRUE(std::is_sorted(floor.begin(), floor.end()) &&
                std::adjacent_find(floor.begin(), floor.end()) == floor.end());
    EXPECT_TRUE(std::includes(legs.begin(), legs.end(), floor.begin(), floor.end()));
    const eval::FrameContacts ref = eval::frame_contacts_reference(
        vertices[static_cast<std::size_t>(i)], f.res.groups, &placed, k.opt.contacts);
    EXPECT_EQ(obj, ref.object);
    EXPECT_EQ(floor, ref.floor);
  }
  EXPECT_EQ(static_cast<std::size_t>(next), r.sequence_contacts.size());
  EXPECT_EQ(
      std::vector<std::uint32_t>(r.sequence_contacts.begin(), r.sequence_contacts.begin() + 5),
      (std::vector<std::uint32_t>{5, 6, 7, 8, 9}));  // the earlier contacts untouched
  // Known answers: the walk's first frame has a foot on the floor and is far from the object;
  // the grasp holds the object (palm and fingertips in contact) standing on the floor.
  const auto& first = r.sequence_frames[static_cast<std::size_t>(sr.first_frame)];
  const auto& last = r.sequence_frames[static_cast<std::size_t>(sr.first_frame + n - 1)];
  EXPECT_EQ(first.num_object_contacts, 0);
  EXPECT_GT(first.num_floor_contacts, 0);
  EXPECT_GT(last.num_object_contacts, 0);
  EXPECT_GT(last.num_floor_contacts, 0);
  // The same rules as the grasp metrics' labels (equal bands, exact distances): the grasp
  // frame's object contacts are the grasp row's contact vertices.
  ASSERT_EQ(k.opt.contacts.object_band, eval::MetricOptions{}.object_contact_band);
  EXPECT_EQ(stored(r, last, true), k.run.g.contact_vertices);

  // Velocity jumps at the boundary and at the grasp's first frame, from the independent joints.
  const std::span<const std::vector<Vec3d>> J(joints);
  EXPECT_NEAR(sr.boundary_velocity_jump, eval::velocity_jump(J, b, fps), 1e-9);
  EXPECT_NEAR(sr.grasp_velocity_jump, eval::velocity_jump(J, grasp_first, fps), 1e-9);
  // The boundary jump is within the walk's own (its largest over frames 1..b-1).
  double walk_jump = 0;
  for (int i = 1; i < b; ++i) walk_jump = std::max(walk_jump, eval::velocity_jump(J, i, fps));
  EXPECT_GT(walk_jump, 0.0);
  EXPECT_NEAR(sr.walk_velocity_jump, walk_jump, 1e-9);
  EXPECT_LE(sr.boundary_velocity_jump, walk_jump);
  EXPECT_LE(sr.grasp_velocity_jump, walk_jump);
  EXPECT_LT(sr.grasp_velocity_jump, 1.5);

  // The metrics: motion_quality over the infill window [b, grasp_first] and the walk [0, b].
  eval::MotionQualityOptions q = k.opt.quality;
  q.fps = fps;
  const std::span<const body::RowMatX3d> V(vertices);
  const eval::MotionQuality iq = eval::motion_quality(V, J, f.res.groups, q, b, grasp_first);
  const eval::MotionQuality wq = eval::motion_quality(V, J, f.res.groups, q, 0, b);
  EXPECT_NEAR(sr.floor_penetration, iq.floor_penetration, 1e-9);
  EXPECT_NEAR(sr.floating, iq.max_floating, 1e-9);
  EXPECT_EQ(sr.floating_frames, iq.floating_frames);
  EXPECT_NEAR(sr.infill_skating, iq.max_skating, 1e-9);
  EXPECT_NEAR(sr.infill_mean_skating, iq.mean_skating, 1e-9);
  EXPECT_NEAR(sr.walk_skating, wq.max_skating, 1e-9);
  EXPECT_NEAR(sr.max_velocity_jump,
              std::max({iq.max_velocity_jump, sr.boundary_velocity_jump, sr.grasp_velocity_jump}),
              1e-9);
  EXPECT_NEAR(sr.max_acceleration_jump, iq.max_acceleration_jump, 1e-6);
  // Within the default limits (the sample was kept), and the documented figures.
  EXPECT_LT(sr.infill_skating, 0.025);
  EXPECT_LE(sr.floor_penetration, k.opt.limits.max_floor_penetration);
  EXPECT_LE(sr.floating_frames, k.opt.limits.max_floating_frames);
  EXPECT_LE(sr.max_velocity_jump, k.opt.limits.max_velocity_jump);
  EXPECT_LE(sr.scene_depth, k.opt.limits.max_scene_depth);
  EXPECT_LT(sr.inside_fraction, k.opt.limits.max_inside_fraction);
  EXPECT_LE(sr.object_depth, k.opt.limits.max_object_depth);
  EXPECT_LT(sr.ik_error, 1e-3);
  EXPECT_GT(sr.infill_distance, 0.0);
  EXPECT_NEAR(sr.infill_duration, (sr.infill_frames + 1) / fps, 1e-9);
}

/// The filter: the dropped sample keeps its row (reason, metrics), appends no frames and no
/// contacts, and is counted under its reason.
void expect_dropped(const Run& x, SequenceDrop reason) {
  const SceneResult& r = x.r;
  ASSERT_EQ(r.sequences.size(), 2u);
  const SequenceRow& sr = r.sequences[1];
  EXPECT_EQ(sr.drop, static_cast<std::int8_t>(reason));
  EXPECT_EQ(sr.first_frame, 0);
  EXPECT_EQ(sr.num_frames, 0);
  EXPECT_EQ(sr.approach, kApproach);
  EXPECT_EQ(sr.grasp, kGraspRow);
  EXPECT_EQ(r.sequence_frames.size(), 3u);
  EXPECT_EQ(r.sequence_contacts, (std::vector<std::uint32_t>{5, 6, 7, 8, 9}));
  EXPECT_EQ(r.alignment.sequences, 2);
  EXPECT_EQ(r.alignment.sequences_kept, 1);
  const SceneResult before = prefilled();
  for (int d = 0; d < kNumSequenceDrops; ++d) {
    const auto u = static_cast<std::size_t>(d);
    EXPECT_EQ(r.alignment.sequence_drops[u],
              before.alignment.sequence_drops[u] + (d == static_cast<int>(reason) ? 1 : 0))
        << sequence_drop_name(static_cast<SequenceDrop>(d));
  }
}

void filter_drops_with_the_failed_limit() {
  const Fixture& f = fixture();
  const Kept& k = kept();
  const SequenceRow& ks = k.run.r.sequences.at(1);
  {
    SCOPED_TRACE("velocity_jump");
    SequenceOptions opt;
    opt.limits.max_velocity_jump = 1e-6;
    const Run x = run(opt, f.g);
    expect_dropped(x, SequenceDrop::velocity_jump);
    expect_same_metrics(x.r.sequences.at(1), ks);  // the whole motion was built and measured
  }
  {
    SCOPED_TRACE("scene_penetration");
    // A 6 cm platform over the floor in front of the table: every grasp candidate stands in
    // it (on the floor), so its grasp frame fails the scene check (no repairs then, the next
    // candidate), and the sample is dropped with the first candidate's reason.
    const scene::CollisionFields raised = fields_of(table_scene(true));
    const Run x = run({}, f.g, &raised);
    expect_dropped(x, SequenceDrop::scene_penetration);
    const SequenceRow& sr = x.r.sequences.at(1);
    EXPECT_GT(sr.scene_depth, SequenceOptions{}.limits.max_scene_depth);
    EXPECT_EQ(sr.repairs, 0);
    EXPECT_EQ(sr.candidate, f.g.chosen);
    EXPECT_EQ(x.g.chosen, f.g.chosen);  // the grasp result untouched
    EXPECT_EQ(sr.walk_frames, 0);       // no motion was built
  }
  {
    SCOPED_TRACE("grasp_limits");
    grasp::GraspResult failed = f.g;
    failed.success = false;  // as if the chosen candidate violated a hard limit
    const Run x = run({}, failed);
    expect_dropped(x, SequenceDrop::grasp_limits);
    const SequenceRow& sr = x.r.sequences.at(1);
    EXPECT_EQ(sr.candidate, f.g.chosen);
    EXPECT_EQ(sr.walk_frames, 0);
    // Without require_grasp_success the same grasp gives the kept sample.
    SequenceOptions lenient;
    lenient.require_grasp_success = false;
    const Run y = run(lenient, failed);
    expect_same_results(y.r, k.run.r);
  }
}

void deterministic() {
  const Fixture& f = fixture();
  const Kept& k = kept();
  {
    SCOPED_TRACE("repeated");
    expect_same_results(run(k.opt, f.g).r, k.run.r);
  }
  for (int threads : {1, 2}) {
    SCOPED_TRACE(testing::Message() << threads << " threads");
    SequenceOptions opt = k.opt;
    opt.threads = threads;
    const Run x = run(opt, f.g);
    expect_same_results(x.r, k.run.r);
    EXPECT_EQ(x.g.chosen, k.run.g.chosen);
  }
}

// Each TEST runs in its own process under ctest: the checks sharing the fixture are one TEST.
TEST(SequenceStage, ConstructedApproach) {
  {
    SCOPED_TRACE("KeptSampleRowsAndSegments");
    kept_sample_rows_and_segments();
  }
  {
    SCOPED_TRACE("KeptSampleMotionContactsAndMetrics");
    kept_sample_motion_contacts_and_metrics();
  }
  {
    SCOPED_TRACE("FilterDropsWithTheFailedLimit");
    filter_drops_with_the_failed_limit();
  }
  {
    SCOPED_TRACE("Deterministic");
    deterministic();
  }
}

}  // namespace
}  // namespace mogras::dataset
