#include "mogras/dataset/scene_stage.hpp"

#include <omp.h>

#include <algorithm>

#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/dataset/approach_stage.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/floor_refine.hpp"
#include "mogras/scene/receptacles.hpp"
#include "mogras/scene/scannet.hpp"

namespace mogras::dataset {

namespace {

/// Thrown (and caught below) when a scene is usable as data but not for the pipeline.
struct SceneRejected : Error {
  using Error::Error;
};

CollisionSummary summarize(const scene::CollisionFields& f) {
  CollisionSummary c;
  const auto& g = f.occupancy;
  c.voxel_size = g.voxel_size();
  for (int k = 0; k < 3; ++k) {
    c.origin[k] = g.origin()[k];
    c.dims[k] = g.dims()[k];
  }
  c.occupied_voxels = static_cast<std::int64_t>(f.occupied_voxels);
  c.occupied_fraction = f.occupied_fraction;
  if (!f.sdf.empty()) {
    const auto v = f.sdf.values();
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    c.sdf_min = *lo;
    c.sdf_max = *hi;
  }
  return c;
}

void record_floor(const scene::FloorRefineResult& fr, SceneResult& r) {
  auto& f = r.floor;
  f.applied = 1;
  f.coarse_applied = fr.coarse_applied ? 1 : 0;
  f.grid_nx = fr.grid_nx;
  f.grid_ny = fr.grid_ny;
  f.interpolated_windows = static_cast<std::int64_t>(fr.interpolated_windows);
  f.coarse_tilt = fr.coarse_tilt;
  f.coarse_offset = fr.coarse_offset;
  f.after_vertices = static_cast<std::int64_t>(fr.after.n);
  f.after_z_mean = fr.after.mean_z;
  f.after_z_std = fr.after.std_z;
  f.after_abs_z_mean = fr.after.mean_abs_z;
  f.point_iterations = static_cast<std::int64_t>(fr.point_iterations);
  r.floor_windows.clear();
  for (const auto& w : fr.windows) {
    FloorWindowRow row;
    row.center = {w.center.x(), w.center.y()};
    row.half_size = w.half_size;
    row.floor_vertices = static_cast<std::int64_t>(w.floor_vertices);
    row.tz = w.tz;
    row.rx = w.rx;
    row.ry = w.ry;
    row.iterations = w.iterations;
    row.converged = w.converged ? 1 : 0;
    row.interpolated = w.interpolated ? 1 : 0;
    row.rms_before = w.rms_before;
    row.rms_after = w.rms_after;
    row.inlier_fraction = w.inlier_fraction;
    r.floor_windows.push_back(row);
  }
}

}  // namespace

SceneResult process_scene(const SceneRef& ref, const config::RunConfig& cfg, int rank,
                          const RunResources* resources) {
  log::SceneScope scope(ref.id);
  SceneResult r;
  r.index = static_cast<std::int64_t>(ref.index);
  r.id = ref.id;
  r.source = ref.location;
  r.split = ref.split;
  r.times.rank = rank;
  r.times.threads = omp_get_max_threads();
  Stopwatch total;
  std::string stage = "load";
  try {
    Stopwatch t;
    scene::Scene s = load_scene(ref, cfg);
    s.mesh.validate(ref.location);
    MOGRAS_CHECK(s.labels.size() == s.mesh.num_vertices(),
                 "label count " << s.labels.size() << " differs from vertex count "
                                << s.mesh.num_vertices());
    r.summary = summarize_scene(s);
    r.times.load = t.seconds();
    if (s.invalid_label_count > 0)
      log::warn(s.invalid_label_count,
                " vertices carry label ids outside NYU40 0..40 "
                "(treated as unlabeled)");
    stage = "validate";
    if (r.summary.floor_vertices == 0)
      throw SceneRejected("no floor vertices (NYU40 labels 2 floor, 20 floor mat)");
    if (r.summary.num_faces == 0) throw SceneRejected("mesh has no faces");

    if (cfg.floor.enabled) {
      stage = "floor";
      t.reset();
      const auto fr = scene::refine_floor(s, floor_options(cfg));
      if (!fr.applied) throw SceneRejected("floor refinement: " + fr.skip_reason);
      record_floor(fr, r);
      // The stored warp described the scene as loaded; the refined scene no longer has it.
      s.floor_truth.reset();
      r.times.floor = t.seconds();
    }

    stage = "collision";
    t.reset();
    const auto fields = scene::build_collision_fields(s, collision_options(cfg));
    r.collision = summarize(fields);
    r.times.collision = t.seconds();

    stage = "receptacles";
    t.reset();
    const auto receptacles = scene::extract_receptacles(s, receptacle_options(cfg));
    for (const auto& rc : receptacles) {
      ReceptacleRow row;
      row.instance = rc.instance;
      row.label = rc.label;
      row.height = rc.height;
      row.area = rc.area;
      for (int k = 0; k < 3; ++k) {
        row.centroid[k] = rc.centroid[k];
        row.bbox_min[k] = rc.bounds.lo[k];
        row.bbox_max[k] = rc.bounds.hi[k];
      }
      r.receptacles.push_back(row);
    }
    r.times.receptacles = t.seconds();

    if (resources != nullptr && approaches_enabled(cfg)) {
      stage = "approaches";
      run_approach_stage(s, fields, receptacles, *resources, approach_options(cfg), r);
    }

    if (!cfg.scenes.export_dir.empty()) {
      stage = "export";
      scene::write_scannet_scene(s, cfg.scenes.export_dir);
    }
  } catch (const std::exception& e) {
    if (cfg.run.on_error == "stop")
      throw Error("scene " + ref.id + " (" + stage + "): " + e.what());
    const std::string reason = dynamic_cast<const Error*>(&e) != nullptr
                                   ? std::string(e.what())
                                   : "scene " + ref.id + ": " + describe_exception(e);
    log::warn("skipped at stage '", stage, "': ", reason);
    r.skipped = true;
    r.skip_stage = stage;
    r.skip_reason = reason;
    r.receptacles.clear();
    r.floor_windows.clear();
    r.approaches.clear();
    r.approach_frames.clear();
    r.grasps.clear();
    r.grasp_contacts.clear();
    r.augmentations.clear();
    r.augmentation_points.clear();
    r.alignment = {};
  }
  r.times.total = total.seconds();
  return r;
}

}  // namespace mogras::dataset
