#pragma once
// The sequence stage of one approach with a grasp: the walk up to a boundary frame, the infill
// to the grasp (motion/infill.hpp) and the held grasp pose become one motion; every frame gets
// its contact labels (eval/frame_contacts.hpp) and the sample its quality metrics
// (eval/motion_quality.hpp); the quality filter keeps it or records why not. A penetrating
// infill is re-planned from an earlier boundary; when no forward-only infill exists for the
// chosen grasp, the other accepted grasp candidates are tried (best first). Rules:
// docs/sequences.md.
#include <cstdint>

#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_record.hpp"
#include "mogras/eval/frame_contacts.hpp"
#include "mogras/eval/motion_quality.hpp"
#include "mogras/grasp/grasp_synthesis.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/infill.hpp"
#include "mogras/scene/collision.hpp"

namespace mogras::dataset {

/// The quality filter's limits (a sample failing one is dropped with that reason).
struct QualityLimits {
  double max_scene_depth = 0.01;         ///< m, infill frames (the walk's alignment limit)
  double max_inside_fraction = 0.005;    ///< infill frames, strict (the walk's limit)
  double max_object_depth = 0.005;       ///< m, infill frames before the grasp
  double max_floor_penetration = 0.005;  ///< m below the floor surface, every frame
  double max_sole_gap = 0.005;           ///< m, the lower sole above the floor surface
  std::int32_t max_floating_frames = 0;  ///< infill frames with both feet off the floor
  double max_skating = 0.025;            ///< m/s, planted sole vertices in the infill
  double max_velocity_jump = 6.0;        ///< m/s, infill and both boundaries
};

struct SequenceOptions {
  motion::InfillOptions infill;
  eval::FrameContactOptions contacts;
  eval::MotionQualityOptions quality;  ///< fps is the clip's
  QualityLimits limits;
  double grasp_hold = 0.3;            ///< s the grasp pose is held at the end (>= 1 frame)
  double floor_smoothing = 0.1;       ///< s, half-width of the infill's floor lift smoothing
  std::int32_t max_repairs = 2;       ///< re-planned infills after a penetrating one
  bool other_candidates = true;       ///< try other accepted grasp candidates (forward correction)
  bool require_grasp_success = true;  ///< drop a sample whose grasp fails a hard limit
  int threads = 0;                    ///< OpenMP threads for posing frames (0: the default)
};

/// Throws ConfigError naming the first bad limit.
void validate(const QualityLimits& limits);
/// Throws ConfigError naming the first bad option (the infill's, contacts', limits' and
/// quality metrics' too).
void validate(const SequenceOptions& options);

/// Seconds spent, for the stage times.
struct SequenceTimes {
  double infill = 0, contacts = 0;
};

/// Builds the sequence of approach `approach` (alignment `a`, row `row`) whose grasp `g` will
/// be grasp row `grasp_row`; may make another candidate of `g` the chosen one (then the grasp
/// row must be written from `g` after this call). Appends to r.sequences (always one row),
/// r.sequence_frames and r.sequence_contacts (kept samples), and counts into r.alignment.
void build_sequence(const motion::Alignment& a, const ApproachRow& row, grasp::GraspResult& g,
                    const scene::CollisionFields& fields, const RunResources& resources,
                    const SequenceOptions& options, std::int32_t approach, std::int32_t grasp_row,
                    SceneResult& r, SequenceTimes& times);

}  // namespace mogras::dataset
