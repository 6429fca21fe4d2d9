#include "mogras/grasp/grasp_template.hpp"

#include <algorithm>
#include <string>

#include "mogras/core/error.hpp"

namespace mogras::grasp {

std::string_view to_string(GraspKind kind) {
  switch (kind) {
    case GraspKind::power:
      return "power";
    case GraspKind::tripod:
      return "tripod";
    case GraspKind::pinch:
      return "pinch";
  }
  return "unknown";
}

GraspKind parse_grasp_kind(std::string_view name, std::string_view key) {
  if (name == "power") return GraspKind::power;
  if (name == "tripod") return GraspKind::tripod;
  if (name == "pinch") return GraspKind::pinch;
  throw ConfigError(std::string(key) + ": expected \"power\", \"tripod\" or \"pinch\", got \"" +
                    std::string(name) + "\"");
}

GraspTemplate make_template(GraspKind kind) {
  using body::Finger;
  GraspTemplate t;
  t.kind = kind;
  auto set = [&](Finger f) { t.fingers[static_cast<int>(f)] = true; };
  switch (kind) {
    case GraspKind::power:
      t.fingers.fill(true);
      t.palm = true;
      break;
    case GraspKind::tripod:
      set(Finger::thumb);
      set(Finger::index);
      set(Finger::middle);
      break;
    case GraspKind::pinch:
      set(Finger::thumb);
      set(Finger::index);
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
  if (w <= options.pinch_max_width) return GraspKind::pinch;
  if (w <= options.tripod_max_width) return GraspKind::tripod;
  return GraspKind::power;
}

Vec3d horizontal_approach(const Vec3d& from, const Vec3d& to) {
  Vec3d d(to.x() - from.x(), to.y() - from.y(), 0.0);
  const double n = d.norm();
  return n > 1e-12 ? Vec3d(d / n) : Vec3d::UnitX();
}

}  // namespace mogras::grasp
