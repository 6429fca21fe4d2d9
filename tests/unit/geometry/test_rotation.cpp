#include <gtest/gtest.h>

#include <cmath>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/geometry/rotation.hpp"

using namespace mogras;
using namespace mogras::geometry;

namespace {
Vec3d random_unit(Rng& rng) {
  return Vec3d(rng.normal(), rng.normal(), rng.normal()).normalized();
}
Mat3d angle_axis(const Vec3d& t) {
  const double a = t.norm();
  return a > 0 ? Mat3d(Eigen::AngleAxisd(a, t / a)) : Mat3d::Identity();
}
}  // namespace

TEST(Rotation, RodriguesMatchesAngleAxisAtAllScales) {
  Rng rng(3);
  for (double angle : {0.0, 1e-12, 1e-7, 1e-3, 0.0099, 0.0101, 0.5, 2.0, 3.1, kPi}) {
    for (int i = 0; i < 5; ++i) {
      const Vec3d t = angle * random_unit(rng);
      EXPECT_LT((rodrigues(t) - angle_axis(t)).cwiseAbs().maxCoeff(), 1e-15) << angle;
    }
  }
  // Right-hand rule: +90 degrees about +Z takes +X to +Y.
  EXPECT_LT((rodrigues(Vec3d(0, 0, kPi / 2)) * Vec3d(1, 0, 0) - Vec3d(0, 1, 0)).norm(), 1e-15);
}

TEST(Rotation, DerivativeMatchesFiniteDifferences) {
  Rng rng(4);
  for (double angle : {0.0, 1e-9, 1e-5, 0.005, 0.3, 1.5, 3.0}) {
    const Vec3d t = angle * random_unit(rng);
    const auto d = rodrigues_derivative(t);
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      Vec3d tp = t, tm = t;
      tp[i] += h;
      tm[i] -= h;
      const Mat3d fd = (rodrigues(tp) - rodrigues(tm)) / (2 * h);
      EXPECT_LT((d[i] - fd).cwiseAbs().maxCoeff(), 1e-8) << angle << " axis " << i;
    }
    // At zero the derivative is the generator [e_i]x.
    if (angle == 0.0) {
      for (int i = 0; i < 3; ++i) EXPECT_LT((d[i] - skew(Vec3d::Unit(i))).norm(), 1e-15);
    }
  }
}

TEST(Rotation, LogarithmRoundTripIncludingNearPi) {
  Rng rng(5);
  for (double angle : {0.0, 1e-12, 1e-6, 0.0099, 0.3, 2.0, 2.5, kPi - 1e-3, kPi - 1e-8}) {
    for (int i = 0; i < 10; ++i) {
      const Vec3d t = angle * random_unit(rng);
      const Vec3d back = axis_angle(rodrigues(t));
      EXPECT_LT((back - t).norm(), 1e-9 + 1e-7 * (angle > 3 ? 1 : 0)) << angle;
      EXPECT_LT((rodrigues(back) - rodrigues(t)).cwiseAbs().maxCoeff(), 1e-14) << angle;
    }
  }
  // Exactly pi: either sign of the axis is the same rotation.
  const Vec3d pi_x = axis_angle(rodrigues(Vec3d(kPi, 0, 0)));
  EXPECT_NEAR(pi_x.norm(), kPi, 1e-12);
  EXPECT_NEAR(std::abs(pi_x.x()), kPi, 1e-12);
  EXPECT_THROW(axis_angle(2.0 * Mat3d::Identity()), Error);
  EXPECT_THROW(axis_angle(-Mat3d::Identity()), Error);
  const Vec3d a(0.3, -0.2, 0.9), b(-1.1, 0.4, 0.2);
  EXPECT_LT((rodrigues(compose(a, b)) - rodrigues(a) * rodrigues(b)).norm(), 1e-14);
}
