#include "mogras/dataset/receptacle_filter.hpp"

namespace mogras::dataset {

UsableReceptacles usable_receptacles(const std::vector<scene::Receptacle>& receptacles,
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
    const Vec3f probe(static_cast<float>(rc.centroid.x()), static_cast<float>(rc.centroid.y()),
                      static_cast<float>(rc.height + kCoverProbe));
    if (occupancy.occupied(probe)) {
      ++counts.covered_receptacles;
      continue;
    }
    used.receptacles.push_back(rc);
    used.index.push_back(i);
  }
  return used;
}

}  // namespace mogras::dataset
