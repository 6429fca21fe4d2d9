#pragma once
// Which of a scene's receptacles the approach stage uses: the first max_receptacles (all when
// 0), in scene order, of those at most max_height high and not covered. A receptacle is covered
// when the occupancy voxel kCoverProbe above its centroid (at its height) is occupied: with the
// column fill, a lower shelf board lies inside occupied space, so no grasp there could be free
// of scene penetration. Receptacles after the first max_receptacles usable ones are not looked
// at (nor counted). Rules of the whole approach stage: docs/approaches.md.
#include <cstdint>
#include <vector>

#include "mogras/dataset/scene_record.hpp"
#include "mogras/geometry/voxel_grid.hpp"
#include "mogras/scene/receptacles.hpp"

namespace mogras::dataset {

/// m above a receptacle's surface where its centroid must be free (else it is covered).
inline constexpr double kCoverProbe = 0.1;

struct UsableReceptacles {
  std::vector<scene::Receptacle> receptacles;  ///< in scene order
  std::vector<std::uint64_t> index;            ///< each one's index among the scene's receptacles
};

/// Applies the rule above; counts the receptacles left out in counts.high_receptacles and
/// counts.covered_receptacles.
UsableReceptacles usable_receptacles(const std::vector<scene::Receptacle>& receptacles,
                                     const geometry::VoxelGrid& occupancy,
                                     std::int64_t max_receptacles, double max_height,
                                     AlignmentCounts& counts);

}  // namespace mogras::dataset
