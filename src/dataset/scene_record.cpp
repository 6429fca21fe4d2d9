#include "mogras/dataset/scene_record.hpp"

#include <cmath>

#include "mogras/body/skeleton.hpp"
#include "mogras/core/bytes.hpp"

namespace mogras::dataset {

const char* sequence_drop_name(SequenceDrop d) {
  switch (d) {
    case SequenceDrop::kept:
      return "kept";
    case SequenceDrop::grasp_limits:
      return "grasp_limits";
    case SequenceDrop::backward:
      return "backward";
    case SequenceDrop::infill_infeasible:
      return "infill_infeasible";
    case SequenceDrop::scene_penetration:
      return "scene_penetration";
    case SequenceDrop::object_penetration:
      return "object_penetration";
    case SequenceDrop::floor_penetration:
      return "floor_penetration";
    case SequenceDrop::foot_floating:
      return "foot_floating";
    case SequenceDrop::foot_skating:
      return "foot_skating";
    case SequenceDrop::velocity_jump:
      return "velocity_jump";
  }
  return "unknown";
}

void split_pose(const body::FullPose& p, std::array<double, 3>& transl,
                std::array<double, 3>& global_orient, std::array<double, 63>& body_pose,
                std::array<double, 45>& left_hand_pose, std::array<double, 45>& right_hand_pose) {
  for (int c = 0; c < 3; ++c) {
    transl[static_cast<std::size_t>(c)] = p.transl[c];
    global_orient[static_cast<std::size_t>(c)] = p.rotations[0][c];
  }
  for (int j = 0; j < body::kNumBodyJoints; ++j)
    for (int c = 0; c < 3; ++c)
      body_pose[static_cast<std::size_t>(3 * j + c)] =
          p.rotations[static_cast<std::size_t>(1 + j)][c];
  for (int j = 0; j < body::kNumHandJoints; ++j)
    for (int c = 0; c < 3; ++c) {
      left_hand_pose[static_cast<std::size_t>(3 * j + c)] =
          p.rotations[static_cast<std::size_t>(body::kLeftHandJoints.begin + j)][c];
      right_hand_pose[static_cast<std::size_t>(3 * j + c)] =
          p.rotations[static_cast<std::size_t>(body::kRightHandJoints.begin + j)][c];
    }
}

SceneSummary summarize_scene(const scene::Scene& s) {
  SceneSummary out;
  out.num_vertices = static_cast<std::int64_t>(s.mesh.num_vertices());
  out.num_faces = static_cast<std::int64_t>(s.mesh.num_faces());
  out.num_instances = static_cast<std::int64_t>(s.instances.size());
  out.invalid_labels = static_cast<std::int64_t>(s.invalid_label_count);
  const Box3d b = s.mesh.bounds();
  for (int k = 0; k < 3; ++k) {
    out.bbox_min[k] = b.empty() ? 0.0 : b.lo[k];
    out.bbox_max[k] = b.empty() ? 0.0 : b.hi[k];
    out.translation[k] = s.translation_applied[k];
  }
  // Floor statistics in double with a two-pass variance (exact to rounding, order-fixed).
  double sum = 0, sum_abs = 0, zmin = INFINITY, zmax = -INFINITY;
  std::int64_t n = 0;
  for (std::size_t i = 0; i < s.labels.size(); ++i) {
    const auto l = s.labels[i];
    if (scene::is_valid_label(l)) ++out.label_histogram[l];
    if (!scene::is_floor(l)) continue;
    const double z = s.mesh.vertices[i].z();
    sum += z;
    sum_abs += std::abs(z);
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
    ++n;
  }
  out.floor_vertices = n;
  if (n > 0) {
    const double mean = sum / static_cast<double>(n);
    double ss = 0;
    for (std::size_t i = 0; i < s.labels.size(); ++i)
      if (scene::is_floor(s.labels[i])) {
        const double d = s.mesh.vertices[i].z() - mean;
        ss += d * d;
      }
    out.floor_z_mean = mean;
    out.floor_z_std = std::sqrt(ss / static_cast<double>(n));
    out.floor_abs_z_mean = sum_abs / static_cast<double>(n);
    out.floor_z_min = zmin;
    out.floor_z_max = zmax;
  }
  return out;
}

RowCounts row_counts(const SceneResult& r) {
  if (r.stored.stripped) return r.stored.counts;
  return {static_cast<std::int64_t>(r.approach_frames.size()),
          static_cast<std::int64_t>(r.grasp_contacts.size()),
          static_cast<std::int64_t>(r.sequence_frames.size()),
          static_cast<std::int64_t>(r.sequence_contacts.size())};
}

void strip_rows(SceneResult& r, std::string file, std::int64_t offset, std::int64_t bytes) {
  r.stored.counts = row_counts(r);
  r.stored.stripped = true;
  r.stored.file = std::move(file);
  r.stored.offset = offset;
  r.stored.bytes = bytes;
  std::vector<ApproachFrame>().swap(r.approach_frames);
  std::vector<std::uint32_t>().swap(r.grasp_contacts);
  std::vector<SequenceFrame>().swap(r.sequence_frames);
  std::vector<std::uint32_t>().swap(r.sequence_contacts);
}

void serialize(const SceneResult& r, std::vector<std::uint8_t>& out) {
  ByteWriter w;
  w.put(r.index);
  w.put(r.id);
  w.put(r.source);
  w.put(r.split);
  w.put<std::uint8_t>(r.skipped ? 1 : 0);
  w.put(r.skip_stage);
  w.put(r.skip_reason);
  w.put(r.summary);
  w.put(r.floor);
  w.put(r.floor_windows);
  w.put(r.collision);
  w.put(r.receptacles);
  w.put(r.alignment);
  w.put(r.approaches);
  w.put(r.approach_frames);
  w.put(r.grasps);
  w.put(r.grasp_contacts);
  w.put(r.sequences);
  w.put(r.sequence_frames);
  w.put(r.sequence_contacts);
  w.put(r.augmentations);
  w.put(r.augmentation_points);
  w.put(r.times);
  w.put<std::uint8_t>(r.stored.stripped ? 1 : 0);
  w.put(r.stored.counts);
  w.put(r.stored.file);
  w.put(r.stored.offset);
  w.put(r.stored.bytes);
  out.insert(out.end(), w.bytes().begin(), w.bytes().end());
}

std::vector<SceneResult> deserialize_results(std::span<const std::uint8_t> bytes) {
  std::vector<SceneResult> out;
  ByteReader rd(bytes);
  while (!rd.done()) {
    SceneResult r;
    r.index = rd.get<std::int64_t>();
    rd.get(r.id);
    rd.get(r.source);
    r.split = rd.get<std::uint8_t>();
    r.skipped = rd.get<std::uint8_t>() != 0;
    rd.get(r.skip_stage);
    rd.get(r.skip_reason);
    r.summary = rd.get<SceneSummary>();
    r.floor = rd.get<FloorSummary>();
    rd.get(r.floor_windows);
    r.collision = rd.get<CollisionSummary>();
    rd.get(r.receptacles);
    r.alignment = rd.get<AlignmentCounts>();
    rd.get(r.approaches);
    rd.get(r.approach_frames);
    rd.get(r.grasps);
    rd.get(r.grasp_contacts);
    rd.get(r.sequences);
    rd.get(r.sequence_frames);
    rd.get(r.sequence_contacts);
    rd.get(r.augmentations);
    rd.get(r.augmentation_points);
    r.times = rd.get<StageTimes>();
    r.stored.stripped = rd.get<std::uint8_t>() != 0;
    r.stored.counts = rd.get<RowCounts>();
    rd.get(r.stored.file);
    r.stored.offset = rd.get<std::int64_t>();
    r.stored.bytes = rd.get<std::int64_t>();
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace mogras::dataset
