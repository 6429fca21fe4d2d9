#pragma once
// What the pipeline records per scene at this stage, as plain rows: a deterministic scene
// summary, its receptacles, the timing of its stages, or the reason it was skipped. Results are
// keyed by the scene's catalogue index and serialised for exchange between ranks. The columns
// they become: docs/output-format.md.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/scene/labels.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::dataset {

struct SceneSummary {
  std::int64_t num_vertices = 0, num_faces = 0, num_instances = 0;
  std::array<std::int64_t, scene::nyu40::num_classes> label_histogram{};
  std::int64_t invalid_labels = 0;  ///< out-of-range label ids (treated as unlabeled)
  std::int64_t floor_vertices = 0;
  double floor_z_mean = 0, floor_z_std = 0, floor_abs_z_mean = 0, floor_z_min = 0, floor_z_max = 0;
  std::array<double, 3> bbox_min{}, bbox_max{};
  std::array<double, 3> translation{};  ///< translation applied on load (centring)
};

/// Label histogram, floor statistics (z of floor-labelled vertices) and bounds of a scene.
SceneSummary summarize_scene(const scene::Scene& s);

/// Floor refinement of the scene (all zeros when disabled or not applicable).
struct FloorSummary {
  std::int8_t applied = 0, coarse_applied = 0;
  std::int64_t grid_nx = 0, grid_ny = 0, interpolated_windows = 0;
  double coarse_tilt = 0, coarse_offset = 0;  ///< rad, m
  std::int64_t after_vertices = 0;
  double after_z_mean = 0, after_z_std = 0, after_abs_z_mean = 0;  ///< m
  std::int64_t point_iterations = 0;
};

/// One window of the floor refinement (scene/floor_refine.hpp: FloorWindow).
struct FloorWindowRow {
  std::array<double, 2> center{};
  double half_size = 0;
  std::int64_t floor_vertices = 0;
  double tz = 0, rx = 0, ry = 0;
  std::int32_t iterations = 0;
  std::int8_t converged = 0, interpolated = 0;
  double rms_before = 0, rms_after = 0, inlier_fraction = 0;
};

struct CollisionSummary {
  double voxel_size = 0;
  std::array<double, 3> origin{};
  std::array<std::int64_t, 3> dims{};
  std::int64_t occupied_voxels = 0;
  double occupied_fraction = 0;
  double sdf_min = 0, sdf_max = 0;  ///< m (0 if the SDF is disabled)
};

struct ReceptacleRow {
  std::int64_t instance = -1;
  std::int32_t label = 0;
  double height = 0, area = 0;
  std::array<double, 3> centroid{}, bbox_min{}, bbox_max{};
};

/// One aligned approach (motion/alignment.hpp): a walking clip moved into the scene so that
/// it ends facing a receptacle, and the object placed on that receptacle within reach.
struct ApproachRow {
  std::int32_t receptacle = 0;  ///< index into this scene's receptacles
  std::int32_t clip = 0;        ///< row of the clip in /clips
  std::int32_t object = -1;     ///< row of the object in /objects; -1 if none could be placed
  double yaw = 0;               ///< rad, rotation about +Z applied to the clip
  std::array<double, 3> translation{};            ///< m, applied after the rotation
  std::array<double, 3> end_pelvis{};             ///< m, pelvis joint of the last frame
  std::array<double, 3> target_point{};           ///< m, the receptacle point it faces
  double facing_error = 0;                        ///< rad
  double edge_distance = 0;                       ///< m, receptacle edge to pelvis in the plane
  double max_penetration = 0;                     ///< m, deepest body vertex over all frames
  double inside_fraction = 0;                     ///< worst frame's fraction of vertices inside
  double max_sole_deviation = 0;                  ///< m, planted soles vs the floor
  std::array<double, 3> object_position{};        ///< m, object frame origin (base centre)
  double object_yaw = 0;                          ///< rad
  double object_gap = 0, object_penetration = 0;  ///< m, base vs support surface
  std::int32_t first_frame = 0, num_frames = 0;   ///< rows in the scene's approach_frames
};
/// SMPL-X parameters of one frame of an approach (hands, jaw and eyes zero).
struct ApproachFrame {
  std::array<double, 3> transl{}, global_orient{};
  std::array<double, 63> body_pose{};
};
/// The grasp synthesised at the end of an approach (grasp/grasp_synthesis.hpp): the full
/// SMPL-X pose, its metrics and the solver's account.
/// Residual blocks of the grasp problem (grasp::kNumBlocks; checked where rows are filled).
inline constexpr int kGraspBlocks = 13;

