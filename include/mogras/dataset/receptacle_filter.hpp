#pragma once
// Which of a scene's receptacles the approach stage uses: the first max_receptacles (all when
// 0), in scene order, of those at most max_height high and not covered. A receptacle is covered
// when more than kCoveredFraction of its area lies under occupied space: the occupancy voxel
// kCoverProbe above each of its faces' centroids (at the receptacle's height), weighted by the
// face area. With the column fill, a lower shelf board lies inside occupied space, so no grasp
// there could be free of scene penetration; a table with a lamp on one corner is not covered.
// Without the mesh or faces, the one probe above the receptacle's centroid decides (that
// centroid can lie off the surface: an L-shaped desk, a table cut by a partial scan). Receptacles
// after the first max_receptacles usable ones are not looked at (nor counted). Rules of the whole
// approach stage: docs/approaches.md.
#include <cstdint>
#include <vector>

#include "mogras/dataset/scene_record.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/geometry/voxel_grid.hpp"
#include "mogras/scene/receptacles.hpp"

namespace mogras::dataset {

/// m above a receptacle's surface where its area must be free (else it is covered).
inline constexpr double kCoverProbe = 0.1;
/// A receptacle with more than this fraction of its area under occupied space is covered.
inline constexpr double kCoveredFraction = 0.5;

struct UsableReceptacles {
  std::vector<scene::Receptacle> receptacles;  ///< in scene order
  std::vector<std::uint64_t> index;            ///< each one's index among the scene's receptacles
};

/// Applies the rule above; counts the receptacles left out in counts.high_receptacles and
/// counts.covered_receptacles.
/// `mesh`: the scene mesh the receptacles' faces index (nullptr: the centroid probe).
UsableReceptacles usable_receptacles(const std::vector<scene::Receptacle>& receptacles,
                                     const geometry::TriMesh* mesh,
                                     const geometry::VoxelGrid& occupancy,
                                     std::int64_t max_receptacles, double max_height,
                                     AlignmentCounts& counts);
/// The fraction of the receptacle's area under occupied space (the rule above).
double covered_fraction(const scene::Receptacle& rc, const geometry::TriMesh* mesh,
                        const geometry::VoxelGrid& occupancy);

}  // namespace mogras::dataset
