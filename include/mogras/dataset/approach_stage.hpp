#pragma once
// The approach stage of a scene: the chain of the per-approach stages. For each usable
// receptacle (receptacle_filter.hpp), the drawn clips (clip_draw.hpp) are aligned and some of
// the alignments kept (alignment_stage.hpp); each kept alignment gets an object placed within
// reach (placement_stage.hpp) and, when one was placed, a grasp (grasp_stage.hpp). Streams are
// keyed by (seed, scene id, receptacle, ...), so the result does not depend on ranks or
// threads. Rules and where the coming stages plug in: docs/approaches.md.
#include <vector>

#include "mogras/config/run_config.hpp"
#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_record.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/receptacles.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::dataset {

/// Fills r.approaches, r.approach_frames, r.grasps, r.grasp_contacts, r.alignment and the stage
/// times.
void run_approach_stage(const scene::Scene& scene, const scene::CollisionFields& fields,
                        const std::vector<scene::Receptacle>& receptacles,
                        const RunResources& resources, const config::RunConfig& cfg,
                        SceneResult& r);

}  // namespace mogras::dataset