struct GraspRow {
  std::int32_t approach = 0;     ///< index into this scene's approaches
  std::int8_t success = 0;       ///< every hard limit holds
  std::int8_t kind = 0;          ///< grasp::GraspKind: 0 power, 1 tripod, 2 pinch
  std::array<char, 24> start{};  ///< chosen start, e.g. "stand/+30" (NUL-padded)
  std::array<double, 3> transl{}, global_orient{};
  std::array<double, 63> body_pose{};
  std::array<double, 45> left_hand_pose{}, right_hand_pose{};
  double scene_penetration = 0, floor_penetration = 0;  ///< fractions
  double hand_mean_depth = 0, hand_max_depth = 0;       ///< m
  std::array<double, 5> fingertip_distance{};           ///< m
  double palm_distance = 0, feet_height = 0;            ///< m
  /// The chosen pose on the local floor surface (scene/floor_surface.hpp): the fraction of
  /// foot vertices below it, the deepest (m) and the worse sole's gap |z - h| (m).
  double surface_penetration = 0, surface_depth = 0, feet_surface_height = 0;
  std::int32_t fingertips_in_contact = 0;
  std::int8_t palm_contact = 0;
  std::int32_t candidates = 0, accepted_candidates = 0, iterations = 0;
  std::int32_t failed_limits = 0;  ///< grasp::LimitBit flags of the chosen grasp (0 = success)
  std::int8_t hand_resolve =
      0;  ///< contact re-solve of the chosen start: 0 none, 1 kept, 2 adopted
  double initial_cost = 0, cost = 0;                 ///< chosen start: before and after solving
  std::array<double, kGraspBlocks> block_costs{};    ///< cost per residual block, chosen start
  std::int32_t first_contact = 0, num_contacts = 0;  ///< rows in the scene's grasp_contacts
};

/// SMPL-X parameters of a 55-rotation pose (jaw and eyes left out), as the rows store them.
void split_pose(const body::FullPose& pose, std::array<double, 3>& transl,
                std::array<double, 3>& global_orient, std::array<double, 63>& body_pose,
                std::array<double, 45>& left_hand_pose, std::array<double, 45>& right_hand_pose);

/// Why a sequence was left out of the dataset (the first failed check, in this order);
/// `kept` when none failed. Names: sequence_drop_name (the /sequences drop_reason column).
enum class SequenceDrop : std::int8_t {
  kept = 0,
  grasp_limits,        ///< the grasp violates a hard limit (grasp.max_*)
  backward,            ///< no forward-only infill: the grasp is behind or turned away
  infill_infeasible,   ///< the infill is longer than infill.max_duration
  scene_penetration,   ///< an infill frame deeper / more inside the scene than the walk allows
  object_penetration,  ///< an infill frame enters the object deeper than quality.max_object_depth
  floor_penetration,   ///< a foot vertex deeper below the floor surface than max_floor_penetration
  foot_floating,       ///< both feet off the floor in an infill frame, or the lower sole above the
                       ///< floor surface by more than quality.max_sole_gap in a frame
  foot_skating,        ///< a planted foot slides faster than quality.max_skating in the infill
  velocity_jump,       ///< a joint's velocity jumps more than quality.max_velocity_jump
};
inline constexpr int kNumSequenceDrops = 10;
const char* sequence_drop_name(SequenceDrop d);

