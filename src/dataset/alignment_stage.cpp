#include "mogras/dataset/alignment_stage.hpp"

#include <cstdint>

#include "mogras/body/skeleton.hpp"

namespace mogras::dataset {

namespace {
std::array<double, 3> arr(const Vec3d& v) {
  return {v.x(), v.y(), v.z()};
}
}  // namespace

void add_alignment_stats(const motion::AlignmentStats& s, AlignmentCounts& c) {
  using motion::Rejection;
  const auto n = [&s](Rejection r) { return s.rejected[static_cast<int>(r)]; };
  c.candidates += s.evaluated;
  c.rejected_reach += n(Rejection::reach);
  c.rejected_facing += n(Rejection::facing);
  c.rejected_free_space += n(Rejection::path);
  c.rejected_feet += n(Rejection::floor);
  c.rejected_subsample += n(Rejection::subset_depth) + n(Rejection::subset_inside);
  c.rejected_full += n(Rejection::depth) + n(Rejection::inside);
}

std::vector<motion::PairAlignment> align_receptacle(
    const motion::AlignmentScene& scene, int receptacle, std::span<const int> clips,
    const std::vector<motion::PreparedClip>& prepared, const motion::AlignmentOptions& options,
    AlignmentCounts& counts) {
  std::vector<motion::PairAlignment> pairs;
  for (const int clip : clips) {
    pairs.push_back(
        motion::align_clip(scene, receptacle, prepared[static_cast<std::size_t>(clip)], options));
    ++counts.pairs;
    add_alignment_stats(pairs.back().stats, counts);
  }
  return pairs;
}

std::vector<const motion::Alignment*> keep_round_robin(
    const std::vector<motion::PairAlignment>& pairs, std::int64_t max_per_receptacle) {
  std::vector<const motion::Alignment*> kept;
  const std::size_t limit =
      max_per_receptacle > 0 ? static_cast<std::size_t>(max_per_receptacle) : SIZE_MAX;
  for (std::size_t round = 0; kept.size() < limit; ++round) {
    bool any = false;
    for (const auto& p : pairs)
      if (round < p.alignments.size() && kept.size() < limit) {
        kept.push_back(&p.alignments[round]);
        any = true;
      }
    if (!any) break;
  }
  return kept;
}

ApproachRow approach_row(const motion::Alignment& a, std::int32_t receptacle) {
  ApproachRow row;
  row.receptacle = receptacle;
  row.clip = a.clip;
  row.yaw = a.yaw;
  row.translation = arr(a.translation);
  row.end_pelvis = arr(a.end_pelvis);
  row.target_point = arr(a.target);
  row.facing_error = a.facing_error;
  row.edge_distance = a.reach;
  row.max_penetration = a.diagnostics.max_penetration;
  row.inside_fraction = a.diagnostics.inside_fraction;
  row.max_sole_deviation = a.diagnostics.max_sole_deviation;
  return row;
}

void append_approach_frames(const motion::Clip& moved, ApproachRow& row,
                            std::vector<ApproachFrame>& frames) {
  row.first_frame = static_cast<std::int32_t>(frames.size());
  row.num_frames = moved.num_frames();
  for (const auto& f : moved.frames) {
    ApproachFrame af;
    af.transl = arr(f.transl);
    af.global_orient = arr(f.global_orient);
    for (int j = 0; j < body::kNumBodyJoints; ++j)
      for (int c = 0; c < 3; ++c)
        af.body_pose[static_cast<std::size_t>(3 * j + c)] = f.body[static_cast<std::size_t>(j)][c];
    frames.push_back(af);
  }
}

}  // namespace mogras::dataset
