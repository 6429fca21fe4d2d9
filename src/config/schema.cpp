#include "mogras/config/schema.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <limits>
#include <sstream>

#include "mogras/core/angles.hpp"

namespace mogras::config {

namespace {

template <class T>
constexpr ValueType type_of() {
  if constexpr (std::is_same_v<T, bool>) return ValueType::boolean;
  if constexpr (std::is_same_v<T, std::int64_t>) return ValueType::integer;
  if constexpr (std::is_same_v<T, double>) return ValueType::real;
  if constexpr (std::is_same_v<T, std::string>) return ValueType::string;
  if constexpr (std::is_same_v<T, std::vector<std::int64_t>>) return ValueType::integer_list;
  if constexpr (std::is_same_v<T, std::vector<std::string>>) return ValueType::string_list;
}

struct Range {
  std::optional<double> min, max;
};

template <class S, class T>
KeySpec key_spec(std::string key, S RunConfig::*section, T S::*member, std::string doc,
                 std::string unit = {}, Range range = {}, std::vector<std::string> choices = {}) {
  KeySpec k;
  k.key = std::move(key);
  k.type = type_of<T>();
  k.doc = std::move(doc);
  k.unit = std::move(unit);
  k.min = range.min;
  k.max = range.max;
  k.choices = std::move(choices);
  k.get = [section, member](const RunConfig& c) -> Value { return Value((c.*section).*member); };
  k.set = [section, member](RunConfig& c, const Value& v) {
    (c.*section).*member = std::get<T>(v);
  };
  return k;
}

std::vector<KeySpec> make_schema() {
  using C = RunConfig;
  return {
      // [run]
      key_spec("run.seed", &C::run, &C::Run::seed,
               "Root seed of every random stream (streams are keyed by seed and scene/clip ids, "
               "never by rank or thread).",
               "", {0.0, 9.0e18}),
      key_spec("run.output", &C::run, &C::Run::output,
               "HDF5 file written by the run (relative paths are relative to the working "
               "directory). Written under a temporary name and renamed on success."),
      key_spec(
          "run.on_error", &C::run, &C::Run::on_error,
          "What to do with a scene that cannot be processed: `skip` records it with its reason "
          "in /skipped, `stop` ends the run with the error.",
          "", {}, {"skip", "stop"}),
      key_spec("run.overwrite", &C::run, &C::Run::overwrite,
               "Replace an existing output file when the run succeeds; if false, an existing file "
               "is an error before any work starts."),
      key_spec("run.allow_empty", &C::run, &C::Run::allow_empty,
               "Write the output even if every scene was skipped. false: such a run writes "
               "nothing (an existing output is kept) and exits with status 3."),
      key_spec("run.progress_interval", &C::run, &C::Run::progress_interval,
               "Seconds between progress lines (scenes done / total, rate, ETA) printed by rank 0; "
               "0: a line whenever the count changes.",
               "s", {0.0, 86400.0}),
      key_spec("run.checkpoint", &C::run, &C::Run::checkpoint,
               "Commit every finished scene durably (written, fsync'd, self-checking) to the "
               "checkpoint folder `<output>.checkpoint/`, so that an interrupted run (a signal, "
               "a time limit, a crash, kill -9) continues where it stopped instead of starting "
               "over (docs/checkpoint.md). The folder is removed when the output is written. "
               "false: finished scenes wait in a temporary store (or in memory, "
               "output.store_results = false) and an interrupted run starts over."),
      key_spec("run.restart", &C::run, &C::Run::restart,
               "What to do with an existing checkpoint (run.checkpoint): `auto` continues from "
               "it when it was made by the same configuration and mogras build (and refuses "
               "one of another), else starts a new one; `require` (`mogras run --restart`) is "
               "auto but fails when there is none; `never` (`--fresh`) discards it and starts "
               "over.",
               "", {}, {"auto", "require", "never"}),
      key_spec("run.shard", &C::run, &C::Run::shard,
               "`I/N` (0 <= I < N): compute only shard I of N of the scenes and write them to "
               "the shard file `<output>.shard-I-of-N` instead of the dataset; `mogras merge "
               "OUTPUT SHARD...` then writes the dataset of a single run from the N shard files "
               "(docs/cluster.md, job arrays). Empty: the whole run."),
      key_spec("run.report", &C::run, &C::Run::report,
               "At the end of the run (and of `mogras merge`) write the run report, a "
               "self-contained HTML page next to the output (`output/run.h5` -> "
               "`output/run.report.html`): statistics, drop reasons, quality histograms, time "
               "per stage and rank, previews (docs/pictures.md). A report that cannot be "
               "written is a warning, not a failure. `mogras report OUTPUT` writes one later."),
      key_spec("run.report_previews", &C::run, &C::Run::report_previews,
               "Rendered previews in the run report (a sequence strip, then grasps); each "
               "rebuilds its scene, about a second or two.",
               "", {0.0, 12.0}),
      // [scenes]
      key_spec("scenes.source", &C::scenes, &C::Scenes::source,
               "Where scenes come from: `procedural` (built-in rooms, no downloads) or `scannet` "
               "(a folder in the ScanNet v2 layout).",
               "", {}, {"procedural", "scannet"}),
      key_spec("scenes.count", &C::scenes, &C::Scenes::count,
               "Number of procedural rooms to generate (procedural source only).", "",
               {1.0, 1.0e6}),
      key_spec(
          "scenes.root", &C::scenes, &C::Scenes::root,
          "ScanNet root folder holding `scene*/scene*_vh_clean_2.labels.ply` (scannet source)."),
      key_spec(
          "scenes.list", &C::scenes, &C::Scenes::list,
          "Optional file of scene ids (one per line, `#` comments) restricting the scenes used."),
      key_spec(
          "scenes.labels", &C::scenes, &C::Scenes::labels,
          "Label convention of the `label` vertex property: `nyu40` (ScanNet v2) or "
          "`tsv:<path>` to map ScanNet ids through scannetv2-labels.combined.tsv (v1 releases).",
          "", {}, {"nyu40", "tsv:"}),
      key_spec("scenes.apply_axis_alignment", &C::scenes, &C::Scenes::apply_axis_alignment,
               "Apply the axisAlignment matrix of `<id>.txt` (HUMANISE does not)."),
      key_spec(
          "scenes.center_on_floor", &C::scenes, &C::Scenes::center_on_floor,
          "Translate each scene by minus the mean of its floor vertices (HUMANISE's convention)."),
      key_spec("scenes.max_scenes", &C::scenes, &C::Scenes::max_scenes,
               "Use at most this many scenes, the first in sorted id order (0 = all).", "",
               {0.0, 1.0e9}),
      key_spec("scenes.export_dir", &C::scenes, &C::Scenes::export_dir,
               "If set, every loaded scene is also written there in the ScanNet v2 layout."),
      // [procedural]
      key_spec("procedural.min_room_size", &C::procedural, &C::Procedural::min_room_size,
               "Lower bound of a procedural room's side length.", "m", {2.5, 50.0}),
      key_spec("procedural.max_room_size", &C::procedural, &C::Procedural::max_room_size,
               "Upper bound of a procedural room's side length.", "m", {2.5, 50.0}),
      key_spec("procedural.warp_amplitude", &C::procedural, &C::Procedural::warp_amplitude,
               "Amplitude scale of the smooth low-frequency floor warp.", "m", {0.0, 0.5}),
      key_spec("procedural.max_tilt", &C::procedural, &C::Procedural::max_tilt,
               "Upper bound of the floor tilt.", "rad", {0.0, 0.5}),
      key_spec("procedural.step_probability", &C::procedural, &C::Procedural::step_probability,
               "Probability that a room's floor has a step or ramp.", "", {0.0, 1.0}),
      key_spec("procedural.noise_sigma", &C::procedural, &C::Procedural::noise_sigma,
               "Standard deviation of the sensor noise added to vertex z.", "m", {0.0, 0.1}),
      key_spec("procedural.floor_resolution", &C::procedural, &C::Procedural::floor_resolution,
               "Spacing of the floor tessellation (floor vertices for floor refinement).", "m",
               {0.01, 1.0}),
      key_spec("procedural.scan_like", &C::procedural, &C::Procedural::scan_like,
               "Rooms with the defects of real ScanNet v2 scans (docs/scenes.md): a decimated "
               "floor (8 cm grid, ~160 vertices per m^2), unscanned floor under furniture, at "
               "the door and along a wall, 22 % of the vertices unlabelled in patches, "
               "floor-labelled clutter and furniture bottoms up to 0.3 m, and partial scans "
               "(a vertical cut). false: the clean rooms."),
      // [floor]
      key_spec("floor.enabled", &C::floor, &C::Floor::enabled,
               "Refine the floor (windowed piecewise-rigid ICP, paper section 3.2) before the "
               "collision fields and receptacles are computed."),
      key_spec("floor.window_size", &C::floor, &C::Floor::window_size,
               "Side of the square sliding windows; must not be smaller than floor.window_stride.",
               "m", {0.1, 100.0}),
      key_spec("floor.window_stride", &C::floor, &C::Floor::window_stride,
               "Largest spacing of the window centres (windows overlap when stride < size).", "m",
               {0.05, 100.0}),
      key_spec("floor.min_floor_vertices", &C::floor, &C::Floor::min_floor_vertices,
               "Floor vertices a window needs to be fitted; a window with fewer grows (up to "
               "floor.max_window_growth), then it is interpolated from its neighbours.",
               "", {3.0, 1.0e9}),
      key_spec("floor.max_window_growth", &C::floor, &C::Floor::max_window_growth,
               "A window with fewer than floor.min_floor_vertices grows about its centre (x 1.25 "
               "per step) up to this factor of floor.window_size: decimated scans carry flat "
               "floor with 100-300 vertices per m^2 (1: fixed windows).",
               "", {1.0, 10.0}),
      key_spec("floor.area_weights", &C::floor, &C::Floor::area_weights,
               "Weight each floor vertex by a third of the horizontal area of its faces, so the "
               "many small or vertical faces of clutter, furniture edges and wall junctions do "
               "not outvote the few large triangles of a decimated floor (vertices without "
               "horizontal area are not fitted). false: every floor vertex counts once."),
      key_spec("floor.start_quantile", &C::floor, &C::Floor::start_quantile,
               "Each window fit starts at this weighted quantile of its floor heights (0.5: "
               "the median); floor-labelled clutter, rugs and furniture bottoms lie above the "
               "floor, never below it.",
               "", {0.01, 0.99}),
      key_spec("floor.lower_scale", &C::floor, &C::Floor::lower_scale,
               "Take the robust sigma of a window from its residuals below the plane (floor "
               "noise only) instead of the MAD of all residuals (clutter above inflates it)."),
      key_spec("floor.safeguard", &C::floor, &C::Floor::safeguard,
               "Never worse than before: a window region whose floor level (its lowest "
               "substantial surface) ends farther from z = 0 than it started has its window "
               "interpolated, then left uncorrected, until no region is worse."),
      key_spec("floor.safeguard_tolerance", &C::floor, &C::Floor::safeguard_tolerance,
               "How much farther from z = 0 a region's floor level may end before the safeguard "
               "acts.",
               "m", {0.0, 1.0}),
      key_spec("floor.max_iterations", &C::floor, &C::Floor::max_iterations,
               "ICP iterations per window (each a 3x3 robust least-squares solve).", "",
               {1.0, 1000.0}),
      key_spec("floor.tolerance", &C::floor, &C::Floor::tolerance,
               "A window has converged when every parameter changes by less than this "
               "(m for t_z, rad for R_x, R_y).",
               "", {1e-12, 1e-1}),
      key_spec("floor.robust_loss", &C::floor, &C::Floor::robust_loss,
               "Robust weights of the ICP residuals.", "", {}, {"tukey", "huber"}),
      key_spec("floor.robust_scale", &C::floor, &C::Floor::robust_scale,
               "Loss constant in units of the robust sigma 1.4826 MAD (Tukey 4.685, Huber "
               "1.345 for 95% efficiency).",
               "", {0.5, 50.0}),
      key_spec("floor.max_tilt", &C::floor, &C::Floor::max_tilt,
               "A window fitted more tilted than this is treated as a failed fit and "
               "interpolated.",
               "rad", {0.001, 1.4}),
      key_spec("floor.coarse_alignment", &C::floor, &C::Floor::coarse_alignment,
               "First fit one robust plane to all floor vertices and apply it rigidly (scans "
               "without axis alignment can be a metre off and tilted by degrees)."),
      key_spec("floor.blend", &C::floor, &C::Floor::blend,
               "How window transforms are applied between window centres: `vertical` applies "
               "the partition-of-unity blend of the windows' floor-height corrections; `rigid` "
               "blends the 3-DOF twists and moves every vertex by the blended rigid motion.",
               "", {}, {"vertical", "rigid"}),
      // [body]
      key_spec("body.model", &C::body, &C::Body::model,
               "Body model in SMPL-X's .npz layout (e.g. SMPLX_NEUTRAL.npz); empty uses the "
               "built-in SMPL-X-compatible body (`mogras make-body` writes it as a file)."),
      // [collision]
      key_spec("collision.voxel_size", &C::collision, &C::Collision::voxel_size,
               "Edge length of the occupancy voxels.", "m", {0.002, 0.5}),
      key_spec("collision.padding", &C::collision, &C::Collision::padding,
               "Margin added around the scene's bounding box by the voxel grid.", "m", {0.0, 2.0}),
      key_spec("collision.column_fill", &C::collision, &C::Collision::column_fill,
               "Mark every voxel below an occupied voxel as occupied (space under a table top is "
               "unreachable, as in the paper's penetration loss)."),
      key_spec("collision.signed_distance", &C::collision, &C::Collision::signed_distance,
               "Compute the exact Euclidean signed distance field from the occupancy."),
      key_spec("collision.unlabelled_obstacles", &C::collision, &C::Collision::unlabelled_obstacles,
               "Unlabelled vertices (label 0, a fifth of a ScanNet scan) count as solid, so an "
               "unlabelled part of a chair or table is an obstacle; faces at floor level (below "
               "collision.unlabelled_floor_band, |n_z| >= 0.5) stay walkable, faces above "
               "collision.unlabelled_max_height are ignored. false: only labelled obstacles."),
      key_spec("collision.unlabelled_floor_band", &C::collision,
               &C::Collision::unlabelled_floor_band,
               "Unlabelled near-horizontal faces with every vertex at most this high are floor "
               "(patches, rugs, cables), not obstacles.",
               "m", {0.0, 0.5}),
      key_spec("collision.unlabelled_max_height", &C::collision,
               &C::Collision::unlabelled_max_height,
               "Unlabelled faces with every vertex above this height are not obstacles (an "
               "unlabelled patch of ceiling would fill its whole column down to the floor).",
               "m", {0.1, 100.0}),
      key_spec("collision.floor_cell", &C::collision, &C::Collision::floor_cell,
               "Sample spacing of the floor surface, the height map of the floor-labelled faces "
               "that feet rest on (docs/scenes.md, \"Floor surface\").",
               "m", {0.005, 0.5}),
      key_spec("collision.floor_fill_radius", &C::collision, &C::Collision::floor_fill_radius,
               "Holes of the floor surface are filled from measured samples up to this distance; "
               "farther samples are unknown and read as the plane z = 0.",
               "m", {0.0, 10.0}),
      key_spec("collision.floor_placement", &C::collision, &C::Collision::floor_placement,
               "Grasps, walks and infills rest on the floor surface; false places them on the "
               "plane z = 0 as before (an ablation: the metrics still use the surface)."),
      // [receptacles]
      key_spec("receptacles.labels", &C::receptacles, &C::Receptacles::labels,
               "NYU40 ids whose upward-facing surfaces can hold a small object (table 7, counter "
               "12, desk 14, shelves 15, dresser 17, nightstand 32, cabinet 3 top only).",
               "", {0.0, 40.0}),
      key_spec("receptacles.max_tilt", &C::receptacles, &C::Receptacles::max_tilt,
               "Largest angle between a receptacle face's normal and +Z.", "rad", {0.0, 1.5}),
      key_spec("receptacles.min_area", &C::receptacles, &C::Receptacles::min_area,
               "Smallest receptacle surface patch kept.", "m^2", {0.0, 100.0}),
      key_spec("receptacles.min_height", &C::receptacles, &C::Receptacles::min_height,
               "Lowest receptacle surface height above the floor.", "m", {0.0, 5.0}),
      key_spec("receptacles.max_height", &C::receptacles, &C::Receptacles::max_height,
               "Highest receptacle surface height above the floor.", "m", {0.0, 5.0}),
      // [clips]
      key_spec("clips.procedural", &C::clips, &C::Clips::procedural,
               "Built-in procedural walks in the clip library (speed, step length, arm swing, "
               "turning rate and duration drawn from the run seed; docs/motion.md).",
               "", {0.0, 1.0e5}),
      key_spec("clips.amass", &C::clips, &C::Clips::amass,
               "AMASS clips (`*_poses.npz` SMPL+H or `*_stageii.npz` SMPL-X), resampled to 30 "
               "fps; clips longer than clips.max_duration keep their last seconds."),
      key_spec("clips.babel", &C::clips, &C::Clips::babel,
               "BABEL annotation files (.json); their walk segments are cut from the AMASS clips "
               "under clips.amass_root."),
      key_spec("clips.amass_root", &C::clips, &C::Clips::amass_root,
               "Folder that BABEL's `feat_p` paths are relative to."),
      key_spec("clips.bvh", &C::clips, &C::Clips::bvh,
               "BVH files of any skeleton, retargeted onto the body model frame by frame."),
      key_spec(
          "clips.bvh_preset", &C::clips, &C::Clips::bvh_preset,
          "Joint map of the BVH skeleton: a name convention - `cmu`, `mixamo` (also "
          "`static_root`), `humanik` (MotionBuilder), `upperleg` (`UpperLeg_L` style), "
          "`smplx` - or `topology` (from the skeleton's shape and rest pose), or `auto` (the "
          "best name preset, else the topology map; one line says which; "
          "docs/motion-bvh.md).",
          "", {},
          {"auto", "cmu", "mixamo", "static_root", "humanik", "upperleg", "smplx", "topology"}),
      key_spec("clips.bvh_up_axis", &C::clips, &C::Clips::bvh_up_axis,
               "Up axis of the BVH files; `auto` detects it from the rest pose (with a warning).",
               "", {}, {"auto", "y", "z"}),
      key_spec("clips.bvh_unit_scale", &C::clips, &C::Clips::bvh_unit_scale,
               "Metres per BVH unit; 0 detects it from the rest pose height (with a warning).", "m",
               {0.0, 100.0}),
      key_spec("clips.min_duration", &C::clips, &C::Clips::min_duration,
               "Shortest walking clip used (BABEL segments and files shorter are dropped).", "s",
               {0.1, 60.0}),
      key_spec("clips.max_duration", &C::clips, &C::Clips::max_duration,
               "Longest walking clip; longer clips keep their last max_duration seconds (the "
               "walk's end is what stands at the receptacle).",
               "s", {0.1, 60.0}),
      key_spec("clips.per_receptacle", &C::clips, &C::Clips::per_receptacle,
               "Clips tried per receptacle, drawn without replacement from the library by a "
               "stream keyed by (seed, scene id, receptacle).",
               "", {1.0, 1.0e4}),
      // [alignment]
      key_spec("alignment.enabled", &C::alignment, &C::Alignment::enabled,
               "Align walking clips to every scene and place objects (the approach stage; needs "
               "collision.signed_distance). Off: scenes stop after the receptacles."),
      key_spec("alignment.min_reach", &C::alignment, &C::Alignment::min_reach,
               "Smallest distance in the plane from the receptacle's surface edge to the last "
               "frame's pelvis.",
               "m", {0.0, 5.0}),
      key_spec("alignment.max_reach", &C::alignment, &C::Alignment::max_reach,
               "Largest distance in the plane from the receptacle's surface edge to the last "
               "frame's pelvis.",
               "m", {0.0, 5.0}),
      key_spec("alignment.max_facing_error", &C::alignment, &C::Alignment::max_facing_error,
               "Largest angle between the last frame's forward direction and the direction to "
               "the target point (the receptacle point nearest the pelvis).",
               "rad", {0.0, kPi}),
      key_spec("alignment.max_penetration", &C::alignment, &C::Alignment::max_penetration,
               "Deepest body vertex allowed inside the scene's collision field in any frame.", "m",
               {0.0, 1.0}),
      key_spec("alignment.max_inside_fraction", &C::alignment, &C::Alignment::max_inside_fraction,
               "Fraction of body vertices in occupied voxels that no frame may reach.", "1",
               {0.0001, 1.0}),
      key_spec("alignment.max_sole_deviation", &C::alignment, &C::Alignment::max_sole_deviation,
               "Largest distance between the lowest sole vertex of a frame and the floor surface.",
               "m", {0.0, 1.0}),
      key_spec("alignment.max_floor_step", &C::alignment, &C::Alignment::max_floor_step,
               "Largest height a planted foot may end above the floor surface after the walk's "
               "per-frame floor correction (a foot over a step such as floor-labelled clutter "
               "rejects the candidate).",
               "m", {0.0, 1.0}),
      key_spec("alignment.floor_smoothing", &C::alignment, &C::Alignment::floor_smoothing,
               "Half-width of the smoothing of the walk's per-frame floor correction and of the "
               "infill's settling on the floor surface (0: none).",
               "s", {0.0, 1.0}),
      key_spec("alignment.path_clearance", &C::alignment, &C::Alignment::path_clearance,
               "Clearance of the pelvis path from furniture and the room's boundary on the "
               "free-space map.",
               "m", {0.0, 2.0}),
      key_spec("alignment.grid_spacing", &C::alignment, &C::Alignment::grid_spacing,
               "Spacing of the candidate end positions (HUMANISE: 0.1 m).", "m", {0.01, 1.0}),
      key_spec("alignment.heading_step", &C::alignment, &C::Alignment::heading_step,
               "Spacing of the candidate headings (HUMANISE: 36 headings).", "rad", {0.005, 1.6}),
      key_spec("alignment.max_alignments", &C::alignment, &C::Alignment::max_alignments,
               "Alignments kept per (receptacle, clip), spread out by farthest-point selection.",
               "", {1.0, 100.0}),
      key_spec("alignment.max_per_receptacle", &C::alignment, &C::Alignment::max_per_receptacle,
               "Alignments kept per receptacle over all its clips (0 = no limit).", "",
               {0.0, 1000.0}),
      key_spec("alignment.min_separation", &C::alignment, &C::Alignment::min_separation,
               "Smallest separation of two kept alignments (end positions, headings weighted "
               "0.5 m per rad).",
               "m", {0.0, 10.0}),
      key_spec("alignment.max_receptacle_height", &C::alignment,
               &C::Alignment::max_receptacle_height,
               "Receptacles higher than this above the floor get no approach (objects on top of "
               "tall furniture are out of a standing adult's grasp; in the demo rooms 94 % of "
               "grasps up to 1.5 m succeed, 85 % up to 2 m).",
               "m", {0.0, 5.0}),
      key_spec("alignment.max_receptacles", &C::alignment, &C::Alignment::max_receptacles,
               "Receptacles used per scene, in output order (0 = all).", "", {0.0, 1.0e5}),
      key_spec("alignment.floor_close_radius", &C::alignment, &C::Alignment::floor_close_radius,
               "Free-space map: floor holes up to about twice this radius are closed "
               "(morphological closing; 0 = off).",
               "m", {0.0, 2.0}),
      key_spec("alignment.unscanned_floor_radius", &C::alignment,
               &C::Alignment::unscanned_floor_radius,
               "Free-space map: unscanned floor within this distance of scanned floor is "
               "walkable (holes at doors, along walls, at the scan's edge); larger unscanned "
               "regions stay unwalkable beyond this rim (0 = off).",
               "m", {0.0, 2.0}),
      key_spec("alignment.unlabelled_floor", &C::alignment, &C::Alignment::unlabelled_floor,
               "Free-space map: flat faces at floor level whose vertices are mostly floor or "
               "unlabelled (0) are walkable floor (floor heights still come from floor-labelled "
               "faces only)."),
      key_spec("alignment.mesh_obstacles", &C::alignment, &C::Alignment::mesh_obstacles,
               "Free-space map: every face that is not floor blocks the cells under its part "
               "between ankle and head height, whatever its label (unlabelled furniture, "
               "floor-labelled clutter), in addition to the occupied voxels."),
      // [objects]
      key_spec("objects.builtin", &C::objects, &C::Objects::builtin,
               "Built-in procedural objects in the library (names in docs/objects.md), or "
               "[\"all\"]; [] for none."),
      key_spec("objects.files", &C::objects, &C::Objects::files,
               "Object meshes (PLY or OBJ, metres, +Z up) added to the library."),
      key_spec("objects.max_size", &C::objects, &C::Objects::max_size,
               "Largest bounding-box diagonal of an object; larger meshes follow objects.oversize.",
               "m", {0.02, 2.0}),
      key_spec("objects.min_size", &C::objects, &C::Objects::min_size,
               "Smallest bounding-box diagonal of an object (after objects.unit_scale); smaller "
               "meshes are refused with their size (is the mesh in metres?).",
               "m", {0.0, 1.0}),
      key_spec("objects.unit_scale", &C::objects, &C::Objects::unit_scale,
               "Multiplies the coordinates of every file in objects.files, e.g. 0.001 for meshes "
               "in millimetres, 0.01 in centimetres (the size errors suggest it).",
               "", {1.0e-6, 1.0e6}),
      key_spec("objects.oversize", &C::objects, &C::Objects::oversize,
               "Meshes larger than objects.max_size: `reject` (an error naming the file and the "
               "size) or `rescale` (uniformly scaled down to max_size).",
               "", {}, {"reject", "rescale"}),
      key_spec("objects.up_axis", &C::objects, &C::Objects::up_axis,
               "The mesh axis that points up at rest, for every file in objects.files: `auto` "
               "detects it (the most stable of the six axis-aligned rests; a warning names the "
               "file when it is not +z), or one of +z, -z, +y, -y, +x, -x (z, y, x: the + axes). "
               "The Stanford bunny is +y, YCB meshes are +z.",
               "", {}, {"auto", "+z", "-z", "+y", "-y", "+x", "-x", "z", "y", "x"}),
      key_spec("objects.sdf_voxel_size", &C::objects, &C::Objects::sdf_voxel_size,
               "Resolution of each object's signed distance grid.", "m", {0.0005, 0.02}),
      // [placement]
      key_spec("placement.reach_radius", &C::placement, &C::Placement::reach_radius,
               "Objects are placed within this distance (in the plane) of the walk's end pelvis.",
               "m", {0.1, 3.0}),
      key_spec("placement.edge_margin", &C::placement, &C::Placement::edge_margin,
               "Smallest distance from the object's footprint to the receptacle surface's edge.",
               "m", {0.0, 0.5}),
      key_spec("placement.attempts", &C::placement, &C::Placement::attempts,
               "Candidate surface points tried per placement.", "", {1.0, 1.0e5}),
      key_spec("placement.objects_per_approach", &C::placement, &C::Placement::objects_per_approach,
               "Objects placed, each with its own grasp and sequence, at the end of every kept "
               "walk alignment (distinct objects of the library; each is its own approach row). "
               "The approaches are taken walk-first: every alignment's first object, then every "
               "alignment's second, until sequences.per_scene is reached.",
               "", {1.0, 100.0}),
      // [splits]
      key_spec("splits.enabled", &C::splits, &C::Splits::enabled,
               "Split the dataset into train / val / test by scene, with disjoint object sets: "
               "a scene's placements use only the objects of its split (docs/dataset.md, "
               "\"Splits\"). false: every scene and object in train."),
      key_spec("splits.train", &C::splits, &C::Splits::train,
               "Weight of the train split among the scenes (normalised with splits.val and "
               "splits.test; default the paper's 427 / 27 / 53 scenes).",
               "", {0.0, 1.0e9}),
      key_spec("splits.val", &C::splits, &C::Splits::val,
               "Weight of the validation split among the scenes.", "", {0.0, 1.0e9}),
      key_spec("splits.test", &C::splits, &C::Splits::test,
               "Weight of the test split among the scenes.", "", {0.0, 1.0e9}),
      key_spec("splits.object_train", &C::splits, &C::Splits::object_train,
               "Weight of the train split among the objects of the library (normalised with "
               "splits.object_val and splits.object_test; default the paper's 37 / 4 / 6 "
               "objects).",
               "", {0.0, 1.0e9}),
      key_spec("splits.object_val", &C::splits, &C::Splits::object_val,
               "Weight of the validation split among the objects.", "", {0.0, 1.0e9}),
      key_spec("splits.object_test", &C::splits, &C::Splits::object_test,
               "Weight of the test split among the objects.", "", {0.0, 1.0e9}),
      key_spec("splits.seed", &C::splits, &C::Splits::seed,
               "Seed of the assignment (a hash of seed and id orders the scenes and the objects, "
               "cut by the weights); -1: run.seed.",
               "", {-1.0, 9.0e18}),
      key_spec("splits.train_list", &C::splits, &C::Splits::train_list,
               "Optional file of the train split's scene ids (one per line, `#` comments; "
               "ScanNet's scannetv2_train.txt). When any list is given the scenes are split by "
               "the lists, and every scene of the run must be in exactly one."),
      key_spec("splits.val_list", &C::splits, &C::Splits::val_list,
               "Optional file of the validation split's scene ids."),
      key_spec("splits.test_list", &C::splits, &C::Splits::test_list,
               "Optional file of the test split's scene ids."),
      // [grasp]
      key_spec("grasp.enabled", &C::grasp, &C::Grasp::enabled,
               "Synthesise a full-body grasp of the placed object at the end of every approach "
               "(docs/grasp-synthesis.md)."),
      key_spec("grasp.solver", &C::grasp, &C::Grasp::solver,
               "Least-squares backend: `lm` (Eigen Levenberg-Marquardt, OpenMP over the starts) "
               "or `tao` (PETSc TAOBRGN, one problem at a time; docs/grasp.md).",
               "", {}, {"lm", "tao"}),
      key_spec("grasp.max_iterations", &C::grasp, &C::Grasp::max_iterations,
               "Iterations of the final solver stage per start.", "", {1.0, 10000.0}),
      key_spec("grasp.lean", &C::grasp, &C::Grasp::lean,
               "Add leaning starts (spine flexed) for objects below 1.2 m."),
      key_spec("grasp.crouch", &C::grasp, &C::Grasp::crouch,
               "Add crouching starts (hips and knees flexed) for objects below 0.75 m."),
      key_spec("grasp.top_down", &C::grasp, &C::Grasp::top_down,
               "Add a top-down approach for low or flat objects."),
      key_spec("grasp.approach_spread", &C::grasp, &C::Grasp::approach_spread,
               "Side approaches at plus and minus this angle from the direct one (0: direct "
               "only).",
               "rad", {0.0, 1.5}),
      key_spec("grasp.contact_check", &C::grasp, &C::Grasp::contact_check,
               "Re-solve the hand alone (body fixed) when a template fingertip ends farther than "
               "5 mm from the surface (FLEX's contact consistency check)."),
      key_spec("grasp.max_scene_penetration", &C::grasp, &C::Grasp::max_scene_penetration,
               "Hard limit: fraction of body vertices in occupied scene voxels.", "1", {0.0, 1.0}),
      key_spec("grasp.max_floor_penetration", &C::grasp, &C::Grasp::max_floor_penetration,
               "Hard limit: fraction of foot vertices below the floor surface.", "1", {0.0, 1.0}),
      key_spec("grasp.max_floor_depth", &C::grasp, &C::Grasp::max_floor_depth,
               "Hard limit: deepest foot vertex below the floor surface.", "m", {0.0, 1.0}),
      key_spec("grasp.max_feet_height", &C::grasp, &C::Grasp::max_feet_height,
               "Hard limit: the worse foot's lowest sole vertex, distance to the floor surface.",
               "m", {0.0, 1.0}),
      key_spec("grasp.min_fingertips", &C::grasp, &C::Grasp::min_fingertips,
               "Hard limit: fingertips within 5 mm of the object (the palm must touch too).", "",
               {0.0, 5.0}),
      key_spec("grasp.max_hand_depth", &C::grasp, &C::Grasp::max_hand_depth,
               "Hard limit: deepest hand vertex inside the object.", "m", {0.0, 0.1}),
      key_spec("grasp.scene_margin", &C::grasp, &C::Grasp::scene_margin,
               "Clearance the solver keeps between the body's collision vertices and the "
               "scene's occupied voxels (its signed distance field; docs/grasp.md).",
               "m", {0.0, 0.05}),
      // [sequences]
      key_spec("sequences.enabled", &C::sequences, &C::Sequences::enabled,
               "Build one motion per grasp: the walk, the infill to the grasp and the held grasp, "
               "with per-frame contacts and the quality filter (docs/sequences.md)."),
      key_spec("sequences.per_scene", &C::sequences, &C::Sequences::per_scene,
               "Kept sequences per scene to aim for: approaches are taken round-robin over the "
               "receptacles until this many are kept or none is left (0: every approach; the "
               "supply is set by alignment.max_receptacles, clips.per_receptacle and "
               "alignment.max_per_receptacle).",
               "", {0.0, 1.0e6}),
      key_spec("sequences.grasp_hold", &C::sequences, &C::Sequences::grasp_hold,
               "Time the grasp pose is held at the end of a sequence (at least one frame).", "s",
               {0.0, 10.0}),
      key_spec("sequences.max_repairs", &C::sequences, &C::Sequences::max_repairs,
               "Infills re-planned from an earlier walk frame after one that enters the scene or "
               "the object.",
               "", {0.0, 100.0}),
      key_spec("sequences.other_candidates", &C::sequences, &C::Sequences::other_candidates,
               "When the chosen grasp admits no forward-only infill, try the other grasp "
               "candidates that meet every hard limit."),
      key_spec("sequences.speed", &C::sequences, &C::Sequences::speed,
               "Mean pelvis speed of the infill: its duration is at least distance / speed.", "m/s",
               {0.05, 3.0}),
      key_spec("sequences.min_duration", &C::sequences, &C::Sequences::min_duration,
               "Shortest infill (at most the default sequences.max_duration).", "s", {0.04, 5.0}),
      key_spec("sequences.max_duration", &C::sequences, &C::Sequences::max_duration,
               "Longest infill; a longer one drops the sample (infill_infeasible).", "s",
               {0.8, 30.0}),
      key_spec("sequences.max_turn", &C::sequences, &C::Sequences::max_turn,
               "Largest heading change and path direction off the walk's heading from the "
               "boundary frame to the grasp.",
               "rad", {0.0, 3.14159}),
      key_spec("sequences.max_trim", &C::sequences, &C::Sequences::max_trim,
               "How far before the walk's end the infill may start (the walk is trimmed so that "
               "the pelvis never moves backwards).",
               "s", {0.0, 30.0}),
      key_spec("sequences.max_travel", &C::sequences, &C::Sequences::max_travel,
               "Longest travel of one foot in one infill step.", "m", {0.1, 2.0}),
      key_spec("sequences.max_swing_speed", &C::sequences, &C::Sequences::max_swing_speed,
               "Peak horizontal ankle speed of an infill swing: longer steps swing longer, as "
               "far as the forward-only root and sequences.max_duration allow (the procedural "
               "walks peak at 4.4-5.2 m/s).",
               "m/s", {0.5, 20.0}),
      key_spec("sequences.hand_delay", &C::sequences, &C::Sequences::hand_delay,
               "Fraction of the infill before the fingers start closing into the grasp.", "",
               {0.0, 0.95}),
      key_spec("sequences.arm_lead", &C::sequences, &C::Sequences::arm_lead,
               "Fraction of the infill by which the arms (collars to wrists) reach the grasp "
               "pose: below 1 the hand is raised before the body arrives, so it comes to the "
               "object at the grasp's height instead of sweeping up through the receptacle.",
               "", {0.05, 1.0}),
      key_spec("sequences.object_contact_band", &C::sequences, &C::Sequences::object_contact_band,
               "Per-frame contact labels: body vertices this close to the object surface.", "m",
               {0.0, 0.2}),
      key_spec("sequences.floor_contact_band", &C::sequences, &C::Sequences::floor_contact_band,
               "Per-frame contact labels: foot and lower-leg vertices this close to the floor.",
               "m", {0.0, 0.2}),
      // [quality]
      key_spec("quality.require_grasp_success", &C::quality, &C::Quality::require_grasp_success,
               "Drop a sample whose grasp violates a hard limit (grasp.max_*)."),
      key_spec("quality.max_scene_depth", &C::quality, &C::Quality::max_scene_depth,
               "Deepest body vertex inside the scene in an infill frame (the walk's limit is "
               "alignment.max_penetration).",
               "m", {0.0, 1.0}),
      key_spec("quality.max_inside_fraction", &C::quality, &C::Quality::max_inside_fraction,
               "Fraction of body vertices in occupied voxels in an infill frame, strict.", "1",
               {1e-4, 1.0}),
      key_spec("quality.max_object_depth", &C::quality, &C::Quality::max_object_depth,
               "Deepest body vertex inside the object in an infill frame before the grasp.", "m",
               {0.0, 0.5}),
      key_spec("quality.max_floor_penetration", &C::quality, &C::Quality::max_floor_penetration,
               "Deepest foot or lower-leg vertex below the floor surface in any frame (walk, "
               "infill, grasp).",
               "m", {0.0, 1.0}),
      key_spec("quality.max_sole_gap", &C::quality, &C::Quality::max_sole_gap,
               "Largest height of the lower sole above the floor surface in any frame.", "m",
               {0.0, 1.0}),
      key_spec("quality.max_floating_frames", &C::quality, &C::Quality::max_floating_frames,
               "Infill frames in which both feet are higher than quality.float_height.", "",
               {0.0, 1.0e6}),
      key_spec("quality.float_height", &C::quality, &C::Quality::float_height,
               "A foot whose lowest sole vertex is higher than this is off the floor.", "m",
               {0.0, 0.5}),
      key_spec("quality.contact_height", &C::quality, &C::Quality::contact_height,
               "Sole vertices at most this high are planted (for foot skating).", "m", {0.0, 0.5}),
      key_spec("quality.max_skating", &C::quality, &C::Quality::max_skating,
               "Fastest horizontal slide of a planted sole vertex in the infill.", "m/s",
               {0.0, 10.0}),
      key_spec("quality.max_velocity_jump", &C::quality, &C::Quality::max_velocity_jump,
               "Largest change of a joint's velocity from one frame to the next in the infill "
               "and at both of its ends.",
               "m/s", {0.0, 100.0}),
      // [augmentation]
      key_spec("augmentation.enabled", &C::augmentation, &C::Augmentation::enabled,
               "Augmented grasp pelvis positions (the paper's appendix A) for every sample with a "
               "successful grasp: /augmentation and /augmentation_points (docs/dataset.md, "
               "\"Augmented grasp positions\")."),
      key_spec("augmentation.samples", &C::augmentation, &C::Augmentation::samples,
               "Points drawn uniformly in the ball around the object's centre.", "", {1.0, 1.0e6}),
      key_spec("augmentation.radius", &C::augmentation, &C::Augmentation::radius,
               "Radius of the ball around the object's centre.", "m", {0.05, 5.0}),
      key_spec("augmentation.keep", &C::augmentation, &C::Augmentation::keep,
               "Spread-out survivors kept per sample (farthest-point sampling from the grasp "
               "pelvis).",
               "", {1.0, 1000.0}),
      key_spec("augmentation.height_band", &C::augmentation, &C::Augmentation::height_band,
               "A point is kept when its height is within this of the grasp pose's pelvis "
               "height.",
               "m", {0.0, 2.0}),
      key_spec("augmentation.min_floor_height", &C::augmentation,
               &C::Augmentation::min_floor_height,
               "Lowest height of a point above the local floor surface.", "m", {0.0, 5.0}),
      key_spec("augmentation.max_floor_height", &C::augmentation,
               &C::Augmentation::max_floor_height,
               "Highest height of a point above the local floor surface.", "m", {0.0, 5.0}),
      key_spec("augmentation.require_floor", &C::augmentation, &C::Augmentation::require_floor,
               "Drop points over no measured floor (outside the room, where the voxel grid "
               "reads free)."),
      key_spec("augmentation.cuboid_x", &C::augmentation, &C::Augmentation::cuboid_x,
               "Size in x of the standing-room cuboid centred on a point.", "m", {0.01, 3.0}),
      key_spec("augmentation.cuboid_y", &C::augmentation, &C::Augmentation::cuboid_y,
               "Size in y of the standing-room cuboid centred on a point.", "m", {0.01, 3.0}),
      key_spec("augmentation.floor_clearance", &C::augmentation, &C::Augmentation::floor_clearance,
               "The cuboid's bottom above the local floor surface.", "m", {0.0, 1.0}),
      key_spec("augmentation.head_room", &C::augmentation, &C::Augmentation::head_room,
               "The cuboid's top above the point (the pelvis).", "m", {0.01, 3.0}),
      key_spec("augmentation.verify", &C::augmentation, &C::Augmentation::verify,
               "Synthesise a grasp from every kept point (standing there, facing the object) "
               "and record whether it meets the hard limits: one grasp synthesis per point."),
      // [output]
      key_spec(
          "output.compression", &C::output, &C::Output::compression,
          "Deflate level of the HDF5 datasets (0 = uncompressed). Parallel HDF5 compresses only "
          "collective writes, which mogras always uses.",
          "", {0.0, 9.0}),
      key_spec("output.chunk_rows", &C::output, &C::Output::chunk_rows,
               "Rows per HDF5 chunk of the per-scene tables.", "", {1.0, 1.0e7}),
      key_spec("output.store_results", &C::output, &C::Output::store_results,
               "Keep each finished scene's frames and contacts in a file next to the output "
               "(<output>.store-<pid>/, removed at the end) instead of in memory until the "
               "write, so a rank's memory does not grow with the run (about 13 MB per "
               "procedural room)."),
      key_spec("output.batch_mb", &C::output, &C::Output::batch_mb,
               "Results per rank read back and written at a time for the frame and contact "
               "tables.",
               "MiB", {1.0, 1.0e6}),
  };
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> s = make_schema();
  return s;
}

const KeySpec* find_key(const std::string& key) {
  for (const auto& k : schema())
    if (k.key == key) return &k;
  return nullptr;
}

std::string nearest_key(const std::string& key) {
  // Compare whole keys, and also the part after the section so that a key under the wrong
  // section ("voxel_size" or "scenes.voxel_size") finds "collision.voxel_size".
  const auto tail = [](const std::string& s) {
    const auto dot = s.rfind('.');
    return dot == std::string::npos ? s : s.substr(dot + 1);
  };
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& k : schema()) {
    const std::size_t d =
        std::min(edit_distance(key, k.key), edit_distance(tail(key), tail(k.key)));
    if (d < best_d) {
      best_d = d;
      best = k.key;
    }
  }
  return best;
}

std::string type_name(ValueType t) {
  switch (t) {
    case ValueType::boolean:
      return "boolean";
    case ValueType::integer:
      return "integer";
    case ValueType::real:
      return "number";
    case ValueType::string:
      return "string";
    case ValueType::integer_list:
      return "list of integers";
    case ValueType::string_list:
      return "list of strings";
  }
  return "?";
}

namespace {
/// A TOML basic string. Every control character is escaped (TOML forbids them unescaped),
/// so that the canonical text `mogras config` prints is the text `mogras run` parses again:
/// a value accepted once is accepted by both.
void quote(std::ostream& os, const std::string& x) {
  os << '"';
  for (char c : x) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      os << '\\' << c;
    } else if (c == '\n') {
      os << "\\n";
    } else if (c == '\t') {
      os << "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04X", u);
      os << buf;
    } else {
      os << c;
    }
  }
  os << '"';
}
}  // namespace

