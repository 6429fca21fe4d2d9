#pragma once
// Walk-to-scene alignment (HUMANISE's method with collision fields): for a (scene, receptacle,
// clip), rigid motions x -> R_z(yaw) x + t of the whole clip such that the walk ends within
// reach of the receptacle, facing it, without entering the scene, with the feet on the floor.
// Candidates on a grid of end positions and headings are checked in stages (reach, facing,
// path in free space, floor, collision subset, all vertices), refined, and spread out by
// farthest-point selection. Deterministic for any thread count.
// Details: docs/alignment.md; the rules in full at the top of motion/alignment.cpp.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/types.hpp"
#include "mogras/motion/clip.hpp"
#include "mogras/motion/free_space_map.hpp"
#include "mogras/motion/receptacle_footprint.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/receptacles.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::motion {

struct AlignmentOptions {
  // Constraints.
  double min_reach = 0.1;                   ///< m, footprint edge to end pelvis
  double max_reach = 0.6;                   ///< m
  double max_facing_error = radians(30.0);  ///< rad
  double max_penetration = 0.01;            ///< m, deepest vertex per frame
  double max_inside_fraction = 0.005;       ///< per frame, strict (<)
  double max_sole_deviation = 0.02;         ///< m
  /// m: a planted foot may end at most this far above the floor surface after the per-frame
  /// floor correction (a foot over a step of the surface, e.g. a floor-labelled box)
  double max_floor_step = 0.005;
  /// s: half-width of the smoothing of the per-frame floor correction (0: none)
  double floor_smoothing = 0.1;
  double path_clearance = 0.05;  ///< m, free-space clearance of the pelvis
  double path_step = 0.02;       ///< m, path samples between frames
  FreeSpaceOptions free_space;
  // Search.
  double grid_spacing = 0.1;            ///< m (HUMANISE: 0.1)
  double heading_step = radians(10.0);  ///< rad (HUMANISE: 36 headings)
  bool refine = true;
  int refine_seeds = 16;
  int max_candidates = 0;  ///< coarse candidates per (receptacle, clip) after shuffling; 0 = all
  int pool_size = 12;      ///< valid candidates collected before spreading
  int max_alignments = 3;  ///< kept per (receptacle, clip)
  int max_per_receptacle = 0;   ///< kept per receptacle over all clips (farthest point); 0 = all
  double min_separation = 0.3;  ///< m, in the selection distance
  double heading_scale = 0.5;   ///< m per rad in the selection distance
  std::uint64_t seed = 0;
  /// Candidates evaluated per parallel chunk, 0 = auto (1 at one thread, else 8 x threads);
  /// never changes the result.
  int chunk_size = 0;
  /// Skip a body part's vertices in a frame when the SDF at its bounding-sphere centre exceeds
  /// radius + 2 voxels (provably no vertex of it is in an occupied voxel); exact, for speed.
  bool part_culling = true;
  int threads = 0;              ///< OpenMP threads, 0 = the OpenMP default
  bool keep_moved_clip = true;  ///< fill Alignment::moved
};

/// Throws ConfigError naming the option for out-of-range values.
void validate(const AlignmentOptions& options);

/// Rejection reasons, in stage order.
enum class Rejection : int {
  reach = 0,      ///< end pelvis outside [min_reach, max_reach] of the footprint
  facing,         ///< facing error above max_facing_error
  path,           ///< a pelvis sample outside free space (room, furniture, clearance)
  floor,          ///< a frame with |sole deviation| > max_sole_deviation
  subset_depth,   ///< collision subset: a vertex deeper than max_penetration
  subset_inside,  ///< collision subset: >= ceil(max_inside_fraction V) vertices inside
  depth,          ///< all vertices: a vertex deeper than max_penetration
  inside,         ///< all vertices: inside fraction >= max_inside_fraction
};
inline constexpr int kNumRejections = 8;
std::string_view rejection_name(Rejection r);

struct AlignmentStats {
  std::int64_t generated = 0;  ///< candidates generated (coarse after the cut + refined)
  std::int64_t refined = 0;    ///< of which refinement candidates
  std::int64_t evaluated = 0;  ///< checked, up to the candidate that filled the pool
  std::int64_t accepted = 0;   ///< valid among the evaluated (the pool)
  std::int64_t kept = 0;       ///< after farthest-point selection
  std::array<std::int64_t, kNumRejections> rejected{};  ///< per Rejection
  double seconds = 0;                                   ///< wall time (not deterministic)
  double acceptance_rate() const { return evaluated ? double(accepted) / evaluated : 0.0; }
  void add(const AlignmentStats& o);
};

