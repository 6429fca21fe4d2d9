#pragma once
// Vertex groups of a body model (hands, palms, fingertips, soles, feet and lower legs, head
// with a gaze ray, a spread-out collision subset), derived from its skinning weights and rest
// geometry, so they exist for the built-in body and for real SMPL-X files alike. The rules
// are listed at VertexGroups. See docs/body.md, "Vertex groups".
#include <array>
#include <cstdint>
#include <vector>

#include "mogras/body/lbs.hpp"

namespace mogras::body {

struct VertexGroupOptions {
  double palm_cos = 0.5;
  double tip_fraction = 0.4;
  double sole_cos = 0.7;
  double sole_height = 0.012;  ///< m
  int collision_vertices = 1000;
};

using VertexList = std::vector<std::uint32_t>;

/// Rules, at the rest pose in SMPL-X's canonical frame (+Y up, facing +Z, T-pose with the palms
/// down), with d(v) the joint of largest weight of vertex v and n(v) its area-weighted normal:
/// - hand[s]: d(v) is the wrist or a finger joint of side s.
/// - palm[s]: d(v) is the wrist of s, v lies beyond the wrist along the arm (|x| > |x_wrist|)
///   and n(v) . (-Y) >= palm_cos (the palm faces down at rest).
/// - fingertips[s][f]: d(v) is the distal joint (finger3) of finger f and v lies in the outer
///   `tip_fraction` of those vertices' extent along the distal segment direction.
/// - fingertip_contact[s][f]: the fingertip vertex whose normal points most toward the palm
///   side (-Y for the four fingers; for the thumb, toward the index finger's base joint).
/// - soles[s]: d(v) is the ankle or foot of s, n(v) . (-Y) >= sole_cos and v within
///   `sole_height` of the lowest such vertex.
/// - feet_lower_legs[s]: d(v) is the knee, ankle or foot of s (SMPL-X weights the shin to the
///   knee joint).
/// - head: d(v) is the head, jaw or an eye. The gaze ray starts midway between the eye joints
///   and points along the head joint's +Z (forward at rest).
/// - collision: `collision_vertices` vertices spread over the body by farthest-point sampling
///   (deterministic: starts from the vertex of largest y), for collision residuals.
/// Every list is sorted and duplicate-free.
struct VertexGroups {
  std::array<VertexList, 2> hand, palm, soles, feet_lower_legs;  ///< [Side]
  std::array<std::array<VertexList, 5>, 2> fingertips;           ///< [Side][Finger]
  std::array<std::array<std::uint32_t, 5>, 2> fingertip_contact{};
  VertexList head;
  Vec3d gaze_origin_rest = Vec3d::Zero();  ///< rest position, between the eyes
  int gaze_joint = 15;                     ///< the head; gaze = its rotation applied to +Z
  VertexList collision;
  /// Every vertex once, ordered so that runs of kSpatialChunk consecutive entries lie close
  /// together on the body in any pose: by dominant joint, then along a Morton curve of 2 cm
  /// cells of the rest pose (ties by index). Lets a per-vertex test decide a whole run by its
  /// bounding box (eval::ScenePenetrationField::measure).
  VertexList spatial;
  static constexpr std::size_t kSpatialChunk = 64;
};

/// Throws mogras::Error naming the model if a group comes out empty (a model that is not an
/// SMPL-X-like human).
VertexGroups make_vertex_groups(const BodyModel& model, const VertexGroupOptions& options = {});

/// Area-weighted vertex normals of the rest mesh (unit length; zero for isolated vertices).
std::vector<Vec3d> rest_vertex_normals(const BodyModel& model);

}  // namespace mogras::body