std::string format_value(const Value& v) {
  std::ostringstream os;
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) {
          os << (x ? "true" : "false");
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          os << x;
        } else if constexpr (std::is_same_v<T, double>) {
          std::ostringstream t;
          t << std::setprecision(17) << x;
          std::string s = t.str();
          // Shortest representation that round-trips.
          for (int p = 1; p <= 17; ++p) {
            std::ostringstream u;
            u << std::setprecision(p) << x;
            // strtod, not stod: stod throws out_of_range for subnormal numbers (ERANGE).
            if (std::strtod(u.str().c_str(), nullptr) == x) {
              s = u.str();
              break;
            }
          }
          if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
          os << s;
        } else if constexpr (std::is_same_v<T, std::string>) {
          quote(os, x);
        } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
          os << '[';
          for (std::size_t i = 0; i < x.size(); ++i) {
            if (i) os << ", ";
            quote(os, x[i]);
          }
          os << ']';
        } else {
          os << '[';
          for (std::size_t i = 0; i < x.size(); ++i) os << (i ? ", " : "") << x[i];
          os << ']';
        }
      },
      v);
  return os.str();
}

std::string schema_markdown() {
  const RunConfig defaults;
  std::ostringstream os;
  std::string section;
  for (const auto& k : schema()) {
    const auto dot = k.key.find('.');
    const std::string sec = k.key.substr(0, dot);
    if (sec != section) {
      section = sec;
      os << "\n### [" << sec << "]\n\n"
         << "| key | type | default | unit | allowed | meaning |\n"
         << "|---|---|---|---|---|---|\n";
    }
    std::string allowed;
    if (!k.choices.empty()) {
      for (std::size_t i = 0; i < k.choices.size(); ++i)
        allowed += (i ? ", " : "") + std::string("`") + k.choices[i] +
                   (k.choices[i].back() == ':' ? "...`" : "`");
    } else if (k.min || k.max) {
      std::ostringstream r;
      r << (k.type == ValueType::integer_list ? "items in " : "") << "["
        << k.min.value_or(-INFINITY) << ", " << k.max.value_or(INFINITY) << "]";
      allowed = r.str();
    }
    os << "| `" << k.key.substr(dot + 1) << "` | " << type_name(k.type) << " | `"
       << format_value(k.get(defaults)) << "` | " << k.unit << " | " << allowed << " | " << k.doc
       << " |\n";
  }
  return os.str();
}

}  // namespace mogras::config
