#pragma once
// The augmentation stage of one sample with a successful grasp: the augmented grasp pelvis
// positions of its object-receptacle pair (motion/pelvis_augmentation.hpp) around the placed
// object, from the grasp pose's pelvis, with the stream keyed by (run seed, scene id, grasp row)
// so the points do not depend on ranks or threads; with options.verify, a grasp is synthesised
// from every kept point (standing there, facing the object) and its outcome recorded. Rules:
// docs/dataset.md, "Augmented grasp positions".
#include <cstdint>

#include "mogras/body/lbs.hpp"
#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_record.hpp"
#include "mogras/geometry/height_map.hpp"
#include "mogras/grasp/grasp_synthesis.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/pelvis_augmentation.hpp"
#include "mogras/motion/receptacle_footprint.hpp"
#include "mogras/scene/collision.hpp"

namespace mogras::dataset {

/// The start pose of a verifying grasp: `start` (whose pelvis joint at rest, shaped, is
/// `rest_pelvis`) turned about +Z through its pelvis until its heading (motion::pose_heading)
/// has angle `yaw`, and moved so its pelvis is over `point` in x-y, its height changed by the
/// floor's rise from the old pelvis position to the new one.
body::FullPose augmented_start_pose(const body::FullPose& start, const Vec3d& rest_pelvis,
                                    const geometry::HeightMap& floor, const Vec3d& point,
                                    double yaw);

/// Augments the sample of grasp `g` (grasp row `grasp_row` of approach `approach`, alignment
/// `a`, row `row`, its receptacle's footprint `footprint`; sequence row `sequence_row` or -1):
/// appends one row to r.augmentations and its points to r.augmentation_points; adds the time
/// to r.times.augmentation. `g` must be a success.
void augment_sample(const motion::Alignment& a, const ApproachRow& row, const grasp::GraspResult& g,
                    const motion::ReceptacleFootprint& footprint,
                    const scene::CollisionFields& fields, const RunResources& resources,
                    const motion::AugmentationOptions& options,
                    const grasp::SynthesisOptions& synthesis, std::uint64_t seed,
                    std::uint64_t scene_key, std::int32_t approach, std::int32_t grasp_row,
                    std::int32_t sequence_row, SceneResult& r);

}  // namespace mogras::dataset
