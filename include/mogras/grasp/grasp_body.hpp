#pragma once
// What the grasp residuals need of a body model, derived once per (model, betas) and shared
// read-only by every problem of a batch: the shaped rest body, vertex groups, right-hand
// contact vertices, collision and sole samples, capsules for self-penetration, joint masses.
// Details: docs/grasp.md; the rules in full at the top of grasp/grasp_body.cpp.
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
