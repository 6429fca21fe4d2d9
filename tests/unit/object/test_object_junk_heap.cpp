// Object SDFs built while every allocation starts as junk (tests/support/junk_heap.cpp).
// Regression: the edge pseudonormals once started from uninitialised memory (an Eigen
// vector value-initialised by unordered_map::operator[]), so voxels whose closest feature is
// an edge took their sign from old heap contents: the same mesh gave another SDF after other
// work, and runs with different MPI layouts disagreed on a few grasps.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/object/object.hpp"
#include "mogras/object/procedural_objects.hpp"

namespace mogras::object {
namespace {

class JunkHeapSdf : public ::testing::TestWithParam<std::string> {};

TEST_P(JunkHeapSdf, EveryBandVoxelHasTheSignOfTheExactDistance) {
  const auto mesh = make_builtin_mesh(GetParam());
  ObjectOptions opt;
  opt.sdf_voxel_size = 0.003;
  SdfStats stats;
  const auto sdf = signed_distance_field(mesh, opt, &stats);
  ASSERT_EQ(stats.sign, SignMethod::pseudonormal);
  geometry::MeshPredicates pred(mesh);
  const auto& d = sdf.dims();
  const double h = sdf.voxel_size();
  int checked = 0, wrong = 0;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i) {
        const double v = sdf.at(i, j, k);
        ASSERT_TRUE(std::isfinite(v)) << i << " " << j << " " << k;
        if (std::abs(v) > opt.exact_band || std::abs(v) < 1e-5) continue;
        const double e = pred.signed_distance(sdf.origin() + h * Vec3d(i + 0.5, j + 0.5, k + 0.5));
        ++checked;
        wrong += (v < 0) != (e < 0);
      }
  EXPECT_GT(checked, 5000);
  EXPECT_EQ(wrong, 0) << "of " << checked << " band voxels";
}

// Shapes with creases and a handle: many voxels whose closest feature is an edge.
INSTANTIATE_TEST_SUITE_P(Shapes, JunkHeapSdf,
                         ::testing::Values("mug", "box", "pyramid", "torus", "wine_glass"));

}  // namespace
}  // namespace mogras::object
