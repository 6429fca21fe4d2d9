#include "mogras/dataset/grasp_stage.hpp"

#include <algorithm>
#include <string>

#include "mogras/body/skeleton.hpp"
#include "mogras/motion/clip.hpp"

namespace mogras::dataset {

grasp::GraspResult synthesize_approach_grasp(const motion::Alignment& a, const ApproachRow& row,
                                             const scene::CollisionFields& fields,
                                             const RunResources& res,
                                             const grasp::SynthesisOptions& opt) {
  return synthesize_grasp_from(motion::frame_full_pose(a.moved.frames.back()), a.moved.betas, row,
                               fields, res, opt);
}

grasp::GraspResult synthesize_grasp_from(const body::FullPose& start,
                                         const std::vector<double>& betas, const ApproachRow& row,
                                         const scene::CollisionFields& fields,
                                         const RunResources& res,
                                         const grasp::SynthesisOptions& opt) {
  const object::Object& obj = res.objects[static_cast<std::size_t>(row.object)];
  const Mat3d R = Eigen::AngleAxisd(row.object_yaw, Vec3d::UnitZ()).toRotationMatrix();
  const Vec3d t(row.object_position[0], row.object_position[1], row.object_position[2]);
  grasp::GraspObject go = grasp::make_grasp_object(obj.mesh, obj.sdf, R, t);
  go.exact = res.exact[static_cast<std::size_t>(row.object)].get();
  grasp::SceneFieldsView view;
  view.sdf = &fields.sdf;
  view.occupancy = &fields.occupancy;
  view.floor_surface = &fields.placement_floor();
  // Clips with their own betas get a grasp body of that shape.
  return betas.empty() ? grasp::synthesize_grasp(res.grasp_body, start, go, view, opt)
                       : grasp::synthesize_grasp(
                             grasp::make_grasp_body(*res.body, res.grasp_body.groups, betas), start,
                             go, view, opt);
}

void append_grasp_row(const grasp::GraspResult& g, const scene::CollisionFields& fields,
                      const RunResources& res, const std::vector<double>& betas,
                      std::int32_t approach, SceneResult& r) {
  GraspRow gr;
  gr.approach = approach;
  gr.success = g.success ? 1 : 0;
  gr.kind = static_cast<std::int8_t>(g.kind);
  if (g.chosen >= 0) {
    const std::string name = g.candidates[static_cast<std::size_t>(g.chosen)].start.name();
    std::copy_n(name.begin(), std::min(name.size(), gr.start.size() - 1), gr.start.begin());
  }
  split_pose(g.pose, gr.transl, gr.global_orient, gr.body_pose, gr.left_hand_pose,
             gr.right_hand_pose);
  const auto& m = g.metrics;
  gr.scene_penetration = m.scene_penetration;
  gr.floor_penetration = m.floor_penetration;
  gr.hand_mean_depth = m.hand_mean_depth;
  gr.hand_max_depth = m.hand_max_depth;
  gr.fingertip_distance = m.fingertip_distance;
  gr.palm_distance = m.palm_distance;
  gr.feet_height = m.feet_height;
  {
    // The chosen pose against the scene's floor surface (also when placement is on the plane).
    const body::ShapedBody shaped = body::shape_body(*res.body, betas);
    body::Kinematics kin;
    body::forward_kinematics(*res.body, shaped, g.pose, kin);
    body::RowMatX3d v;
    body::pose_vertices(*res.body, shaped, kin, v);
    const eval::FloorSurfaceMetrics fm =
        eval::floor_surface_metrics(v, res.groups, &fields.floor_surface);
    gr.surface_penetration = fm.surface_penetration;
    gr.surface_depth = fm.surface_depth;
    gr.feet_surface_height = fm.feet_surface_height;
  }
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

}  // namespace mogras::dataset
