#pragma once
// The grasp stage of one approach with a placed object: a grasp synthesised
// (grasp::synthesize_grasp) from the walk's last frame as the start pose, with a grasp body of
// the clip's own shape when the clip has betas. Every synthesised grasp is recorded, successful
// or not: its row (pose, metrics, the solver's account), its contact vertices, and the scene's
// grasp counts. Rules of the whole approach stage: docs/approaches.md.
#include <cstdint>
#include <vector>

#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_record.hpp"
#include "mogras/grasp/grasp_synthesis.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/scene/collision.hpp"

namespace mogras::dataset {

/// Synthesises the grasp of approach row `row` (ending with alignment `a`, its object placed).
grasp::GraspResult synthesize_approach_grasp(const motion::Alignment& a, const ApproachRow& row,
                                             const scene::CollisionFields& fields,
                                             const RunResources& resources,
                                             const grasp::SynthesisOptions& options);

/// The same synthesis from another start pose (a body of shape `betas`): the grasp of the
/// approach's object from `start` (the augmented positions' verifying grasps).
grasp::GraspResult synthesize_grasp_from(const body::FullPose& start,
                                         const std::vector<double>& betas, const ApproachRow& row,
                                         const scene::CollisionFields& fields,
                                         const RunResources& resources,
                                         const grasp::SynthesisOptions& options);

/// Appends the grasp `g` (its chosen candidate) of approach `approach` to r.grasps and
/// r.grasp_contacts; counts r.alignment.grasps and r.alignment.grasp_successes. The surface
/// columns are measured on fields.floor_surface with the body of shape `betas`.
void append_grasp_row(const grasp::GraspResult& g, const scene::CollisionFields& fields,
                      const RunResources& res, const std::vector<double>& betas,
                      std::int32_t approach, SceneResult& r);

}  // namespace mogras::dataset
