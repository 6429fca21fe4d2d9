#include "mogras/dataset/approach_stage.hpp"

#include <algorithm>
#include <numeric>

#include "mogras/body/lbs.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/object/placement.hpp"

namespace mogras::dataset {

namespace {

constexpr int kObjectsTried = 4;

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

}  // namespace

void run_approach_stage(const scene::Scene& scene, const scene::CollisionFields& fields,
                        const std::vector<scene::Receptacle>& receptacles, const RunResources& res,
                        const config::RunConfig& cfg, SceneResult& r) {
  Stopwatch t;
  const auto aopt = alignment_options(cfg);
  const auto popt = placement_options(cfg);
  std::size_t nrec = receptacles.size();
  if (cfg.alignment.max_receptacles > 0)
    nrec = std::min(nrec, static_cast<std::size_t>(cfg.alignment.max_receptacles));
  if (nrec == 0 || res.prepared.empty()) return;

  const auto scene_key = hash_string(scene.id);
  const auto seed = static_cast<std::uint64_t>(cfg.run.seed);
  const motion::AlignmentScene as = motion::prepare_scene(
      scene, fields, std::span<const scene::Receptacle>(receptacles.data(), nrec), aopt);
  const object::PlacementScene ps(scene, &fields);
  double placement_seconds = 0;

  const int nclips = static_cast<int>(res.prepared.size());
  const int per_rec = std::min<int>(nclips, static_cast<int>(cfg.clips.per_receptacle));
  for (std::size_t ri = 0; ri < nrec; ++ri) {
    // Clips for this receptacle: a partial Fisher-Yates shuffle.
    Rng pick({seed, scene_key, hash_string("clips"), ri});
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
      row.receptacle = static_cast<std::int32_t>(ri);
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

      Rng choose({seed, scene_key, hash_string("object"), ri, k});
      const int nobj = static_cast<int>(res.objects.size());
      const int first = static_cast<int>(choose.uniform_int(0, nobj - 1));
      for (int attempt = 0; attempt < std::min(kObjectsTried, nobj); ++attempt) {
        const int oi = (first + attempt) % nobj;
        Rng place(
            {seed, scene_key, hash_string("place"), ri, k, static_cast<std::uint64_t>(attempt)});
        const auto p =
            object::place_object(ps, receptacles[ri], res.objects[static_cast<std::size_t>(oi)],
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
      r.approaches.push_back(row);
      ++r.alignment.accepted;
    }
    placement_seconds += tp.seconds();
  }
  r.times.placement = placement_seconds;
  r.times.alignment = t.seconds() - placement_seconds;
}

}  // namespace mogras::dataset
