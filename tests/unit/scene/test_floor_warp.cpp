#include <gtest/gtest.h>

#include <cmath>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/scene/floor_warp.hpp"
#include "mogras/scene/scannet.hpp"

using mogras::scene::FloorWarp;

namespace {

FloorWarp random_warp(std::uint64_t seed) {
  mogras::Rng rng(seed);
  FloorWarp w;
  w.offset = rng.uniform(-0.1, 0.1);
  w.slope_x = rng.uniform(-0.02, 0.02);
  w.slope_y = rng.uniform(-0.02, 0.02);
  for (int i = 0; i < 3; ++i)
    w.waves.push_back(
        {rng.uniform(0.01, 0.03), rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0, 6.3)});
  w.steps.push_back({0.6, 0.8, rng.uniform(1, 3), rng.uniform(-0.03, 0.03), 0.0});
  w.steps.push_back({-0.8, 0.6, rng.uniform(-2, 0), rng.uniform(-0.03, 0.03), 0.7});
  w.noise_sigma = rng.uniform(0.003, 0.005);
  return w;
}

}  // namespace

TEST(FloorWarp, HeightKnownValues) {
  FloorWarp w;
  EXPECT_EQ(w.height(3.0, -2.0), 0.0);
  w.offset = 0.1;
  w.slope_x = 0.01;
  w.slope_y = -0.02;
  EXPECT_NEAR(w.height(2.0, 1.0), 0.1 + 0.02 - 0.02, 1e-15);
  w.waves.push_back({0.02, mogras::kPi, 0.0, 0.0});
  EXPECT_NEAR(w.height(0.5, 1.0), 0.1 + 0.005 - 0.02 + 0.02, 1e-15);
  FloorWarp s;  // sharp step at x = 2, then a ramp over [2, 3] along y
  s.steps.push_back({1, 0, 2, 0.03, 0});
  EXPECT_EQ(s.height(1.999, 0), 0.0);
  EXPECT_NEAR(s.height(2.0, 5), 0.03, 1e-15);
  EXPECT_NEAR(s.height(7.0, 5), 0.03, 1e-15);
  FloorWarp r;
  r.steps.push_back({0, 1, 2, -0.02, 1.0});
  EXPECT_EQ(r.height(0, 1.5), 0.0);
  EXPECT_NEAR(r.height(0, 2.5), -0.01, 1e-15);             // smoothstep(0.5) = 0.5
  EXPECT_NEAR(r.height(0, 2.25), -0.02 * 0.15625, 1e-15);  // 3t^2 - 2t^3 at t = 0.25
  EXPECT_NEAR(r.height(0, 3.5), -0.02, 1e-15);
  // Noise is not part of the height.
  r.noise_sigma = 0.004;
  EXPECT_NEAR(r.height(0, 3.5), -0.02, 1e-15);
}

TEST(FloorWarp, JsonRoundTripIsExact) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const FloorWarp w = random_warp(seed);
    const FloorWarp r = FloorWarp::from_json(w.to_json(), "x.json");
    EXPECT_EQ(r.offset, w.offset);
    EXPECT_EQ(r.slope_x, w.slope_x);
    EXPECT_EQ(r.slope_y, w.slope_y);
    EXPECT_EQ(r.noise_sigma, w.noise_sigma);
    ASSERT_EQ(r.waves.size(), w.waves.size());
    for (std::size_t i = 0; i < w.waves.size(); ++i) {
      EXPECT_EQ(r.waves[i].amplitude, w.waves[i].amplitude);
      EXPECT_EQ(r.waves[i].kx, w.waves[i].kx);
      EXPECT_EQ(r.waves[i].ky, w.waves[i].ky);
      EXPECT_EQ(r.waves[i].phase, w.waves[i].phase);
    }
    ASSERT_EQ(r.steps.size(), w.steps.size());
    for (std::size_t i = 0; i < w.steps.size(); ++i) {
      EXPECT_EQ(r.steps[i].nx, w.steps[i].nx);
      EXPECT_EQ(r.steps[i].ny, w.steps[i].ny);
      EXPECT_EQ(r.steps[i].d, w.steps[i].d);
      EXPECT_EQ(r.steps[i].height, w.steps[i].height);
      EXPECT_EQ(r.steps[i].width, w.steps[i].width);
    }
    EXPECT_EQ(r.to_json(), w.to_json());
  }
}