/// One sample: the approach's walk up to the boundary, the infill and the grasp, as one motion.
/// Dropped samples keep their row (kept = 0, the reason, the metrics computed so far) but no
/// frames.
struct SequenceRow {
  std::int32_t approach = 0;           ///< index into this scene's approaches
  std::int32_t grasp = -1;             ///< index into this scene's grasps
  std::int8_t drop = 0;                ///< SequenceDrop (0: kept)
  std::int8_t forward_correction = 0;  ///< 0 none, 1 walk trimmed, 2 other grasp candidate
  std::int8_t repairs = 0;             ///< infills re-planned after a penetrating one
  std::int32_t candidate = -1;         ///< grasp candidate used (index among its starts)
  std::int32_t walk_frames = 0, infill_frames = 0, grasp_frames = 0;
  std::int32_t trimmed_frames = 0;  ///< approach frames after the boundary (not used)
  std::int32_t steps = 0;           ///< foot steps in the infill
  double fps = 30.0;
  double infill_duration = 0, infill_distance = 0;  ///< s, m (pelvis chord)
  double forward = 0, lateral = 0, turn = 0;        ///< m, m, rad: boundary to grasp pelvis
  // Quality metrics (docs/sequences.md).
  double scene_depth = 0, inside_fraction = 0;  ///< m, 1: worst infill frame
  double object_depth = 0;                      ///< m: deepest vertex in the object, infill
  double floor_penetration = 0;                 ///< m: deepest foot vertex below z = 0, infill
  /// On the local floor surface, over every frame (walk, infill, grasp): the deepest foot
  /// vertex below it (m), the fraction of foot vertex-frames below it, and the largest gap of
  /// the lower sole above it (m).
  double surface_depth = 0, surface_fraction = 0, sole_gap = 0;
  double floating = 0;  ///< m: infill, both feet higher than this
  std::int32_t floating_frames = 0;
  double walk_skating = 0, infill_skating = 0, infill_mean_skating = 0;  ///< m/s
  double boundary_velocity_jump = 0, grasp_velocity_jump = 0;            ///< m/s
  double walk_velocity_jump = 0;                 ///< m/s, the walk's own largest, frames 1 .. b - 1
  double max_velocity_jump = 0;                  ///< m/s over the infill and both boundaries
  double max_acceleration_jump = 0;              ///< m/s^2 over the infill
  double ik_error = 0;                           ///< m, planted ankles
  std::int32_t first_frame = 0, num_frames = 0;  ///< rows in the scene's sequence_frames
};
/// One frame of a sequence: SMPL-X parameters (jaw and eyes zero) and its contact labels, rows
/// first_contact .. + num_object_contacts (object) then + num_floor_contacts (floor) of the
/// scene's sequence_contacts.
struct SequenceFrame {
  std::int8_t segment = 0;  ///< 0 walk, 1 infill, 2 grasp
  std::array<double, 3> transl{}, global_orient{};
  std::array<double, 63> body_pose{};
  std::array<double, 45> left_hand_pose{}, right_hand_pose{};
  std::int32_t first_contact = 0, num_object_contacts = 0, num_floor_contacts = 0;
};

/// The augmented grasp pelvis positions of one sample with a successful grasp
/// (motion/pelvis_augmentation.hpp): the points left after each filter and the kept ones, rows
/// first_point .. + num_points - 1 of the scene's augmentation_points.
struct AugmentationRow {
  std::int32_t approach = 0;   ///< index into this scene's approaches
  std::int32_t grasp = 0;      ///< index into this scene's grasps
  std::int32_t sequence = -1;  ///< index into this scene's sequences (-1: no sequence stage)
  std::int64_t sampled = 0, not_above_receptacle = 0, near_floor = 0, in_band = 0,
               collision_free = 0, kept = 0;
  std::int8_t verified = 0;  ///< 1 when a grasp was synthesised from every kept point
  std::int32_t verified_successes = 0;
  std::array<double, 3> object_centre{}, pelvis{};  ///< m: the ball's centre, the grasp pelvis
  std::int32_t first_point = 0, num_points = 0;
};
/// One augmented pelvis position.
struct AugmentationPoint {
  std::array<double, 3> position{};  ///< m, pelvis
  double yaw = 0;                    ///< rad about +Z from +X, facing the object's centre
  std::int64_t sample = 0;           ///< index among the points drawn
  std::int8_t success = -1;          ///< grasp from here meets every hard limit (-1: not checked)
  std::int32_t failed_limits = -1;   ///< grasp::LimitBit flags of that grasp (-1: not checked)
};

