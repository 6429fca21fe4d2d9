#include "mogras/dataset/receptacle_filter.hpp"

namespace mogras::dataset {

double covered_fraction(const scene::Receptacle& rc, const geometry::TriMesh* mesh,
                        const geometry::VoxelGrid& occupancy) {
  const float z = static_cast<float>(rc.height + kCoverProbe);
  if (mesh == nullptr || rc.faces.empty()) {
    const Vec3f probe(static_cast<float>(rc.centroid.x()), static_cast<float>(rc.centroid.y()), z);
    return occupancy.occupied(probe) ? 1.0 : 0.0;
  }
  double total = 0, covered = 0;
  for (const std::uint32_t f : rc.faces) {
    const Face& t = mesh->faces[f];
    const Vec3f& a = mesh->vertices[t[0]];
    const Vec3f& b = mesh->vertices[t[1]];
    const Vec3f& c = mesh->vertices[t[2]];
    const double area = 0.5 * (b - a).cast<double>().cross((c - a).cast<double>()).norm();
    const Vec3f m = (a + b + c) / 3.0f;
    total += area;
    if (occupancy.occupied(Vec3f(m.x(), m.y(), z))) covered += area;
  }
  return total > 0 ? covered / total : 0.0;
}

UsableReceptacles usable_receptacles(const std::vector<scene::Receptacle>& receptacles,
                                     const geometry::TriMesh* mesh,
                                     const geometry::VoxelGrid& occupancy,
                                     std::int64_t max_receptacles, double max_height,
                                     AlignmentCounts& counts) {
  UsableReceptacles used;
  for (std::size_t i = 0; i < receptacles.size(); ++i) {
    if (max_receptacles > 0 && used.receptacles.size() >= static_cast<std::size_t>(max_receptacles))
      break;
    const auto& rc = receptacles[i];
    if (rc.height > max_height) {
      ++counts.high_receptacles;
      continue;
    }
    if (covered_fraction(rc, mesh, occupancy) > kCoveredFraction) {
      ++counts.covered_receptacles;
      continue;
    }
    used.receptacles.push_back(rc);
    used.index.push_back(i);
  }
  return used;
}

}  // namespace mogras::dataset
