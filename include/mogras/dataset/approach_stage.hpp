#pragma once
// The approach stage of a scene (METHOD.md steps 5-6): walking clips aligned to end facing a
// receptacle, and an object placed on that receptacle within reach of the walk's end.
//
// Rules:
// - Receptacles: the first alignment.max_receptacles (all when 0) of the scene's receptacles
//   in output order that are at most alignment.max_receptacle_height high and not covered: a
//   receptacle is covered when the occupancy voxel 10 cm above its centroid (at its height) is
//   occupied - with the column fill, a lower shelf board lies inside occupied space, so no grasp
//   there could be free of scene penetration. Streams and rows use the receptacle's index in the
//   scene.
// - Clips per receptacle r: clips.per_receptacle distinct library clips (all when the library
//   is smaller), drawn by a partial Fisher-Yates shuffle from Rng({seed, hash(scene id),
//   hash("clips"), r}); each (r, clip) pair is aligned by motion::align_clip.
// - Kept per receptacle: the pairs' alignments taken round-robin over the clips in draw order
//   (first alignment of every clip, then the second, ...) up to alignment.max_per_receptacle
//   (all when 0).
// - Object for the k-th kept alignment of r: Rng({seed, hash(scene id), hash("object"), r, k})
//   draws an object; object::place_object puts it on r within placement.reach_radius of the
//   end pelvis (its own stream: Rng({seed, hash(scene id), hash("place"), r, k, attempt})).
//   When that object cannot be placed, the next objects in library order are tried (up to
//   4 in all); the approach is kept without an object (object = -1) if none fits.
// Everything is keyed by ids, so the result does not depend on ranks or threads.
#include <vector>

#include "mogras/config/run_config.hpp"
#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_record.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/receptacles.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::dataset {

/// Fills r.approaches, r.approach_frames, r.alignment and the stage times.
void run_approach_stage(const scene::Scene& scene, const scene::CollisionFields& fields,
                        const std::vector<scene::Receptacle>& receptacles,
                        const RunResources& resources, const config::RunConfig& cfg,
                        SceneResult& r);

}  // namespace mogras::dataset