/// One line for logs: "evaluated 120, accepted 12 (10.0 %), kept 3; rejected: path 80,
/// subset_depth 28" (only the non-zero reasons, in stage order).
std::string describe(const AlignmentStats& stats);

/// A clip posed once in its own frame (the part of the work that does not depend on the
/// candidate). Points are stored frame-major, structure of arrays, float.
struct PreparedClip {
  int index = -1;  ///< position in the caller's clip list
  Clip clip;       ///< the clip itself (for the moved parameters)
  Vec3d rest_pelvis = Vec3d::Zero();
  int num_frames = 0, num_vertices = 0, num_subset = 0, num_soles = 0;
  /// Body parts: vertices grouped by their dominant skinning joint (hand joints count as the
  /// wrist, jaw and eyes as the head); the point arrays below are ordered part by part.
  int num_parts = 0;
  std::vector<int> part_begin, subset_part_begin;  ///< num_parts + 1 offsets each
  std::vector<std::uint32_t> vertex_order;         ///< model vertex at each stored position (V)
  std::vector<std::uint32_t> subset_order;         ///< model vertex of each stored subset point
  std::vector<float> px, py, pz, pr;    ///< per frame and part (F x num_parts): bounding sphere
  std::vector<float> vx, vy, vz;        ///< all vertices, F x V (part order)
  std::vector<float> sx, sy, sz;        ///< collision subset, F x num_subset (part order)
  std::vector<float> fx, fy, fz;        ///< soles (both feet), F x num_soles
  std::vector<std::uint8_t> sole_side;  ///< per sole point: 0 left, 1 right (body::Side)
  std::vector<Vec3d> pelvis;            ///< per frame
  std::vector<Vec2d> path;              ///< pelvis x-y samples (frames and in between)
  Vec2d end_forward = Vec2d::UnitX();
  double end_heading = 0;  ///< atan2 of end_forward
  double z_offset = 0;     ///< t_z
  double prepare_seconds = 0;
};

/// Poses every frame (all vertices, the collision subset, the soles) with the clip's betas.
/// Throws InputError for an invalid clip (motion::validate) and mogras::Error for empty
/// vertex groups or betas the model does not have.
PreparedClip prepare_clip(const body::BodyModel& model, const body::VertexGroups& groups,
                          const Clip& clip, int index, const AlignmentOptions& options = {});

/// A candidate end position of the pelvis with its footprint distance and target point.
struct EndPosition {
  Vec2d end = Vec2d::Zero();
  Vec3d target = Vec3d::Zero();
  double reach = 0;
};

/// The coarse end positions of a receptacle: points (i spacing, j spacing) of the world grid
/// with min_reach <= reach <= max_reach, j-major then i. Clip-independent.
std::vector<EndPosition> grid_end_positions(const ReceptacleFootprint& footprint, double spacing,
                                            double min_reach, double max_reach);

/// What the alignment needs of a scene, built once per scene.
struct AlignmentScene {
  std::string id;
  std::uint64_t key = 0;  ///< hash_string(id)
  const scene::CollisionFields* fields = nullptr;
  FreeSpaceMap free_space;
  std::vector<ReceptacleFootprint> footprints;  ///< per receptacle
  /// grid_end_positions per receptacle for these parameters (align_clip recomputes them when
  /// called with other grid_spacing / reach options).
  std::vector<std::vector<EndPosition>> end_positions;
  double end_grid_spacing = 0, end_min_reach = 0, end_max_reach = 0;
};

/// Throws mogras::Error when the fields have no signed distance field (penetration depths need
/// it), plus the errors of build_free_space_map and make_footprint. `fields` must outlive the
/// result.
AlignmentScene prepare_scene(const scene::Scene& scene, const scene::CollisionFields& fields,
                             std::span<const scene::Receptacle> receptacles,
                             const AlignmentOptions& options = {});