/// Alignment attempts of a scene, by outcome (counts summed over receptacles and clips).
struct AlignmentCounts {
  std::int64_t high_receptacles = 0;     ///< skipped: above alignment.max_receptacle_height
  std::int64_t covered_receptacles = 0;  ///< skipped: occupied space 10 cm above the centroid
  std::int64_t pairs = 0;                ///< (receptacle, clip) pairs tried
  std::int64_t candidates = 0;           ///< rigid motions evaluated
  std::int64_t accepted = 0;
  std::int64_t rejected_reach = 0, rejected_facing = 0, rejected_free_space = 0,
               rejected_subsample = 0, rejected_full = 0, rejected_feet = 0;
  std::int64_t objects_placed = 0, placement_failures = 0;
  std::int64_t grasps = 0, grasp_successes = 0;
  std::int64_t sequences = 0, sequences_kept = 0;
  std::array<std::int64_t, kNumSequenceDrops> sequence_drops{};  ///< by SequenceDrop (0: kept)
};

struct StageTimes {
  double load = 0, floor = 0, collision = 0, receptacles = 0, total = 0;  ///< seconds
  double alignment = 0, placement = 0, grasp = 0;                         ///< seconds
  double infill = 0, contacts = 0;                                        ///< seconds
  double augmentation = 0;  ///< seconds, augmented positions (and their verifying grasps)
  std::int32_t rank = 0, threads = 1;
};

/// Rows of a scene's four large tables: its approach frames, grasp contacts, sequence frames
/// and sequence contacts (most of a result's bytes).
struct RowCounts {
  std::int64_t approach_frames = 0, grasp_contacts = 0, sequence_frames = 0, sequence_contacts = 0;
};

/// Where the large rows of a result went when they were moved out of memory (scene_store.hpp):
/// the whole serialised result at `offset`, `bytes` long, in `file`.
struct StoredRows {
  bool stripped = false;  ///< the four large vectors are empty; `counts` holds their sizes
  RowCounts counts;
  std::string file;
  std::int64_t offset = 0, bytes = 0;
};

/// The outcome of one scene: processed (summary, collision, receptacles) or skipped (reason).
struct SceneResult {
  std::int64_t index = 0;
  std::string id, source;
  std::uint8_t split = 0;  ///< 0 train, 1 val, 2 test (splits.hpp)
  bool skipped = false;
  std::string skip_stage, skip_reason;
  SceneSummary summary;  ///< of the scene as loaded (before floor refinement)
  FloorSummary floor;
  std::vector<FloorWindowRow> floor_windows;
  CollisionSummary collision;
  std::vector<ReceptacleRow> receptacles;
  AlignmentCounts alignment;
  std::vector<ApproachRow> approaches;
  std::vector<ApproachFrame> approach_frames;    ///< every approach's frames, in approach order
  std::vector<GraspRow> grasps;                  ///< one per approach with a placed object
  std::vector<std::uint32_t> grasp_contacts;     ///< body vertices touching the object, per grasp
  std::vector<SequenceRow> sequences;            ///< one per grasp
  std::vector<SequenceFrame> sequence_frames;    ///< every kept sequence's frames, in order
  std::vector<std::uint32_t> sequence_contacts;  ///< per frame: object, then floor contacts
  std::vector<AugmentationRow> augmentations;    ///< one per successful grasp (when enabled)
  std::vector<AugmentationPoint> augmentation_points;  ///< every augmentation's points, in order
  StageTimes times;
  StoredRows stored;  ///< set by strip_rows
};

/// The sizes of the four large vectors (their recorded sizes once stripped).
RowCounts row_counts(const SceneResult& r);
/// Frees the four large vectors of `r` after recording their sizes and where the whole result
/// was stored (the writer reads it back from there).
void strip_rows(SceneResult& r, std::string file, std::int64_t offset, std::int64_t bytes);

void serialize(const SceneResult& r, std::vector<std::uint8_t>& out);
/// Reads consecutive results from `bytes` (the concatenation of serialize() outputs).
std::vector<SceneResult> deserialize_results(std::span<const std::uint8_t> bytes);

}  // namespace mogras::dataset
