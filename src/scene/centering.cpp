#include "mogras/scene/centering.hpp"

#include "mogras/scene/scannet.hpp"

namespace mogras::scene {

bool center_on_floor(Scene& s) {
  Vec3d sum = Vec3d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.labels.size() && i < s.mesh.vertices.size(); ++i)
    if (is_floor(s.labels[i])) {
      sum += s.mesh.vertices[i].cast<double>();
      ++n;
    }
  if (n == 0) return false;
  const Vec3d t = -sum / static_cast<double>(n);
  for (auto& v : s.mesh.vertices) v = (v.cast<double>() + t).cast<float>();
  s.translation_applied += t;
  if (s.floor_truth) {
    Mat4d T = Mat4d::Identity();
    T.topRightCorner<3, 1>() = t;
    s.floor_truth = transform_floor_warp(*s.floor_truth, T);
  }
  return true;
}

}  // namespace mogras::scene
