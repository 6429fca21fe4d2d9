#pragma once
// Grasp templates: which parts of the right hand touch the object. Each finger in the contact
// set contributes its fingertip contact vertex (body::VertexGroups::fingertip_contact), the
// palm its centre vertex.
//   power:  all five fingers and the palm (objects wider than tripod_max_width)
//   tripod: thumb, index and middle fingertips (pinch_max_width < width <= tripod_max_width)
//   pinch:  thumb and index fingertips (width <= pinch_max_width)
// The width of an object is the middle one of its three bounding-box extents (the span a
// hand closes around: a long thin object is grasped across its thin axes).
// The approach direction is the unit direction the palm moves along toward the object (the
// palm normal is aligned with it); by default horizontal, from the body's root to the object.
#include <array>
#include <string_view>

#include "mogras/body/skeleton.hpp"
#include "mogras/core/types.hpp"
#include "mogras/geometry/mesh.hpp"

namespace mogras::grasp {

enum class GraspKind { power, tripod, pinch };
std::string_view to_string(GraspKind kind);
/// "power", "tripod" or "pinch"; throws mogras::ConfigError(key) otherwise.
GraspKind parse_grasp_kind(std::string_view name, std::string_view key = "grasp.template");

struct GraspTemplate {
  GraspKind kind = GraspKind::power;
  std::array<bool, 5> fingers{};  ///< indexed by body::Finger
  bool palm = false;
};

GraspTemplate make_template(GraspKind kind);

struct TemplateChoiceOptions {
  double pinch_max_width = 0.03;   ///< m
  double tripod_max_width = 0.06;  ///< m
};

/// The middle bounding-box extent of a box.
double grasp_width(const Box3d& bounds);
GraspKind choose_grasp_kind(const Box3d& object_bounds, const TemplateChoiceOptions& options = {});

/// Horizontal unit vector from `from` to `to` (z dropped); +X if they coincide horizontally.
Vec3d horizontal_approach(const Vec3d& from, const Vec3d& to);

}  // namespace mogras::grasp
