#include "mogras/dataset/approach_stage.hpp"

#include <algorithm>
#include <numeric>

#include "mogras/body/lbs.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/grasp/grasp_synthesis.hpp"
#include "mogras/motion/clip.hpp"
#include "mogras/object/placement.hpp"

namespace mogras::dataset {

namespace {

constexpr int kObjectsTried = 4;
/// m above a receptacle's surface where its centroid must be free (else it is covered).
constexpr double kCoverProbe = 0.1;

void count(const motion::AlignmentStats& s, AlignmentCounts& c) {
  using motion::Rejection;
  const auto n = [&s](Rejection r) { return s.rejected[static_cast<int>(r)]; };
  c.candidates += s.evaluated;
  c.rejected_reach += n(Rejection::reach);
  c.rejected_facing += n(Rejection::facing);
  c.rejected_free_space += n(Rejection::path);
  c.rejected_feet += n(Rejection::floor);
  c.rejected_subsample += n(Rejection::subset_depth) + n(Rejection::subset_inside);
  c.rejected_full += n(Rejection::depth) + n(Rejection::inside);
}

std::array<double, 3> arr(const Vec3d& v) {
  return {v.x(), v.y(), v.z()};
}

/// The grasp at the end of an approach: the walk's last frame is the start pose.
void grasp_approach(const motion::Alignment& a, const object::Object& obj, const ApproachRow& row,
                    const scene::CollisionFields& fields, const RunResources& res,
                    const grasp::SynthesisOptions& opt, std::int32_t approach, SceneResult& r) {
  const body::FullPose start = motion::frame_full_pose(a.moved.frames.back());
  const Mat3d R = Eigen::AngleAxisd(row.object_yaw, Vec3d::UnitZ()).toRotationMatrix();
  const Vec3d t(row.object_position[0], row.object_position[1], row.object_position[2]);
  grasp::GraspObject go = grasp::make_grasp_object(obj.mesh, obj.sdf, R, t);
  go.exact = res.exact[static_cast<std::size_t>(row.object)].get();
  grasp::SceneFieldsView view;
  view.sdf = &fields.sdf;
  view.occupancy = &fields.occupancy;
  // Clips with their own betas get a grasp body of that shape.
  const grasp::GraspResult g =
      a.moved.betas.empty()
          ? grasp::synthesize_grasp(res.grasp_body, start, go, view, opt)
          : grasp::synthesize_grasp(
                grasp::make_grasp_body(*res.body, res.grasp_body.groups, a.moved.betas), start, go,
                view, opt);
  GraspRow gr;
  gr.approach = approach;
  gr.success = g.success ? 1 : 0;
  gr.kind = static_cast<std::int8_t>(g.kind);
  if (g.chosen >= 0) {
    const std::string name = g.candidates[static_cast<std::size_t>(g.chosen)].start.name();
    std::copy_n(name.begin(), std::min(name.size(), gr.start.size() - 1), gr.start.begin());
  }
  const auto& p = g.pose;
  gr.transl = arr(p.transl);
  gr.global_orient = arr(p.rotations[0]);
  for (int j = 0; j < body::kNumBodyJoints; ++j)
    for (int c = 0; c < 3; ++c)
      gr.body_pose[static_cast<std::size_t>(3 * j + c)] =
          p.rotations[static_cast<std::size_t>(1 + j)][c];
  for (int j = 0; j < body::kNumHandJoints; ++j)
    for (int c = 0; c < 3; ++c) {
      gr.left_hand_pose[static_cast<std::size_t>(3 * j + c)] =
          p.rotations[static_cast<std::size_t>(body::kLeftHandJoints.begin + j)][c];
      gr.right_hand_pose[static_cast<std::size_t>(3 * j + c)] =
          p.rotations[static_cast<std::size_t>(body::kRightHandJoints.begin + j)][c];
    }
  const auto& m = g.metrics;
  gr.scene_penetration = m.scene_penetration;
  gr.floor_penetration = m.floor_penetration;
  gr.hand_mean_depth = m.hand_mean_depth;
  gr.hand_max_depth = m.hand_max_depth;
  gr.fingertip_distance = m.fingertip_distance;
  gr.palm_distance = m.palm_distance;
  gr.feet_height = m.feet_height;
  gr.fingertips_in_contact = m.fingertips_in_contact;
  gr.palm_contact = m.palm_contact ? 1 : 0;
  gr.candidates = static_cast<std::int32_t>(g.candidates.size());
  for (const auto& c : g.candidates) {
    gr.accepted_candidates += c.accepted ? 1 : 0;
    gr.iterations += c.iterations;
  }
  static_assert(kGraspBlocks == grasp::kNumBlocks);
  if (g.chosen >= 0) {
    const auto& c = g.candidates[static_cast<std::size_t>(g.chosen)];
    gr.initial_cost = c.initial_cost;
    gr.cost = c.cost;
    gr.block_costs = c.block_costs;
    gr.failed_limits = static_cast<std::int32_t>(c.limits.failed);
    gr.hand_resolve = c.contact_adopted ? 2 : c.contact_resolved ? 1 : 0;
  }
  gr.first_contact = static_cast<std::int32_t>(r.grasp_contacts.size());
  gr.num_contacts = static_cast<std::int32_t>(g.contact_vertices.size());
  r.grasp_contacts.insert(r.grasp_contacts.end(), g.contact_vertices.begin(),
                          g.contact_vertices.end());
  r.grasps.push_back(gr);
  ++r.alignment.grasps;
  r.alignment.grasp_successes += g.success ? 1 : 0;
}

}  // namespace

void run_approach_stage(const scene::Scene& scene, const scene::CollisionFields& fields,
                        const std::vector<scene::Receptacle>& receptacles, const RunResources& res,
                        const config::RunConfig& cfg, SceneResult& r) {
  Stopwatch t;
  const auto aopt = alignment_options(cfg);
  const auto popt = placement_options(cfg);
  // Usable receptacles: not covered by other furniture (with the column fill, a lower shelf
  // board lies in occupied space, unreachable by definition of the scene penetration).
  std::vector<scene::Receptacle> used;
  std::vector<std::uint64_t> used_index;
  for (std::size_t i = 0; i < receptacles.size(); ++i) {
    if (cfg.alignment.max_receptacles > 0 &&
        used.size() >= static_cast<std::size_t>(cfg.alignment.max_receptacles))
      break;
    const auto& rc = receptacles[i];
    if (rc.height > cfg.alignment.max_receptacle_height) {
      ++r.alignment.high_receptacles;
      continue;
    }
    const Vec3f probe(static_cast<float>(rc.centroid.x()), static_cast<float>(rc.centroid.y()),
                      static_cast<float>(rc.height + kCoverProbe));
    if (fields.occupancy.occupied(probe)) {
      ++r.alignment.covered_receptacles;
      continue;
    }
    used.push_back(rc);
    used_index.push_back(i);
  }
  const std::size_t nrec = used.size();
  if (nrec == 0 || res.prepared.empty()) return;

  const auto scene_key = hash_string(scene.id);
  const auto seed = static_cast<std::uint64_t>(cfg.run.seed);
  const motion::AlignmentScene as = motion::prepare_scene(scene, fields, used, aopt);
  const object::PlacementScene ps(scene, &fields);
  double placement_seconds = 0, grasp_seconds = 0;
  const auto gopt = synthesis_options(cfg);

  const int nclips = static_cast<int>(res.prepared.size());
  const int per_rec = std::min<int>(nclips, static_cast<int>(cfg.clips.per_receptacle));
  for (std::size_t ri = 0; ri < nrec; ++ri) {
    // Clips for this receptacle: a partial Fisher-Yates shuffle.
    Rng pick({seed, scene_key, hash_string("clips"), used_index[ri]});
    std::vector<int> order(static_cast<std::size_t>(nclips));
    std::iota(order.begin(), order.end(), 0);
    for (int i = 0; i < per_rec; ++i)
      std::swap(order[static_cast<std::size_t>(i)],
                order[static_cast<std::size_t>(pick.uniform_int(i, nclips - 1))]);

    std::vector<motion::PairAlignment> pairs;
    for (int i = 0; i < per_rec; ++i) {
      pairs.push_back(motion::align_clip(as, static_cast<int>(ri),
                                         res.prepared[static_cast<std::size_t>(order[i])], aopt));
      ++r.alignment.pairs;
      count(pairs.back().stats, r.alignment);
    }
    // Round-robin over the clips, up to max_per_receptacle.
    std::vector<const motion::Alignment*> kept;
    const std::size_t limit = cfg.alignment.max_per_receptacle > 0
                                  ? static_cast<std::size_t>(cfg.alignment.max_per_receptacle)
                                  : SIZE_MAX;
    for (std::size_t round = 0; kept.size() < limit; ++round) {
      bool any = false;
      for (const auto& p : pairs)
        if (round < p.alignments.size() && kept.size() < limit) {
          kept.push_back(&p.alignments[round]);
          any = true;
        }
      if (!any) break;
    }

    Stopwatch tp;
    for (std::size_t k = 0; k < kept.size(); ++k) {
      const motion::Alignment& a = *kept[k];
      ApproachRow row;
      row.receptacle = static_cast<std::int32_t>(used_index[ri]);
      row.clip = a.clip;
      row.yaw = a.yaw;
      row.translation = arr(a.translation);
      row.end_pelvis = arr(a.end_pelvis);
      row.target_point = arr(a.target);
      row.facing_error = a.facing_error;
      row.edge_distance = a.reach;
      row.max_penetration = a.diagnostics.max_penetration;
      row.inside_fraction = a.diagnostics.inside_fraction;
      row.max_sole_deviation = a.diagnostics.max_sole_deviation;

      Rng choose({seed, scene_key, hash_string("object"), used_index[ri], k});
      const int nobj = static_cast<int>(res.objects.size());
      const int first = static_cast<int>(choose.uniform_int(0, nobj - 1));
      for (int attempt = 0; attempt < std::min(kObjectsTried, nobj); ++attempt) {
        const int oi = (first + attempt) % nobj;
        Rng place({seed, scene_key, hash_string("place"), used_index[ri], k,
                   static_cast<std::uint64_t>(attempt)});
        const auto p = object::place_object(ps, used[ri], res.objects[static_cast<std::size_t>(oi)],
                                            a.end_pelvis.head<2>(), place, popt);
        if (!p.placed) continue;
        row.object = oi;
        row.object_position = arr(p.translation);
        row.object_yaw = p.yaw;
        row.object_gap = p.gap;
        row.object_penetration = p.penetration;
        break;
      }
      if (row.object >= 0)
        ++r.alignment.objects_placed;
      else
        ++r.alignment.placement_failures;

      row.first_frame = static_cast<std::int32_t>(r.approach_frames.size());
      row.num_frames = a.moved.num_frames();
      for (const auto& f : a.moved.frames) {
        ApproachFrame af;
        af.transl = arr(f.transl);
        af.global_orient = arr(f.global_orient);
        for (int j = 0; j < body::kNumBodyJoints; ++j)
          for (int c = 0; c < 3; ++c)
            af.body_pose[static_cast<std::size_t>(3 * j + c)] =
                f.body[static_cast<std::size_t>(j)][c];
        r.approach_frames.push_back(af);
      }
      if (row.object >= 0 && cfg.grasp.enabled) {
        Stopwatch tg;
        grasp_approach(a, res.objects[static_cast<std::size_t>(row.object)], row, fields, res, gopt,
                       static_cast<std::int32_t>(r.approaches.size()), r);
        grasp_seconds += tg.seconds();
      }
      r.approaches.push_back(row);
      ++r.alignment.accepted;
    }
    placement_seconds += tp.seconds();
  }
  r.times.grasp = grasp_seconds;
  r.times.placement = placement_seconds - grasp_seconds;
  r.times.alignment = t.seconds() - placement_seconds;
}

}  // namespace mogras::dataset
