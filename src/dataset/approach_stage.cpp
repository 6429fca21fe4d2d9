#include "mogras/dataset/approach_stage.hpp"

#include "mogras/core/rng.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/dataset/alignment_stage.hpp"
#include "mogras/dataset/clip_draw.hpp"
#include "mogras/dataset/grasp_stage.hpp"
#include "mogras/dataset/placement_stage.hpp"
#include "mogras/dataset/receptacle_filter.hpp"
#include "mogras/object/placement.hpp"

namespace mogras::dataset {

void run_approach_stage(const scene::Scene& scene, const scene::CollisionFields& fields,
                        const std::vector<scene::Receptacle>& receptacles, const RunResources& res,
                        const ApproachOptions& opt, SceneResult& r) {
  Stopwatch t;
  const auto& aopt = opt.alignment;
  const auto& popt = opt.placement;
  const UsableReceptacles used = usable_receptacles(
      receptacles, fields.occupancy, opt.max_receptacles, opt.max_receptacle_height, r.alignment);
  const std::size_t nrec = used.receptacles.size();
  if (nrec == 0 || res.prepared.empty()) return;

  const auto scene_key = hash_string(scene.id);
  const auto seed = opt.seed;
  const motion::AlignmentScene as = motion::prepare_scene(scene, fields, used.receptacles, aopt);
  const object::PlacementScene ps(scene, &fields);
  double placement_seconds = 0, grasp_seconds = 0;
  const auto& gopt = opt.synthesis;

  const int nclips = static_cast<int>(res.prepared.size());
  for (std::size_t ri = 0; ri < nrec; ++ri) {
    const std::uint64_t rec = used.index[ri];
    const auto clips = draw_clips(seed, scene_key, rec, nclips, opt.clips_per_receptacle);
    const auto pairs =
        align_receptacle(as, static_cast<int>(ri), clips, res.prepared, aopt, r.alignment);
    const auto kept = keep_round_robin(pairs, opt.max_per_receptacle);

    Stopwatch tp;
    for (std::size_t k = 0; k < kept.size(); ++k) {
      // The stages of one approach, in order. Each is a function in its own file
      // (<stage>_stage.hpp/.cpp) taking the approach so far and its own options, and adding
      // its rows to the scene's result. The coming stages plug in after the grasp, in this
      // order: infill (the walk's frames between the approach's end and the grasp pose),
      // augmented pelvis positions, contact labels (eval/ computes them) and the quality
      // filter; their rows are new tables keyed by the approach row (docs/approaches.md).
      const motion::Alignment& a = *kept[k];
      ApproachRow row = approach_row(a, static_cast<std::int32_t>(rec));
      place_approach_object(ps, used.receptacles[ri], rec, k, a.end_pelvis.head<2>(), res.objects,
                            popt, seed, scene_key, row, r.alignment);
      append_approach_frames(a.moved, row, r.approach_frames);
      if (row.object >= 0 && opt.grasp) {
        Stopwatch tg;
        grasp_approach(a, row, fields, res, gopt, static_cast<std::int32_t>(r.approaches.size()),
                       r);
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
