#pragma once
// What the grasp residuals need of a body model, derived once per (model, betas) and shared
// read-only by every problem of a batch:
// - the shaped rest body and the vertex groups (body/vertex_groups.hpp);
// - contact vertices of the right hand: fingertip_contact per finger and the palm centre (the
//   right palm vertex nearest to the palm vertices' centroid, at rest);
// - the rest palm normal of the right hand (normalised mean rest normal of its palm
//   vertices; -Y at rest for SMPL-X's T-pose);
// - hand vertices: every right-hand vertex (object penetration);
// - body vertices: the collision subset without right-hand vertices (object penetration);
// - sole samples: up to `sole_samples` vertices per sole by farthest-point sampling among the
//   sole vertices within sole_flat_tolerance of the sole's lowest rest vertex (the flat part);
// - capsules per bone (segment between two posed joints, radius = capsule_radius_scale x the
//   median rest distance of the bone's dominant vertices to the segment) and the pairs tested
//   for self-penetration: each forearm and hand against the lower and upper torso, thigh
//   against thigh, shin against shin;
// - masses per joint for the centre of mass: segment masses (fractions of body mass after de
//   Leva 1996) split evenly between the segment's two end joints, normalised to sum 1.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/vertex_groups.hpp"

namespace mogras::grasp {

struct Capsule {
  int a = 0, b = 0;     ///< joints: the axis runs from posed joint a to posed joint b
  double radius = 0.0;  ///< m
};

struct GraspBodyOptions {
  body::VertexGroupOptions groups;
  int sole_samples = 12;               ///< per foot
  double sole_flat_tolerance = 0.002;  ///< m above the sole's lowest rest vertex
  double capsule_radius_scale = 0.8;
};

struct GraspBody {
  const body::BodyModel* model = nullptr;  ///< not owned; must outlive the GraspBody
  body::ShapedBody shaped;
  body::VertexGroups groups;
  std::array<std::uint32_t, 5> fingertip_contact{};  ///< right hand, by body::Finger
  std::uint32_t palm_centre = 0;
  Vec3d palm_normal_rest = -Vec3d::UnitY();
  body::VertexList hand_vertices, body_vertices, sole_vertices, collision_vertices;
  std::vector<Capsule> capsules;
  std::vector<std::array<int, 2>> capsule_pairs;      ///< indices into capsules
  std::array<double, body::kNumJoints> joint_mass{};  ///< sums to 1
};

GraspBody make_grasp_body(const body::BodyModel& model, std::span<const double> betas = {},
                          const GraspBodyOptions& options = {});

/// The same with the vertex groups already made (make_vertex_groups(model, options.groups),
/// e.g. another GraspBody's of this model): a body per clip shape without remaking them.
GraspBody make_grasp_body(const body::BodyModel& model, const body::VertexGroups& groups,
                          std::span<const double> betas, const GraspBodyOptions& options = {});

/// Closest points of segments [p0, p1] and [q0, q1]: parameters s, t in [0, 1]; returns the
/// distance. Degenerate segments are handled.
double segment_distance(const Vec3d& p0, const Vec3d& p1, const Vec3d& q0, const Vec3d& q1,
                        double& s, double& t);

}  // namespace mogras::grasp
