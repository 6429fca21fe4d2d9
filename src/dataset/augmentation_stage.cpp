#include "mogras/dataset/augmentation_stage.hpp"

#include <cmath>

#include "mogras/body/skeleton.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/dataset/grasp_stage.hpp"
#include "mogras/geometry/rotation.hpp"
#include "mogras/motion/clip.hpp"
#include "mogras/motion/infill.hpp"

namespace mogras::dataset {

body::FullPose augmented_start_pose(const body::FullPose& start, const Vec3d& rest_pelvis,
                                    const geometry::HeightMap& floor, const Vec3d& point,
                                    double yaw) {
  body::FullPose p = start;
  const Vec3d pelvis = start.transl + rest_pelvis;
  const Vec2d heading = motion::pose_heading(start);
  const double turn = yaw - std::atan2(heading.y(), heading.x());
  p.rotations[0] =
      geometry::axis_angle(geometry::rot_z(turn) * geometry::rodrigues(start.rotations[0]));
  const double rise = floor.height(point.x(), point.y()) - floor.height(pelvis.x(), pelvis.y());
  p.transl += Vec3d(point.x() - pelvis.x(), point.y() - pelvis.y(), rise);
  return p;
}

void augment_sample(const motion::Alignment& a, const ApproachRow& row, const grasp::GraspResult& g,
                    const motion::ReceptacleFootprint& footprint,
                    const scene::CollisionFields& fields, const RunResources& res,
                    const motion::AugmentationOptions& opt,
                    const grasp::SynthesisOptions& synthesis, std::uint64_t seed,
                    std::uint64_t scene_key, std::int32_t approach, std::int32_t grasp_row,
                    std::int32_t sequence_row, SceneResult& r) {
  Stopwatch t;
  const object::Object& obj = res.objects[static_cast<std::size_t>(row.object)];
  const Mat3d R = Eigen::AngleAxisd(row.object_yaw, Vec3d::UnitZ()).toRotationMatrix();
  const Vec3d obj_t(row.object_position[0], row.object_position[1], row.object_position[2]);
  const body::ShapedBody shaped = body::shape_body(*res.body, a.moved.betas);
  const Vec3d rest_pelvis = shaped.joints[body::kPelvis];

  motion::AugmentationInput in;
  in.object_centre = R * (0.5 * (obj.bounds.lo + obj.bounds.hi)) + obj_t;
  in.pelvis = g.pose.transl + rest_pelvis;
  in.footprint = &footprint;
  in.occupancy = &fields.occupancy;
  in.floor = &fields.placement_floor();
  in.floor_coverage = &fields.floor_surface;
  Rng rng({seed, scene_key, static_cast<std::uint64_t>(grasp_row), hash_string("augmentation")});
  const motion::AugmentationResult res_aug = motion::augment_pelvis_positions(in, opt, rng);

  AugmentationRow ar;
  ar.approach = approach;
  ar.grasp = grasp_row;
  ar.sequence = sequence_row;
  const auto& c = res_aug.counts;
  ar.sampled = c.sampled;
  ar.not_above_receptacle = c.not_above_receptacle;
  ar.near_floor = c.near_floor;
  ar.in_band = c.in_band;
  ar.collision_free = c.collision_free;
  ar.kept = c.kept;
  ar.verified = opt.verify ? 1 : 0;
  for (int k = 0; k < 3; ++k) {
    ar.object_centre[static_cast<std::size_t>(k)] = in.object_centre[k];
    ar.pelvis[static_cast<std::size_t>(k)] = in.pelvis[k];
  }
  ar.first_point = static_cast<std::int32_t>(r.augmentation_points.size());
  ar.num_points = static_cast<std::int32_t>(res_aug.positions.size());
  const body::FullPose start = motion::frame_full_pose(a.moved.frames.back());
  for (const auto& p : res_aug.positions) {
    AugmentationPoint pt;
    for (int k = 0; k < 3; ++k) pt.position[static_cast<std::size_t>(k)] = p.position[k];
    pt.yaw = p.yaw;
    pt.sample = p.sample;
    if (opt.verify) {
      const body::FullPose s =
          augmented_start_pose(start, rest_pelvis, fields.placement_floor(), p.position, p.yaw);
      const grasp::GraspResult v =
          synthesize_grasp_from(s, a.moved.betas, row, fields, res, synthesis);
      pt.success = v.success ? 1 : 0;
      pt.failed_limits = v.chosen >= 0
                             ? static_cast<std::int32_t>(
                                   v.candidates[static_cast<std::size_t>(v.chosen)].limits.failed)
                             : -1;
      ar.verified_successes += v.success ? 1 : 0;
    }
    r.augmentation_points.push_back(pt);
  }
  r.augmentations.push_back(ar);
  r.times.augmentation += t.seconds();
}

}  // namespace mogras::dataset
