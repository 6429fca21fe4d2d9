#include "mogras/dataset/stage_options.hpp"

#include <algorithm>
#include <cmath>

#include "mogras/core/angles.hpp"

#include "mogras/config/load.hpp"
#include "mogras/core/error.hpp"
#include "mogras/object/procedural_objects.hpp"

namespace mogras::dataset {

scene::ProceduralOptions procedural_options(const config::RunConfig& cfg) {
  const auto& p = cfg.procedural;
  scene::ProceduralOptions o;
  o.room_x = {p.min_room_size, p.max_room_size};
  o.room_y = {p.min_room_size, p.max_room_size};
  o.floor_spacing = p.floor_resolution;
  o.max_tilt_deg = degrees(p.max_tilt);
  o.wave_amplitude = {0.5 * p.warp_amplitude, 1.5 * p.warp_amplitude};
  o.step_probability = p.step_probability;
  o.noise_sigma = {0.75 * p.noise_sigma, 1.25 * p.noise_sigma};
  o.scan_like = p.scan_like;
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
  o.max_window_growth = f.max_window_growth;
  o.area_weights = f.area_weights;
  o.start_quantile = f.start_quantile;
  o.lower_scale = f.lower_scale;
  o.safeguard = f.safeguard;
  o.safeguard_tolerance = f.safeguard_tolerance;
  o.max_iterations = static_cast<int>(f.max_iterations);
  o.tolerance = f.tolerance;
  const auto loss = scene::robust_loss_from_string(f.robust_loss);
  if (!loss)
    throw ConfigError("[floor] floor refinement option robust_loss = \"" + f.robust_loss +
                      "\": expected \"tukey\" or \"huber\"");
  o.robust_loss = *loss;
  o.robust_scale = f.robust_scale;
  o.max_tilt = f.max_tilt;
  o.coarse_alignment = f.coarse_alignment;
  const auto blend = scene::floor_blend_from_string(f.blend);
  if (!blend)
    throw ConfigError("[floor] floor refinement option blend = \"" + f.blend +
                      "\": expected \"vertical\" or \"rigid\"");
  o.blend = *blend;
  return o;
}

scene::CollisionOptions collision_options(const config::RunConfig& cfg) {
  scene::CollisionOptions o;
  o.voxel_size = cfg.collision.voxel_size;
  o.padding = cfg.collision.padding;
  o.column_fill = cfg.collision.column_fill;
  o.signed_distance = cfg.collision.signed_distance;
  o.unlabelled_obstacles = cfg.collision.unlabelled_obstacles;
  o.unlabelled_floor_band = cfg.collision.unlabelled_floor_band;
  o.unlabelled_max_height = cfg.collision.unlabelled_max_height;
  o.floor_surface.cell_size = cfg.collision.floor_cell;
  o.floor_surface.fill_radius = cfg.collision.floor_fill_radius;
  o.floor_surface.placement = cfg.collision.floor_placement;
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

motion::ClipLibraryOptions clip_library_options(const config::RunConfig& cfg) {
  const auto& c = cfg.clips;
  motion::ClipLibraryOptions o;
  o.seed = static_cast<std::uint64_t>(cfg.run.seed);
  o.procedural_count = static_cast<int>(c.procedural);
  o.amass_files = c.amass;
  o.babel_files = c.babel;
  o.amass_root = c.amass_root;
  o.bvh_files = c.bvh;
  o.bvh.preset = c.bvh_preset;
  o.bvh.up_axis = c.bvh_up_axis;
  o.bvh.unit_scale = c.bvh_unit_scale;
  o.min_duration = c.min_duration;
  o.max_duration = c.max_duration;
  // The procedural walks' durations are drawn inside the accepted range of clip durations.
  // (A reversed range is left to the clip library's validator to refuse.)
  if (c.min_duration <= c.max_duration)
    for (double& d : o.duration) d = std::clamp(d, c.min_duration, c.max_duration);
  return o;
}

motion::AlignmentOptions alignment_options(const config::RunConfig& cfg) {
  const auto& a = cfg.alignment;
  motion::AlignmentOptions o;
  o.min_reach = a.min_reach;
  o.max_reach = a.max_reach;
  o.max_facing_error = a.max_facing_error;
  o.max_penetration = a.max_penetration;
  o.max_inside_fraction = a.max_inside_fraction;
  o.max_sole_deviation = a.max_sole_deviation;
  o.max_floor_step = a.max_floor_step;
  o.floor_smoothing = a.floor_smoothing;
  o.path_clearance = a.path_clearance;
  o.grid_spacing = a.grid_spacing;
  o.heading_step = a.heading_step;
  o.max_alignments = static_cast<int>(a.max_alignments);
  // The pool the kept alignments are spread from holds at least as many as are kept.
  o.pool_size = std::max(o.pool_size, o.max_alignments);
  o.max_per_receptacle = static_cast<int>(a.max_per_receptacle);
  o.min_separation = a.min_separation;
  o.seed = static_cast<std::uint64_t>(cfg.run.seed);
  o.free_space.floor_close_radius = a.floor_close_radius;
  o.free_space.unscanned_floor_radius = a.unscanned_floor_radius;
  o.free_space.unlabelled_floor = a.unlabelled_floor;
  o.free_space.mesh_obstacles = a.mesh_obstacles;
  return o;
}

object::LibraryOptions object_library_options(const config::RunConfig& cfg) {
  const auto& b = cfg.objects;
  object::LibraryOptions o;
  o.max_size = b.max_size;
  o.min_size = b.min_size;
  o.unit_scale = b.unit_scale;
  o.size_policy =
      b.oversize == "rescale" ? object::SizePolicy::rescale : object::SizePolicy::reject;
  o.object.sdf_voxel_size = b.sdf_voxel_size;
  o.up_axis = b.up_axis;
  return o;
}

std::vector<std::string> object_entries(const config::RunConfig& cfg) {
  std::vector<std::string> out;
  for (const auto& name : cfg.objects.builtin) {
    if (name == "all") {
      for (const auto& n : object::builtin_object_names()) out.push_back("builtin:" + n);
    } else {
      out.push_back("builtin:" + name);
    }
  }
  out.insert(out.end(), cfg.objects.files.begin(), cfg.objects.files.end());
  return out;
}

object::PlacementOptions placement_options(const config::RunConfig& cfg) {
  const auto& p = cfg.placement;
  object::PlacementOptions o;
  o.reach_radius = p.reach_radius;
  o.edge_margin = p.edge_margin;
  o.max_candidates = static_cast<int>(p.attempts);
  return o;
}

SplitOptions split_options(const config::RunConfig& cfg) {
  const auto& s = cfg.splits;
  SplitOptions o;
  o.enabled = s.enabled;
  o.scene_weights = {s.train, s.val, s.test};
  o.object_weights = {s.object_train, s.object_val, s.object_test};
  o.seed = static_cast<std::uint64_t>(s.seed < 0 ? cfg.run.seed : s.seed);
  o.lists = {s.train_list, s.val_list, s.test_list};
  return o;
}

grasp::SynthesisOptions synthesis_options(const config::RunConfig& cfg) {
  const auto& g = cfg.grasp;
  grasp::SynthesisOptions o;
  o.solver.backend = grasp::solver_backend_from_string(g.solver);
  o.solve.lm.max_iterations = static_cast<int>(g.max_iterations);
  o.solver.max_iterations = static_cast<int>(g.max_iterations);
  o.lean = g.lean;
  o.crouch = g.crouch;
  o.top_down = g.top_down;
  o.approach_offsets = {0.0};
  if (g.approach_spread != 0) {  // (a NaN reaches the stage's validator)
    o.approach_offsets.push_back(-g.approach_spread);
    o.approach_offsets.push_back(g.approach_spread);
  }
  o.contact_check = g.contact_check;
  o.limits.max_scene_penetration = g.max_scene_penetration;
  o.limits.max_floor_penetration = g.max_floor_penetration;
  o.limits.max_feet_height = g.max_feet_height;
  o.limits.max_floor_depth = g.max_floor_depth;
  o.limits.min_fingertips = static_cast<int>(g.min_fingertips);
  o.limits.max_hand_depth = g.max_hand_depth;
  o.grasp.scene_margin = g.scene_margin;
  return o;
}

ApproachOptions approach_options(const config::RunConfig& cfg) {
  ApproachOptions o;
  o.seed = static_cast<std::uint64_t>(cfg.run.seed);
  o.max_receptacles = cfg.alignment.max_receptacles;
  o.max_receptacle_height = cfg.alignment.max_receptacle_height;
  o.clips_per_receptacle = cfg.clips.per_receptacle;
  o.max_per_receptacle = cfg.alignment.max_per_receptacle;
  o.objects_per_approach = cfg.placement.objects_per_approach;
  o.grasp = cfg.grasp.enabled;
  o.alignment = alignment_options(cfg);
  o.placement = placement_options(cfg);
  o.synthesis = synthesis_options(cfg);
  o.sequences = cfg.sequences.enabled;
  o.per_scene = cfg.sequences.per_scene;
  o.sequence = sequence_options(cfg);
  o.augmentation = augmentation_options(cfg);
  return o;
}

motion::AugmentationOptions augmentation_options(const config::RunConfig& cfg) {
  const auto& a = cfg.augmentation;
  motion::AugmentationOptions o;
  o.enabled = a.enabled;
  o.samples = a.samples;
  o.radius = a.radius;
  o.keep = a.keep;
  o.height_band = a.height_band;
  o.min_floor_height = a.min_floor_height;
  o.max_floor_height = a.max_floor_height;
  o.require_floor = a.require_floor;
  o.cuboid = {a.cuboid_x, a.cuboid_y};
  o.floor_clearance = a.floor_clearance;
  o.head_room = a.head_room;
  o.verify = a.verify;
  return o;
}

SequenceOptions sequence_options(const config::RunConfig& cfg) {
  SequenceOptions o;
  const auto& s = cfg.sequences;
  const auto& q = cfg.quality;
  o.infill.speed = s.speed;
  o.infill.min_duration = s.min_duration;
  o.infill.max_duration = s.max_duration;
  o.infill.max_turn = s.max_turn;
  o.infill.max_trim = s.max_trim;
  o.infill.max_travel = s.max_travel;
  o.infill.hand_delay = s.hand_delay;
  o.infill.max_swing_speed = s.max_swing_speed;
  o.infill.arm_lead = s.arm_lead;
  o.contacts.object_band = s.object_contact_band;
  o.contacts.floor_band = s.floor_contact_band;
  o.grasp_hold = s.grasp_hold;
  o.floor_smoothing = cfg.alignment.floor_smoothing;
  o.max_repairs = static_cast<std::int32_t>(s.max_repairs);
  o.other_candidates = s.other_candidates;
  o.require_grasp_success = q.require_grasp_success;
  o.limits.max_scene_depth = q.max_scene_depth;
  o.limits.max_inside_fraction = q.max_inside_fraction;
  o.limits.max_object_depth = q.max_object_depth;
  o.limits.max_floor_penetration = q.max_floor_penetration;
  o.limits.max_sole_gap = q.max_sole_gap;
  o.limits.max_floating_frames = static_cast<std::int32_t>(q.max_floating_frames);
  o.limits.max_skating = q.max_skating;
  o.limits.max_velocity_jump = q.max_velocity_jump;
  o.quality.float_height = q.float_height;
  o.quality.contact_height = q.contact_height;
  return o;
}

namespace {

/// Runs one stage's validator; a refusal names the configuration section it came from.
template <class Options>
void check_section(const char* section, const Options& options) {
  try {
    validate(options);
  } catch (const ConfigError& e) {
    throw ConfigError(std::string("[") + section + "] " + e.what());
  }
}

}  // namespace

void validate_stage_options(const config::RunConfig& cfg) {
  check_section("procedural", procedural_options(cfg));
  check_section("scenes", scannet_options(cfg));
  check_section("floor", floor_options(cfg));
  check_section("collision", collision_options(cfg));
  check_section("receptacles", receptacle_options(cfg));
  check_section("clips", clip_library_options(cfg));
  check_section("alignment", alignment_options(cfg));
  check_section("objects", object_library_options(cfg));
  {
    // The quality keys first, so that a refusal names [quality]; then the sequence stage.
    const SequenceOptions so = sequence_options(cfg);
    check_section("quality", so.limits);
    check_section("quality", so.quality);
    check_section("sequences", so);
  }
  check_section("placement", placement_options(cfg));
  check_section("grasp", synthesis_options(cfg));
  check_section("splits", split_options(cfg));
  check_section("augmentation", augmentation_options(cfg));
}

config::RunConfig load_run_config(const parallel::Comm& comm, const std::filesystem::path& path,
                                  const std::vector<std::string>& overrides) {
  auto cfg = config::load_config_collective(comm, path, overrides);
  validate_stage_options(cfg);
  return cfg;
}

}  // namespace mogras::dataset