TEST(FloorWarp, JsonErrorsNameTheFile) {
  const std::string good = random_warp(3).to_json();
  auto expect_error = [](const std::string& text, const std::string& fragment) {
    try {
      FloorWarp::from_json(text, "bad.floor_truth.json");
      ADD_FAILURE() << "no error for: " << text;
    } catch (const mogras::InputError& e) {
      EXPECT_EQ(e.file(), "bad.floor_truth.json");
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("{\"offset\": 0.1, ", "malformed JSON");
  // Found by fuzz_json (tests/fuzz/): an overflowing number is a JSON error, not an escaping
  // out_of_range.
  expect_error(R"({"offset": 1e400})", "number overflow");
  expect_error("[1, 2]", "object");
  expect_error(R"({"offset": 0, "slope_x": 0, "slope_y": 0, "noise_sigma": 0, "waves": []})",
               "steps");
  expect_error(R"({"offset": "a", "slope_x": 0, "slope_y": 0, "noise_sigma": 0})", "offset");
  expect_error(
      R"({"offset": 0, "slope_x": 0, "slope_y": 0, "noise_sigma": 0, "waves": [{"kx": 1}], "steps": []})",
      "amplitude");
  expect_error(
      R"({"offset": 0, "slope_x": 0, "slope_y": 0, "noise_sigma": 0, "waves": [], "steps": [{"nx": 1, "ny": 0, "d": 0, "height": 1, "width": -1}]})",
      "width");
  expect_error(
      R"({"version": 2, "offset": 0, "slope_x": 0, "slope_y": 0, "noise_sigma": 0, "waves": [], "steps": []})",
      "version");
  EXPECT_NO_THROW(FloorWarp::from_json(good, "good.json"));
}

TEST(FloorWarp, TransformKeepsObservedHeightsConsistent) {
  mogras::Rng rng(11);
  for (int trial = 0; trial < 4; ++trial) {
    const FloorWarp w = random_warp(100 + static_cast<std::uint64_t>(trial));
    const double a = rng.uniform(-3.2, 3.2);
    mogras::Mat4d M = mogras::Mat4d::Identity();
    M.topLeftCorner<3, 3>() = Eigen::AngleAxisd(a, mogras::Vec3d::UnitZ()).toRotationMatrix();
    M.topRightCorner<3, 1>() =
        mogras::Vec3d(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-1, 1));
    const auto t = mogras::scene::transform_floor_warp(w, M);
    ASSERT_TRUE(t.has_value());
    for (int k = 0; k < 50; ++k) {
      const mogras::Vec3d p(rng.uniform(-4, 4), rng.uniform(-4, 4), 0.0);
      const mogras::Vec3d q = (M * p.homogeneous()).head<3>();
      EXPECT_NEAR(t->height(q.x(), q.y()), w.height(p.x(), p.y()) + M(2, 3), 1e-12);
    }
    EXPECT_EQ(t->noise_sigma, w.noise_sigma);
  }
  mogras::Mat4d tilt = mogras::Mat4d::Identity();
  tilt.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.1, mogras::Vec3d::UnitX()).toRotationMatrix();
  EXPECT_FALSE(mogras::scene::transform_floor_warp(random_warp(1), tilt).has_value());
  mogras::Mat4d scale = mogras::Mat4d::Identity();
  scale(0, 0) = 2.0;
  EXPECT_FALSE(mogras::scene::transform_floor_warp(random_warp(1), scale).has_value());
}
