#include "mogras/dataset/approach_stage.hpp"

#include <algorithm>

#include "mogras/core/rng.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/dataset/alignment_stage.hpp"
#include "mogras/dataset/augmentation_stage.hpp"
#include "mogras/dataset/clip_draw.hpp"
#include "mogras/dataset/grasp_stage.hpp"
#include "mogras/dataset/placement_stage.hpp"
#include "mogras/dataset/receptacle_filter.hpp"
#include "mogras/dataset/sequence_stage.hpp"
#include "mogras/object/placement.hpp"

namespace mogras::dataset {

void run_approach_stage(const scene::Scene& scene, const scene::CollisionFields& fields,
                        const std::vector<scene::Receptacle>& receptacles, const RunResources& res,
                        const ApproachOptions& opt, SceneResult& r) {
  Stopwatch t;
  const auto& aopt = opt.alignment;
  const auto& popt = opt.placement;
  const UsableReceptacles used =
      usable_receptacles(receptacles, &scene.mesh, fields.occupancy, opt.max_receptacles,
                         opt.max_receptacle_height, r.alignment);
  const std::size_t nrec = used.receptacles.size();
  if (nrec == 0 || res.prepared.empty()) return;

  const auto scene_key = hash_string(scene.id);
  // Only the objects of the scene's split (splits.hpp): the object sets of the splits are
  // disjoint. A library without split assignment (built outside build_run_resources) is used
  // whole.
  std::vector<int> candidates;
  if (res.object_split.size() == res.objects.size() && !res.objects.empty())
    candidates = res.split_objects[r.split];
  else
    for (std::size_t i = 0; i < res.objects.size(); ++i) candidates.push_back(static_cast<int>(i));
  const auto seed = opt.seed;
  const motion::AlignmentScene as = motion::prepare_scene(scene, fields, used.receptacles, aopt);
  const object::PlacementScene ps(scene, &fields);
  double grasp_seconds = 0;
  const auto& gopt = opt.synthesis;

  const int nclips = static_cast<int>(res.prepared.size());
  // Every usable receptacle is aligned first; the kept alignments are then taken round-robin
  // over the receptacles (the first of every receptacle, then the second, ...) until
  // per_scene sequences are kept or none is left.
  std::vector<std::vector<motion::PairAlignment>> pairs(nrec);
  std::vector<std::vector<const motion::Alignment*>> kept(nrec);
  std::size_t most = 0;
  for (std::size_t ri = 0; ri < nrec; ++ri) {
    const std::uint64_t rec = used.index[ri];
    const auto clips = draw_clips(seed, scene_key, rec, nclips, opt.clips_per_receptacle);
    pairs[ri] = align_receptacle(as, static_cast<int>(ri), clips, res.prepared, aopt, r.alignment);
    kept[ri] = keep_round_robin(pairs[ri], opt.max_per_receptacle);
    most = std::max(most, kept[ri].size());
  }
  r.times.alignment = t.seconds();

  Stopwatch tp;
  SequenceTimes st;
  const auto target_reached = [&] {
    return opt.per_scene > 0 && r.alignment.sequences_kept >= opt.per_scene;
  };
  // Objects already placed at each kept alignment (by its earlier slots).
  std::vector<std::vector<std::vector<int>>> used_objects(nrec);
  for (std::size_t ri = 0; ri < nrec; ++ri) used_objects[ri].resize(kept[ri].size());
  const auto slots =
      static_cast<std::uint64_t>(std::max<std::int64_t>(1, opt.objects_per_approach));
  for (std::uint64_t slot = 0; slot < slots && !target_reached(); ++slot) {
    for (std::size_t k = 0; k < most && !target_reached(); ++k) {
      for (std::size_t ri = 0; ri < nrec && !target_reached(); ++ri) {
        if (k >= kept[ri].size()) continue;
        auto& placed = used_objects[ri][k];
        if (slot > 0 && placed.size() < slot) continue;  // an earlier slot found no object
        const std::uint64_t rec = used.index[ri];
        // The stages of one approach, in order, each in its own file (<stage>_stage.hpp/.cpp)
        // taking the approach so far and its own options and adding its rows to the scene's
        // result: placement, grasp, sequence (infill, contacts, quality filter), augmented
        // pelvis positions of a successful grasp (docs/approaches.md).
        const motion::Alignment& a = *kept[ri][k];
        ApproachRow row = approach_row(a, static_cast<std::int32_t>(rec));
        // A later slot adds a row only when another object fits (rows = placed + failed).
        AlignmentCounts later;
        place_approach_object(ps, used.receptacles[ri], rec, k, a.end_pelvis.head<2>(), res.objects,
                              popt, seed, scene_key, row, slot == 0 ? r.alignment : later, slot,
                              placed, &candidates);
        if (slot > 0) {
          if (row.object < 0) continue;
          ++r.alignment.objects_placed;
        }
        if (row.object >= 0) placed.push_back(row.object);
        append_approach_frames(a.moved, row, r.approach_frames);
        const auto approach = static_cast<std::int32_t>(r.approaches.size());
        if (row.object >= 0 && opt.grasp) {
          Stopwatch tg;
          grasp::GraspResult g = synthesize_approach_grasp(a, row, fields, res, gopt);
          grasp_seconds += tg.seconds();
          const auto grasp_row = static_cast<std::int32_t>(r.grasps.size());
          if (opt.sequences)
            build_sequence(a, row, g, fields, res, opt.sequence, approach, grasp_row, r, st);
          append_grasp_row(g, fields, res, a.moved.betas, approach, r);
          if (opt.augmentation.enabled && g.success)
            augment_sample(a, row, g, as.footprints[ri], fields, res, opt.augmentation, gopt, seed,
                           scene_key, approach, grasp_row,
                           opt.sequences ? static_cast<std::int32_t>(r.sequences.size()) - 1 : -1,
                           r);
        }
        r.approaches.push_back(row);
        ++r.alignment.accepted;
      }
    }
  }
  r.times.grasp = grasp_seconds;
  r.times.infill = st.infill;
  r.times.contacts = st.contacts;
  r.times.placement = tp.seconds() - grasp_seconds - st.infill - st.contacts - r.times.augmentation;
}

}  // namespace mogras::dataset
