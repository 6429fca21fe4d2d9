#include "mogras/grasp/grasp_template.hpp"

#include <algorithm>
#include <string>

#include "mogras/core/error.hpp"

namespace mogras::grasp {

std::string_view to_string(GraspKind kind) {
  switch (kind) {
    case GraspKind::kPower:
      return "power";
    case GraspKind::kTripod:
      return "tripod";
    case GraspKind::kPinch:
      return "pinch";
  }
  return "unknown";
}

GraspKind parse_grasp_kind(std::string_view name, std::string_view key) {
  if (name == "power") return GraspKind::kPower;
  if (name == "tripod") return GraspKind::kTripod;
  if (name == "pinch") return GraspKind::kPinch;
  throw ConfigError(std::string(key) + ": expected \"power\", \"tripod\" or \"pinch\", got \"" +
                    std::string(name) + "\"");
}

GraspTemplate make_template(GraspKind kind) {
  using body::Finger;
  GraspTemplate t;
  t.kind = kind;
  auto set = [&](Finger f) { t.fingers[static_cast<int>(f)] = true; };
  switch (kind) {
    case GraspKind::kPower:
      t.fingers.fill(true);
      t.palm = true;
      break;
    case GraspKind::kTripod:
      set(Finger::kThumb);
      set(Finger::kIndex);
      set(Finger::kMiddle);
      break;
    case GraspKind::kPinch:
      set(Finger::kThumb);
      set(Finger::kIndex);
      break;
  }
  return t;
}

double grasp_width(const Box3d& bounds) {
  Vec3d e = bounds.size();
  std::sort(e.data(), e.data() + 3);
  return e[1];
}

GraspKind choose_grasp_kind(const Box3d& object_bounds, const TemplateChoiceOptions& options) {
  const double w = grasp_width(object_bounds);
  if (w <= options.pinch_max_width) return GraspKind::kPinch;
  if (w <= options.tripod_max_width) return GraspKind::kTripod;
  return GraspKind::kPower;
}

Vec3d horizontal_approach(const Vec3d& from, const Vec3d& to) {
  Vec3d d(to.x() - from.x(), to.y() - from.y(), 0.0);
  const double n = d.norm();
  return n > 1e-12 ? Vec3d(d / n) : Vec3d::UnitX();
}

}  // namespace mogras::grasp
