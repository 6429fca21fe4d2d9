#include "mogras/dataset/stage_options.hpp"

#include <cmath>
#include <numbers>

namespace mogras::dataset {

scene::ProceduralOptions procedural_options(const config::RunConfig& cfg) {
  const auto& p = cfg.procedural;
  scene::ProceduralOptions o;
  o.room_x = {p.min_room_size, p.max_room_size};
  o.room_y = {p.min_room_size, p.max_room_size};
  o.floor_spacing = p.floor_resolution;
  o.max_tilt_deg = p.max_tilt * 180.0 / std::numbers::pi;
  o.wave_amplitude = {0.5 * p.warp_amplitude, 1.5 * p.warp_amplitude};
  o.step_probability = p.step_probability;
  o.noise_sigma = {0.75 * p.noise_sigma, 1.25 * p.noise_sigma};
  return o;
}

scene::ScanNetOptions scannet_options(const config::RunConfig& cfg) {
  scene::ScanNetOptions o;
  o.label_convention = cfg.scenes.labels;
  o.apply_axis_alignment = cfg.scenes.apply_axis_alignment;
  o.center_on_floor = cfg.scenes.center_on_floor;
  return o;
}

scene::FloorRefineOptions floor_options(const config::RunConfig& cfg) {
  const auto& f = cfg.floor;
  scene::FloorRefineOptions o;
  o.window_size = f.window_size;
  o.window_stride = f.window_stride;
  o.min_floor_vertices = static_cast<std::size_t>(f.min_floor_vertices);
  o.max_iterations = static_cast<int>(f.max_iterations);
  o.tolerance = f.tolerance;
  o.robust_loss = f.robust_loss;
  o.robust_scale = f.robust_scale;
  o.max_tilt = f.max_tilt;
  o.coarse_alignment = f.coarse_alignment;
  o.blend = f.blend;
  return o;
}

scene::CollisionOptions collision_options(const config::RunConfig& cfg) {
  scene::CollisionOptions o;
  o.voxel_size = cfg.collision.voxel_size;
  o.padding = cfg.collision.padding;
  o.column_fill = cfg.collision.column_fill;
  o.signed_distance = cfg.collision.signed_distance;
  return o;
}

scene::ReceptacleOptions receptacle_options(const config::RunConfig& cfg) {
  const auto& r = cfg.receptacles;
  scene::ReceptacleOptions o;
  o.labels.assign(r.labels.begin(), r.labels.end());
  o.max_tilt = r.max_tilt;
  o.min_area = r.min_area;
  o.min_height = r.min_height;
  o.max_height = r.max_height;
  return o;
}

}  // namespace mogras::dataset
