#pragma once
// The approach stage of a scene: the chain of the per-approach stages. For each usable
// receptacle (receptacle_filter.hpp), the drawn clips (clip_draw.hpp) are aligned and some of
// the alignments kept (alignment_stage.hpp); each kept alignment gets an object placed within
// reach (placement_stage.hpp) and, when one was placed, a grasp (grasp_stage.hpp). Streams are
// keyed by (seed, scene id, receptacle, ...), so the result does not depend on ranks or
// threads. Rules and where the coming stages plug in: docs/approaches.md.
#include <cstdint>
#include <vector>

#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_record.hpp"
#include "mogras/dataset/sequence_stage.hpp"
#include "mogras/grasp/grasp_synthesis.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/pelvis_augmentation.hpp"
#include "mogras/object/placement.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/receptacles.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::dataset {

/// The options of the approach chain: the run-level rules of the chain and the options of
/// each stage in it, translated once from the configuration (dataset::approach_options).
struct ApproachOptions {
  std::uint64_t seed = 0;                  ///< run.seed: the root of every stream
  std::int64_t max_receptacles = 0;        ///< receptacles used per scene (0 = all)
  double max_receptacle_height = 1.5;      ///< m, receptacles above are not used
  std::int64_t clips_per_receptacle = 12;  ///< clips drawn per receptacle
  std::int64_t max_per_receptacle = 0;     ///< approaches kept per receptacle (0 = no limit)
  std::int64_t objects_per_approach = 3;   ///< distinct objects placed per kept alignment
  bool grasp = true;                       ///< synthesise a grasp for each placed object
  bool sequences = true;                   ///< build the sequence of each grasp
  std::int64_t per_scene = 0;              ///< stop at this many kept sequences (0: no target)
  motion::AlignmentOptions alignment;
  object::PlacementOptions placement;
  grasp::SynthesisOptions synthesis;
  SequenceOptions sequence;
  motion::AugmentationOptions augmentation;  ///< per sample with a successful grasp
};

/// Fills r.approaches, r.approach_frames, r.grasps, r.grasp_contacts, r.sequences,
/// r.sequence_frames, r.sequence_contacts, r.alignment and the stage times.
void run_approach_stage(const scene::Scene& scene, const scene::CollisionFields& fields,
                        const std::vector<scene::Receptacle>& receptacles,
                        const RunResources& resources, const ApproachOptions& options,
                        SceneResult& r);

}  // namespace mogras::dataset