struct AlignmentDiagnostics {
  double max_penetration = 0;     ///< m, over all vertices and frames
  double inside_fraction = 0;     ///< max over frames
  int worst_inside_frame = -1;    ///< frame of inside_fraction
  double max_sole_deviation = 0;  ///< m, max over frames of |s_f| (to the floor surface)
  double max_floor_step = 0;      ///< m, max over frames of a planted foot's step gap
  double min_clearance = 0;       ///< m, min SDF over the collision subset and every inside vertex
  double min_path_clearance = 0;  ///< m, min free-space clearance along the pelvis path
};

/// One candidate's outcome.
struct CandidateCheck {
  bool valid = false;
  Rejection reason = Rejection::reach;  ///< when not valid
  double violation = 0;                 ///< how far past the limit (ratio), for refinement
  double reach = 0, facing_error = 0;
  Vec3d target = Vec3d::Zero();
  AlignmentDiagnostics diagnostics;  ///< complete only when asked for (full_diagnostics)
};

/// The rigid motion of a candidate: yaw about +Z and the translation that puts the end pelvis
/// at (end_xy, its height + z_offset).
Mat4d candidate_transform(const PreparedClip& clip, double yaw, const Vec2d& end_xy);

/// Checks one candidate through the stages (early exit) or, with full_diagnostics, every
/// constraint on every frame (the diagnostics then cover the whole clip).
CandidateCheck check_candidate(const AlignmentScene& scene, int receptacle,
                               const PreparedClip& clip, double yaw, const Vec2d& end_xy,
                               const AlignmentOptions& options, bool full_diagnostics = false);

/// An accepted alignment.
struct Alignment {
  int clip = -1;  ///< PreparedClip::index
  std::string clip_id;
  int receptacle = -1;
  double yaw = 0;                       ///< rad about +Z
  Vec3d translation = Vec3d::Zero();    ///< t
  Mat4d transform = Mat4d::Identity();  ///< [R_z(yaw) t; 0 1]
  Vec3d end_pelvis = Vec3d::Zero();     ///< world, the last frame's floor correction included
  Vec3d target = Vec3d::Zero();         ///< world, on the receptacle surface
  double reach = 0, facing_error = 0;   ///< m, rad
  double heading_offset = 0;            ///< rad, the candidate's offset from facing
  bool refined = false;                 ///< from the refinement stage
  std::int64_t candidate = -1;          ///< evaluation order index within its pair
  AlignmentDiagnostics diagnostics;
  /// m per frame: the floor correction added to the moved clip's transl.z (floor_offsets)
  std::vector<double> floor_offset;
  Clip moved;  ///< the moved clip (when options.keep_moved_clip), floor correction applied
};

struct PairAlignment {
  int receptacle = -1, clip = -1;
  std::vector<Alignment> alignments;  ///< in selection order
  AlignmentStats stats;
};

/// Floor correction of a rigidly placed clip on the scene's placement floor h (an empty map:
/// the plane, all 0). Per frame f: p_f = min over sole points of z (on the plane), s_f = min
/// over sole points of z - h(x, y); raw c_f = p_f - s_f + 1e-6 m (the lowest sole keeps the
/// height above the floor it had above the plane). Smoothed: smooth_floor_offsets(c, w,
/// max_floor_step / 2) with w = round(floor_smoothing fps).
std::vector<double> floor_offsets(const AlignmentScene& scene, const PreparedClip& clip,
                                  const Mat4d& transform, const AlignmentOptions& options);
/// Smoothing of a per-frame vertical correction: out_f = the mean of raw over frames
/// [f - w, f + w] (clipped to the clip), clamped into [raw_f, raw_f + slack]: never below the
/// raw value (nothing sinks into the floor), never more than slack above it (no planted foot
/// floats more than slack), and the moving mean wherever that lies in between. w <= 0: raw.
std::vector<double> smooth_floor_offsets(std::span<const double> raw, int w, double slack);

/// Search for one (receptacle, clip).
PairAlignment align_clip(const AlignmentScene& scene, int receptacle, const PreparedClip& clip,
                         const AlignmentOptions& options);

struct SceneAlignment {
  std::vector<Alignment> alignments;  ///< by receptacle, then clip, then selection order
  std::vector<PairAlignment> pairs;   ///< receptacle-major; alignments moved out (empty)
  AlignmentStats stats;               ///< sum over pairs
  double seconds = 0;
};

/// Every (receptacle, clip) pair, then max_per_receptacle.
SceneAlignment align_scene(const AlignmentScene& scene, std::span<const PreparedClip> clips,
                           const AlignmentOptions& options);

}  // namespace mogras::motion
