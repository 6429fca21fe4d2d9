// The built-in body's shape coefficients move the regressed joints as rest_pose() of the
// changed shape (so betas mean the same for the skin and the skeleton).
#include <gtest/gtest.h>

#include "mogras/body/lbs.hpp"
#include "mogras/body/rest_pose.hpp"
#include "mogras/body/skin.hpp"

using namespace mogras;
using namespace mogras::body;

TEST(BuiltinShape, BetasMoveJointsLikeTheRestPose) {
  const BodyModel m = make_builtin_body();
  ASSERT_EQ(m.num_betas(), 4);
  for (int b = 0; b < 4; ++b) {
    std::vector<double> betas(4, 0.0);
    betas[static_cast<std::size_t>(b)] = 1.0;
    const auto shaped = shape_body(m, betas);
    const RestPose want = rest_pose(shape_from_betas(betas));
    const RestPose base = rest_pose(RestShape{});
    double err = 0, moved = 0;
    for (int j = 0; j < kNumJoints; ++j) {
      const auto ju = static_cast<std::size_t>(j);
      err = std::max(err, (shaped.joints[ju] - want.joints[ju]).norm());
      moved = std::max(moved, (want.joints[ju] - base.joints[ju]).norm());
    }
    // Girth (b = 1) moves no rest joint; the others move joints by centimetres.
    if (b == 1) {
      EXPECT_LT(moved, 1e-9);
    } else {
      EXPECT_GT(moved, 0.01) << "beta " << b;
    }
    // Measured: 0.9 / 3.5 / 1.2 / 0.3 mm (girth pushes the regressor's vertex ring outwards
    // unevenly).
    const double bound[4] = {1e-3, 5e-3, 2e-3, 2e-3};
    EXPECT_LT(err, bound[b]) << "beta " << b << " moved " << moved << " err " << err;
  }
}
