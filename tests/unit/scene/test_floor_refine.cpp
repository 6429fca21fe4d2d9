// Floor refinement: known answers on hand-made floors (exact plane, piecewise-planar floor,
// hole, outliers, no floor, unaligned scan), procedural rooms with a known warp (noise-level
// floors, furniture shape kept), reference vs optimised, thread independence, and the
// Table 1 quality targets on 20 procedural rooms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/scene/floor_refine.hpp"
#include "mogras/scene/procedural.hpp"

using namespace mogras;
using namespace mogras::scene;

namespace {

using HeightFn = std::function<double(double, double)>;

// A grid of (nx + 1) x (ny + 1) vertices with spacing h over [0, nx h] x [0, ny h], z = f(x, y),
// one label; two triangles per cell.
void add_grid(Scene& s, int nx, int ny, double h, const HeightFn& f, Label l, int inst) {
  const auto base = static_cast<std::uint32_t>(s.mesh.vertices.size());
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = i * h, y = j * h;
      s.mesh.vertices.push_back(Vec3f(float(x), float(y), float(f(x, y))));
      s.labels.push_back(l);
      s.instance.push_back(inst);
    }
  const auto row = static_cast<std::uint32_t>(nx + 1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::uint32_t a = base + std::uint32_t(j) * row + std::uint32_t(i);
      s.mesh.faces.push_back({a, a + 1, a + row + 1});
      s.mesh.faces.push_back({a, a + row + 1, a + row});
    }
}

// The surface points of an axis-aligned box [x0, x0 + sx] x [y0, y0 + sy] x [0, sz] sampled
// every `step`, each lifted by f(x, y) (a warp moves furniture with the floor).
void add_box(Scene& s, double x0, double y0, double sx, double sy, double sz, double step,
             const HeightFn& f, int inst) {
  const int nx = int(std::ceil(sx / step)), ny = int(std::ceil(sy / step)),
            nz = int(std::ceil(sz / step));
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const bool surface = i == 0 || j == 0 || k == 0 || i == nx || j == ny || k == nz;
        if (!surface) continue;
        const double x = x0 + sx * i / nx, y = y0 + sy * j / ny, z = sz * k / nz;
        s.mesh.vertices.push_back(Vec3f(float(x), float(y), float(z + f(x, y))));
        s.labels.push_back(nyu40::cabinet);
        s.instance.push_back(inst);
      }
  s.instances.push_back({inst, inst, "cabinet", nyu40::cabinet});
}

// Floor over [0, X] x [0, Y] with spacing h and height f, plus two boxes moved by f.
Scene synthetic(double X, double Y, double h, const HeightFn& f, bool furniture = true) {
  Scene s;
  s.id = "synthetic";
  s.source = "test";
  add_grid(s, int(std::lround(X / h)), int(std::lround(Y / h)), h, f, nyu40::floor, -1);
  if (furniture) {
    add_box(s, 0.5, 0.5, 0.8, 0.5, 1.8, 0.05, f, 0);
    add_box(s, X - 1.5, Y - 1.2, 1.0, 0.6, 0.75, 0.05, f, 1);
  }
  return s;
}

FloorRefineOptions single_window(bool coarse) {
  FloorRefineOptions o;
  o.window_size = 64;
  o.window_stride = 32;
  o.coarse_alignment = coarse;
  return o;
}

double max_abs_floor_z(const Scene& s) {
  double m = 0;
  for (std::size_t i = 0; i < s.num_vertices(); ++i)
    if (is_floor(s.labels[i])) m = std::max(m, std::abs(double(s.mesh.vertices[i].z())));
  return m;
}

// Largest change of pairwise distance within each instance (not floor-labelled) between
// `ref_positions` (e.g. the true geometry) and `after`, over up to 400 sampled pairs each.
double distortion(const Scene& after, const std::vector<Vec3d>& ref_positions) {
  std::map<int, std::vector<std::size_t>> inst;
  for (std::size_t i = 0; i < after.num_vertices(); ++i)
    if (after.instance[i] >= 0 && !is_floor(after.labels[i])) inst[after.instance[i]].push_back(i);
  double worst = 0;
  Rng rng({2024, 11});
  for (const auto& [id, v] : inst)
    for (int k = 0; k < 400; ++k) {
      const auto a = v[std::size_t(rng.uniform_int(0, std::int64_t(v.size()) - 1))];
      const auto b = v[std::size_t(rng.uniform_int(0, std::int64_t(v.size()) - 1))];
      const double d_after =
          (after.mesh.vertices[a].cast<double>() - after.mesh.vertices[b].cast<double>()).norm();
      const double d_ref = (ref_positions[a] - ref_positions[b]).norm();
      worst = std::max(worst, std::abs(d_after - d_ref));
    }
  return worst;
}

std::vector<Vec3d> positions(const Scene& s) {
  std::vector<Vec3d> p(s.num_vertices());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = s.mesh.vertices[i].cast<double>();
  return p;
}

// The true geometry of a procedural scene: observed z minus the warp (noise kept: it is the
// same in the refined scene, so pairwise distances compare the warp removal only).
std::vector<Vec3d> truth_positions(const Scene& s) {
  std::vector<Vec3d> p = positions(s);
  for (auto& q : p) q.z() -= s.floor_truth->height(q.x(), q.y());
  return p;
}

// Rigid motion of a whole scene: rotation by `angle` about the horizontal axis `axis`, then
// a translation.
void move_rigidly(Scene& s, double angle, const Vec3d& axis, const Vec3d& t) {
  const Mat3d R = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  for (auto& v : s.mesh.vertices) v = (R * v.cast<double>() + t).cast<float>();
}

}  // namespace

TEST(FloorRefine, InvalidOptionsAreConfigErrors) {
  Scene s = synthetic(2, 2, 0.125, [](double, double) { return 0.0; });
  auto expect_bad = [&](auto edit) {
    FloorRefineOptions o;
    edit(o);
    EXPECT_THROW(refine_floor(s, o), ConfigError);
    EXPECT_THROW(refine_floor_ref(s, o), ConfigError);
  };
  expect_bad([](FloorRefineOptions& o) { o.window_stride = 0; });
  expect_bad([](FloorRefineOptions& o) { o.window_size = 0.1; });  // < stride
  expect_bad([](FloorRefineOptions& o) { o.robust_loss = static_cast<RobustLoss>(7); });
  expect_bad([](FloorRefineOptions& o) { o.blend = static_cast<FloorBlend>(7); });
  expect_bad([](FloorRefineOptions& o) { o.max_iterations = 0; });
  expect_bad([](FloorRefineOptions& o) { o.robust_scale = -1; });
  expect_bad([](FloorRefineOptions& o) { o.max_tilt = 2.0; });
  expect_bad([](FloorRefineOptions& o) { o.min_floor_vertices = 2; });
}

// The public validator is the stage's one source of truth: each bound is accepted on its
// inside and rejected just outside, with a message naming the option.
TEST(FloorRefine, ValidatorBoundsAreExact) {
  const auto accepts = [](auto edit) {
    FloorRefineOptions o;
    edit(o);
    validate(o);
  };
  const auto rejects = [](auto edit, const std::string& key) {
    mogras::test::expect_option_refused<FloorRefineOptions>(
        edit, "floor refinement option " + key + " = ");
  };
  EXPECT_NO_THROW(accepts([](FloorRefineOptions&) {}));
  EXPECT_NO_THROW(accepts([](FloorRefineOptions& o) { o.max_tilt = std::nextafter(1.5, 0.0); }));
  rejects([](FloorRefineOptions& o) { o.max_tilt = 1.5; }, "max_tilt");
  rejects([](FloorRefineOptions& o) { o.max_tilt = 0.0; }, "max_tilt");
  EXPECT_NO_THROW(accepts([](FloorRefineOptions& o) { o.min_floor_vertices = 3; }));
  rejects([](FloorRefineOptions& o) { o.min_floor_vertices = 2; }, "min_floor_vertices");
  EXPECT_NO_THROW(accepts([](FloorRefineOptions& o) { o.window_size = o.window_stride; }));
  rejects([](FloorRefineOptions& o) { o.window_size = std::nextafter(o.window_stride, 0.0); },
          "window_size");
  rejects([](FloorRefineOptions& o) { o.tolerance = 0; }, "tolerance");
  EXPECT_NO_THROW(accepts([](FloorRefineOptions& o) { o.min_spread = 0; }));
  rejects([](FloorRefineOptions& o) { o.min_spread = 0.5; }, "min_spread");
  EXPECT_NO_THROW(accepts([](FloorRefineOptions& o) { o.coarse_min_tilt = 0; }));
  rejects([](FloorRefineOptions& o) { o.coarse_min_tilt = 1.5; }, "coarse_min_tilt");
  rejects([](FloorRefineOptions& o) { o.coarse_samples = 15; }, "coarse_samples");
  rejects([](FloorRefineOptions& o) { o.scale_samples = 15; }, "scale_samples");
  rejects([](FloorRefineOptions& o) { o.scale_iterations = 0; }, "scale_iterations");
  rejects([](FloorRefineOptions& o) { o.min_sigma = 0; }, "min_sigma");
  rejects([](FloorRefineOptions& o) { o.threads = -1; }, "threads");
  rejects([](FloorRefineOptions& o) { o.robust_scale = std::nan(""); }, "robust_scale");
  rejects([](FloorRefineOptions& o) { o.robust_loss = static_cast<RobustLoss>(7); }, "robust_loss");
  rejects([](FloorRefineOptions& o) { o.blend = static_cast<FloorBlend>(7); }, "blend");
}

TEST(FloorRefine, ChoicesRoundTripThroughTheirConfigurationSpelling) {
  for (const RobustLoss l : {RobustLoss::tukey, RobustLoss::huber})
    EXPECT_EQ(robust_loss_from_string(to_string(l)), l);
  for (const FloorBlend b : {FloorBlend::vertical, FloorBlend::rigid})
    EXPECT_EQ(floor_blend_from_string(to_string(b)), b);
  EXPECT_STREQ(to_string(RobustLoss::tukey), "tukey");
  EXPECT_STREQ(to_string(RobustLoss::huber), "huber");
  EXPECT_STREQ(to_string(FloorBlend::vertical), "vertical");
  EXPECT_STREQ(to_string(FloorBlend::rigid), "rigid");
  EXPECT_EQ(robust_loss_from_string("cauchy"), std::nullopt);
  EXPECT_EQ(robust_loss_from_string("Tukey"), std::nullopt);
  EXPECT_EQ(floor_blend_from_string("spline"), std::nullopt);
  EXPECT_EQ(floor_blend_from_string(""), std::nullopt);
}

TEST(FloorRefine, NoFloorFewFloorOrDegenerateFloorIsSkippedWithAReason) {
  Scene s = synthetic(2, 2, 0.125, [](double x, double) { return 0.1 + 0.02 * x; });
  for (auto& l : s.labels)
    if (is_floor(l)) l = nyu40::wall;
  const std::vector<Vec3f> before = s.mesh.vertices;
  for (auto* fn : {&refine_floor, &refine_floor_ref}) {
    const FloorRefineResult r = (*fn)(s, FloorRefineOptions{});
    EXPECT_FALSE(r.applied);
    EXPECT_NE(r.skip_reason.find("no floor vertices"), std::string::npos) << r.skip_reason;
    EXPECT_EQ(r.before.n, 0u);
    EXPECT_EQ(s.mesh.vertices, before);
  }
  // Too few floor vertices: also a skip, naming the count.
  for (std::size_t i = 0; i < 10; ++i) s.labels[i] = nyu40::floor;
  const FloorRefineResult r = refine_floor(s, FloorRefineOptions{});
  EXPECT_FALSE(r.applied);
  EXPECT_NE(r.skip_reason.find("only 10 floor vertices"), std::string::npos) << r.skip_reason;
  EXPECT_EQ(s.mesh.vertices, before);
  // Floor vertices on one line: the plane is undetermined.
  Scene line = synthetic(
      4, 0.0625, 0.0625, [](double, double) { return 0.0; }, false);
  for (std::size_t v = 0; v < line.num_vertices(); ++v)
    if (line.mesh.vertices[v].y() > 0) line.labels[v] = nyu40::wall;
  for (auto* fn : {&refine_floor, &refine_floor_ref}) {
    const FloorRefineResult rl = (*fn)(line, FloorRefineOptions{});
    EXPECT_FALSE(rl.applied);
    EXPECT_NE(rl.skip_reason.find("degenerate floor"), std::string::npos) << rl.skip_reason;
  }
  // A non-finite coordinate is an error naming the scene, not garbage.
  Scene bad = synthetic(2, 2, 0.125, [](double, double) { return 0.0; });
  bad.mesh.vertices[7].z() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(refine_floor(bad, FloorRefineOptions{}), Error);
}

// z = x/64 + y/128 + 1/8 on a 1/16 m grid: every coordinate is exact in float, so one window
// covering the room must bring the floor to z = 0 to rounding.
TEST(FloorRefine, RigidlyTiltedFloorIsRecoveredExactlyBySingleWindow) {
  const HeightFn plane = [](double x, double y) { return x / 64 + y / 128 + 0.125; };
  const Vec3d n = Vec3d(-1.0 / 64, -1.0 / 128, 1.0).normalized();
  for (const FloorBlend blend : {FloorBlend::vertical, FloorBlend::rigid}) {
    for (auto* fn : {&refine_floor, &refine_floor_ref}) {
      Scene s = synthetic(4, 3, 1.0 / 16, plane, false);
      FloorRefineOptions o = single_window(false);
      o.blend = blend;
      const FloorRefineResult r = (*fn)(s, o);
      ASSERT_TRUE(r.applied) << r.skip_reason;
      ASSERT_EQ(r.windows.size(), 1u);
      const FloorWindow& w = r.windows[0];
      EXPECT_TRUE(w.converged);
      EXPECT_FALSE(w.interpolated);
      EXPECT_EQ(w.floor_vertices, s.num_vertices());
      EXPECT_NEAR(w.center.x(), 2.0, 1e-12);
      EXPECT_NEAR(w.center.y(), 1.5, 1e-12);
      // Rotation vector taking n to e_z, and the height of the plane at the centre removed.
      const double angle = std::acos(n.z()), s_xy = std::hypot(n.x(), n.y());
      EXPECT_NEAR(w.rx, angle * n.y() / s_xy, 1e-12);
      EXPECT_NEAR(w.ry, -angle * n.x() / s_xy, 1e-12);
      EXPECT_NEAR(w.tz, -n.z() * plane(2.0, 1.5), 1e-12);
      EXPECT_LT(w.rms_after, 1e-12);
      EXPECT_LE(max_abs_floor_z(s), 1e-9) << to_string(blend);
      EXPECT_NEAR(r.after.std_z, 0.0, 1e-9);
    }
  }
  // A rigid blend of one window is one rigid motion: distances are kept (float rounding).
  Scene s = synthetic(4, 3, 1.0 / 16, plane, true);
  const std::vector<Vec3d> before = positions(s);
  FloorRefineOptions o = single_window(false);
  o.blend = FloorBlend::rigid;
  ASSERT_TRUE(refine_floor(s, o).applied);
  EXPECT_LT(distortion(s, before), 2e-6);
  // The coarse alignment alone (forced below its tilt threshold) does the same.
  s = synthetic(4, 3, 1.0 / 16, plane, true);
  o = single_window(true);
  o.coarse_min_tilt = 0;
  const FloorRefineResult r = refine_floor(s, o);
  ASSERT_TRUE(r.coarse_applied);
  EXPECT_NEAR(r.coarse_tilt, std::acos(n.z()), 1e-12);
  EXPECT_LE(max_abs_floor_z(s), 1e-9);
  EXPECT_NEAR(r.windows[0].tz, 0.0, 1e-12);
}

// Height f(x) + g(y), both piecewise linear with kinks at whole metres: planar inside every
// 1 m window. With window = stride = 1 m every window recovers its plane exactly, and the
// floor vertex at each window centre goes to z = 0.
TEST(FloorRefine, NoiselessPiecewisePlanarFloorIsRecoveredAtWindowCentres) {
  const double fk[5] = {0.0, 1.0 / 32, -1.0 / 64, 1.0 / 16, 0.0};  // slope of f on [k, k+1]
  const double gk[3] = {-1.0 / 32, 1.0 / 64, 1.0 / 32};
  auto f = [&](double x) {
    double v = 0.0625;
    for (int k = 0; k < 4; ++k) v += fk[k] * std::clamp(x - k, 0.0, 1.0);
    return v;
  };
  auto g = [&](double y) {
    double v = 0;
    for (int k = 0; k < 3; ++k) v += gk[k] * std::clamp(y - k, 0.0, 1.0);
    return v;
  };
  const HeightFn h = [&](double x, double y) { return f(x) + g(y); };
  for (auto* fn : {&refine_floor, &refine_floor_ref}) {
    Scene s = synthetic(4, 3, 1.0 / 16, h, false);
    FloorRefineOptions o;
    o.window_size = 1;
    o.window_stride = 1;
    o.coarse_alignment = false;
    const FloorRefineResult r = (*fn)(s, o);
    ASSERT_TRUE(r.applied) << r.skip_reason;
    ASSERT_EQ(r.grid_nx, 4);
    ASSERT_EQ(r.grid_ny, 3);
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) {
        const FloorWindow& w = r.windows[std::size_t(j * 4 + i)];
        ASSERT_NEAR(w.center.x(), i + 0.5, 1e-12);
        ASSERT_NEAR(w.center.y(), j + 0.5, 1e-12);
        EXPECT_TRUE(w.converged);
        EXPECT_EQ(w.floor_vertices, 17u * 17u);
        const Vec3d n = Vec3d(-fk[i], -gk[j], 1.0).normalized();
        const double angle = std::acos(n.z()), sxy = std::hypot(n.x(), n.y());
        EXPECT_NEAR(w.rx, angle * n.y() / sxy, 1e-12) << i << " " << j;
        EXPECT_NEAR(w.ry, -angle * n.x() / sxy, 1e-12) << i << " " << j;
        EXPECT_NEAR(w.tz, -n.z() * h(i + 0.5, j + 0.5), 1e-12);
        EXPECT_LT(w.rms_after, 1e-12);
        // The grid vertex at the centre: index (8 + 16 i, 8 + 16 j) on a 65-wide grid.
        const std::size_t v = std::size_t(8 + 16 * j) * 65 + std::size_t(8 + 16 * i);
        EXPECT_LE(std::abs(s.mesh.vertices[v].z()), 1e-9) << i << " " << j;
      }
    // Between the centres the blend of neighbouring planes leaves only a small error.
    EXPECT_LT(max_abs_floor_z(s), 0.01);
  }
}

TEST(FloorRefine, WarpedProceduralFloorsEndWithinTheNoise) {
  ProceduralOptions po;
  for (int i = 0; i < 4; ++i) {
    Scene s = build_scene(make_room_spec(po, 11, i));
    const std::vector<Vec3d> truth = truth_positions(s);
    const double sigma = s.floor_truth->noise_sigma;
    const FloorRefineResult r = refine_floor(s, FloorRefineOptions{});
    ASSERT_TRUE(r.applied) << r.skip_reason;
    EXPECT_GT(r.before.std_z, 1.5 * sigma);  // the warp is visible before
    EXPECT_LT(r.after.std_z, 1.1 * sigma) << s.id;
    EXPECT_LT(std::abs(r.after.mean_z), 5e-4) << s.id;
    EXPECT_EQ(r.interpolated_windows, 0u);
    // Floor vertices versus the true floor (noise only): the warp estimate error is small.
    double se = 0;
    std::size_t n = 0;
    for (std::size_t v = 0; v < s.num_vertices(); ++v)
      if (is_floor(s.labels[v])) {
        const double e = s.mesh.vertices[v].z() - truth[v].z();
        se += e * e;
        ++n;
      }
    EXPECT_LT(std::sqrt(se / double(n)), 0.3 * sigma) << s.id;
    // Furniture keeps its true shape.
    EXPECT_LT(distortion(s, truth), 0.005) << s.id;
  }
}

TEST(FloorRefine, HuberLossAlsoFlattensTheFloor) {
  Scene s = build_scene(make_room_spec(ProceduralOptions{}, 11, 1));
  const double sigma = s.floor_truth->noise_sigma;
  FloorRefineOptions o;
  o.robust_loss = RobustLoss::huber;
  o.robust_scale = 1.345;
  const FloorRefineResult r = refine_floor(s, o);
  ASSERT_TRUE(r.applied);
  EXPECT_LT(r.after.std_z, 1.1 * sigma);
  Scene t = build_scene(make_room_spec(ProceduralOptions{}, 11, 1));
  const FloorRefineResult rr = refine_floor_ref(t, o);
  for (std::size_t k = 0; k < r.windows.size(); ++k)
    ASSERT_NEAR(r.windows[k].tz, rr.windows[k].tz, 1e-12);
}

// A procedural room rotated by 10 degrees and lifted by 1 m, as a scan without axis
// alignment: the coarse alignment removes the rotation rigidly, the windows the warp.
TEST(FloorRefine, UnalignedScanOneMetreOffTenDegreesTiltedIsRecovered) {
  ProceduralOptions po;
  po.max_tilt_deg = 0;  // the warp itself has no tilt: the 10 degrees are rigid
  for (auto* fn : {&refine_floor, &refine_floor_ref}) {
    Scene s = build_scene(make_room_spec(po, 5, 2));
    const std::vector<Vec3d> truth = truth_positions(s);
    const double sigma = s.floor_truth->noise_sigma;
    const double angle = radians(10.0);
    move_rigidly(s, angle, Vec3d(1, 2, 0), Vec3d(0.3, -0.2, 1.0));
    const FloorRefineResult r = (*fn)(s, FloorRefineOptions{});
    ASSERT_TRUE(r.applied) << r.skip_reason;
    EXPECT_TRUE(r.coarse_applied);
    EXPECT_NEAR(r.coarse_tilt, angle, 0.01);
    EXPECT_GT(r.before.std_z, 0.1);
    EXPECT_LT(r.after.std_z, 1.1 * sigma);
    EXPECT_LT(std::abs(r.after.mean_z), 5e-4);
    // The global plane also absorbs the mean slope of the warp's waves over the room, which
    // the floor alone cannot tell from a scan tilt: that part is removed rigidly, not as a
    // shear, hence a looser bound than for aligned rooms.
    EXPECT_LT(distortion(s, truth), 0.01);
  }
  // Without the coarse step most 10 degree windows exceed max_tilt and are interpolated.
  Scene s = build_scene(make_room_spec(po, 5, 2));
  move_rigidly(s, radians(10.0), Vec3d(1, 2, 0), Vec3d(0, 0, 1.0));
  FloorRefineOptions o;
  o.coarse_alignment = false;
  const FloorRefineResult r = refine_floor(s, o);
  EXPECT_GT(r.interpolated_windows, r.windows.size() / 2);
  EXPECT_GT(r.after.std_z, 0.02);
}

// A flat room moved rigidly (10 degrees, 1 m up): the refinement must be a rigid motion too,
// so furniture distances do not change (noiseless: to float rounding; with 3 mm noise on
// every vertex: the window planes fitted to the noise move it by under 1.5 mm).
TEST(FloorRefine, RigidlyMisalignedFlatRoomIsMovedRigidly) {
  for (const double sigma : {0.0, 0.003}) {
    Scene s = synthetic(5, 4, 0.05, [](double, double) { return 0.0; });
    Rng noise({17, 1});
    if (sigma > 0)
      for (auto& v : s.mesh.vertices) v.z() += float(sigma * noise.normal());
    move_rigidly(s, radians(10.0), Vec3d(2, -1, 0), Vec3d(0.4, 0.1, 1.0));
    const std::vector<Vec3d> before = positions(s);
    const FloorRefineResult r = refine_floor(s, FloorRefineOptions{});
    ASSERT_TRUE(r.applied) << r.skip_reason;
    EXPECT_TRUE(r.coarse_applied);
    EXPECT_NEAR(r.coarse_tilt, radians(10.0), sigma > 0 ? 1e-3 : 1e-6);
    if (sigma == 0) {
      EXPECT_LT(max_abs_floor_z(s), 1e-5);
      EXPECT_LT(distortion(s, before), 2e-6);
    } else {
      EXPECT_LT(r.after.std_z, 1.05 * sigma);
      EXPECT_LT(distortion(s, before), 0.0015);
    }
  }
}

// Mislabelled furniture feet: points labelled floor 5-20 cm above it, in one area.
TEST(FloorRefine, OutliersLabelledFloorDoNotTiltTheirWindows) {
  const HeightFn warp = [](double x, double y) { return 0.02 + 0.01 * x - 0.005 * y; };
  auto make = [&]() {
    Scene s = synthetic(4, 3, 0.05, warp, false);
    Rng noise({3, 1});
    for (auto& v : s.mesh.vertices) v.z() += float(0.003 * noise.normal());
    // 80 outliers over [1.4, 1.65] x [1.4, 1.65] (the floor there has 36 vertices).
    Rng rng({3, 2});
    for (int k = 0; k < 80; ++k) {
      const double x = rng.uniform(1.4, 1.65), y = rng.uniform(1.4, 1.65);
      s.mesh.vertices.push_back(
          Vec3f(float(x), float(y), float(warp(x, y) + rng.uniform(0.05, 0.2))));
      s.labels.push_back(nyu40::floor);
      s.instance.push_back(-1);
    }
    return s;
  };
  const std::size_t n_genuine = 81u * 61u;
  // The outliers are loose points without faces: with area weights they would carry no
  // weight at all. Here the robust loss alone has to reject them.
  FloorRefineOptions vo;
  vo.area_weights = false;
  Scene s = make();
  const FloorRefineResult r = refine_floor(s, vo);
  ASSERT_TRUE(r.applied);
  double worst = 0;
  for (std::size_t v = 0; v < n_genuine; ++v)
    worst = std::max(worst, std::abs(double(s.mesh.vertices[v].z())));
  EXPECT_LT(worst, 0.015);  // 5 sigma of the noise
  double min_inliers = 1;
  for (const auto& w : r.windows) {
    EXPECT_LT(std::hypot(w.rx, w.ry), 0.03);
    min_inliers = std::min(min_inliers, w.inlier_fraction);
  }
  EXPECT_LT(min_inliers, 0.8);  // the outliers were rejected, not fitted
  // Plain least squares (a huge loss constant) is pulled up by them: the test can fail.
  Scene t = make();
  FloorRefineOptions ls = vo;
  ls.safeguard = false;  // (which would undo part of the damage)
  ls.robust_loss = RobustLoss::huber;
  ls.robust_scale = 1e6;
  ASSERT_TRUE(refine_floor(t, ls).applied);
  double worst_ls = 0;
  for (std::size_t v = 0; v < n_genuine; ++v)
    worst_ls = std::max(worst_ls, std::abs(double(t.mesh.vertices[v].z())));
  EXPECT_GT(worst_ls, 0.02);
}

// Floor vertices removed (relabelled) over a 1.2 m square: the windows there are interpolated
// from their neighbours and the hidden true floor still ends near z = 0.
TEST(FloorRefine, FloorWithAHoleIsInterpolated) {
  const HeightFn warp = [](double x, double y) {
    return 0.03 + 0.01 * x + 0.01 * std::sin(2 * kPi * (x + 0.5 * y) / 5.0);
  };
  for (auto* fn : {&refine_floor, &refine_floor_ref}) {
    Scene s = synthetic(5, 4, 0.05, warp, false);
    std::vector<std::size_t> hidden;
    for (std::size_t v = 0; v < s.num_vertices(); ++v) {
      const Vec3f& p = s.mesh.vertices[v];
      if (p.x() > 1.9 && p.x() < 3.1 && p.y() > 1.4 && p.y() < 2.6) {
        s.labels[v] = nyu40::unlabeled;
        hidden.push_back(v);
      }
    }
    FloorRefineOptions o;
    o.max_window_growth = 1.0;  // (grown windows would reach across the hole)
    const FloorRefineResult r = (*fn)(s, o);
    ASSERT_TRUE(r.applied) << r.skip_reason;
    EXPECT_GE(r.interpolated_windows, 4u);
    std::size_t counted = 0;
    for (const auto& w : r.windows) {
      const bool inside = std::abs(w.center.x() - 2.5) < 0.3 && std::abs(w.center.y() - 2.0) < 0.3;
      if (inside) {
        EXPECT_TRUE(w.interpolated);
        EXPECT_LT(w.floor_vertices, 50u);
      }
      counted += w.interpolated ? 1u : 0u;
    }
    EXPECT_EQ(counted, r.interpolated_windows);
    // The fill is harmonic: an interpolated window's rotation is the mean of its neighbours'.
    for (int j = 0; j < r.grid_ny; ++j)
      for (int i = 0; i < r.grid_nx; ++i) {
        const FloorWindow& w = r.windows[std::size_t(j) * r.grid_nx + i];
        if (!w.interpolated) continue;
        double mx = 0, my = 0;
        int n = 0;
        for (const auto& [a, b] : {std::pair{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}}) {
          if (a < 0 || b < 0 || a >= r.grid_nx || b >= r.grid_ny) continue;
          mx += r.windows[std::size_t(b) * r.grid_nx + a].rx;
          my += r.windows[std::size_t(b) * r.grid_nx + a].ry;
          ++n;
        }
        EXPECT_NEAR(w.rx, mx / n, 1e-10) << i << " " << j;
        EXPECT_NEAR(w.ry, my / n, 1e-10) << i << " " << j;
      }
    double worst = 0;
    for (std::size_t v : hidden) worst = std::max(worst, std::abs(double(s.mesh.vertices[v].z())));
    EXPECT_LT(worst, 0.003);  // harmonic fill of a 1 cm wave over a 1.2 m hole
    EXPECT_LT(max_abs_floor_z(s), 0.002);
  }
}

TEST(FloorRefine, ReferenceAndOptimisedAgree) {
  ProceduralOptions po;
  struct Case {
    FloorBlend blend;
    RobustLoss loss;
    bool tilt;
  };
  for (const Case& c : {Case{FloorBlend::vertical, RobustLoss::tukey, false},
                        Case{FloorBlend::rigid, RobustLoss::tukey, false},
                        Case{FloorBlend::vertical, RobustLoss::huber, true},
                        Case{FloorBlend::rigid, RobustLoss::tukey, true}}) {
    Scene a = build_scene(make_room_spec(po, 9, 3));
    if (c.tilt) move_rigidly(a, 0.17, Vec3d(1, 0, 0), Vec3d(0, 0, 0.5));
    // A hole, so that interpolated windows are compared too.
    for (std::size_t v = 0; v < a.num_vertices(); ++v)
      if (a.mesh.vertices[v].x() < 1.0 && a.mesh.vertices[v].y() < 1.0 && is_floor(a.labels[v]))
        a.labels[v] = nyu40::unlabeled;
    Scene b = a;
    FloorRefineOptions o;
    o.blend = c.blend;
    o.robust_loss = c.loss;
    if (c.loss == RobustLoss::huber) o.robust_scale = 1.345;
    const FloorRefineResult ra = refine_floor(a, o);
    const FloorRefineResult rb = refine_floor_ref(b, o);
    ASSERT_TRUE(ra.applied && rb.applied);
    EXPECT_EQ(ra.coarse_applied, c.tilt);
    EXPECT_EQ(ra.coarse_applied, rb.coarse_applied);
    EXPECT_GT(ra.interpolated_windows, 0u);
    EXPECT_EQ(ra.interpolated_windows, rb.interpolated_windows);
    EXPECT_EQ(ra.point_iterations, rb.point_iterations);
    EXPECT_LT((ra.coarse_rotation - rb.coarse_rotation).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((ra.coarse_translation - rb.coarse_translation).cwiseAbs().maxCoeff(), 1e-12);
    ASSERT_EQ(ra.windows.size(), rb.windows.size());
    for (std::size_t k = 0; k < ra.windows.size(); ++k) {
      const FloorWindow &x = ra.windows[k], &y = rb.windows[k];
      ASSERT_EQ(x.floor_vertices, y.floor_vertices) << k;
      ASSERT_EQ(x.iterations, y.iterations) << k;
      ASSERT_EQ(x.converged, y.converged) << k;
      ASSERT_EQ(x.interpolated, y.interpolated) << k;
      ASSERT_NEAR(x.tz, y.tz, 1e-12) << k;
      ASSERT_NEAR(x.rx, y.rx, 1e-12) << k;
      ASSERT_NEAR(x.ry, y.ry, 1e-12) << k;
      ASSERT_NEAR(x.rms_after, y.rms_after, 1e-12) << k;
      ASSERT_NEAR(x.inlier_fraction, y.inlier_fraction, 1e-12) << k;
    }
    double worst = 0;
    for (std::size_t v = 0; v < a.num_vertices(); ++v)
      worst =
          std::max(worst, double((a.mesh.vertices[v] - b.mesh.vertices[v]).cwiseAbs().maxCoeff()));
    EXPECT_LT(worst, 2e-6) << to_string(c.blend);  // one float ulp at 10 m
    EXPECT_NEAR(ra.after.std_z, rb.after.std_z, 1e-9);
  }
}

TEST(FloorRefine, ResultsDoNotDependOnTheThreadCount) {
  Scene a = build_scene(make_room_spec(ProceduralOptions{}, 9, 4));
  for (const FloorBlend blend : {FloorBlend::vertical, FloorBlend::rigid}) {
    Scene s1 = a, s2 = a;
    FloorRefineOptions o;
    o.blend = blend;
    o.threads = 1;
    const FloorRefineResult r1 = refine_floor(s1, o);
    o.threads = 2;
    const FloorRefineResult r2 = refine_floor(s2, o);
    ASSERT_TRUE(r1.applied && r2.applied);
    EXPECT_EQ(s1.mesh.vertices, s2.mesh.vertices);
    ASSERT_EQ(r1.windows.size(), r2.windows.size());
    for (std::size_t k = 0; k < r1.windows.size(); ++k) {
      EXPECT_EQ(r1.windows[k].tz, r2.windows[k].tz);
      EXPECT_EQ(r1.windows[k].rx, r2.windows[k].rx);
      EXPECT_EQ(r1.windows[k].ry, r2.windows[k].ry);
    }
    EXPECT_EQ(r1.after.std_z, r2.after.std_z);
  }
}

// The Table 1 quality targets on 20 procedural rooms (default options, seed 1): refined
// Average Mean of z within +-3 mm (also as the mean over scenes of |mean z|), Average
// Standard Deviation <= 15 mm, mean of |z| at the noise floor, furniture true shape kept.
TEST(FloorRefine, Table1TargetsOnTwentyProceduralRooms) {
  const ProceduralOptions po;
  struct Acc {
    double mean = 0, abs_mean = 0, mean_abs = 0, stdev = 0, sum = 0, sum2 = 0;
    std::size_t n = 0;
    void add(const FloorStats& s) {
      mean += s.mean_z;
      abs_mean += std::abs(s.mean_z);
      mean_abs += s.mean_abs_z;
      stdev += s.std_z;
      sum += s.mean_z * double(s.n);
      sum2 += (s.std_z * s.std_z + s.mean_z * s.mean_z) * double(s.n);
      n += s.n;
    }
  } before, after, exact;
  constexpr int kScenes = 20;
  double worst_distortion = 0;
  for (int i = 0; i < kScenes; ++i) {
    Scene s = build_scene(make_room_spec(po, 1, i));
    const std::vector<Vec3d> truth = truth_positions(s);
    const FloorRefineResult r = refine_floor(s, FloorRefineOptions{});
    ASSERT_TRUE(r.applied) << r.skip_reason;
    before.add(r.before);
    after.add(r.after);
    worst_distortion = std::max(worst_distortion, distortion(s, truth));
    // The best possible: the exact warp removed (noise left).
    Scene e = s;
    for (std::size_t v = 0; v < e.num_vertices(); ++v) e.mesh.vertices[v].z() = float(truth[v].z());
    exact.add(floor_stats(e));
  }
  auto row = [&](const char* name, const Acc& a) {
    const double gm = a.sum / double(a.n), gs = std::sqrt(a.sum2 / double(a.n) - gm * gm);
    std::printf(
        "%-7s avg mean z %+.5f  avg |mean z| %.5f  avg mean |z| %.5f  avg std %.5f  "
        "global mean %+.5f  global std %.5f\n",
        name, a.mean / kScenes, a.abs_mean / kScenes, a.mean_abs / kScenes, a.stdev / kScenes, gm,
        gs);
  };
  row("before", before);
  row("after", after);
  row("exact", exact);
  std::printf("furniture distortion (vs true shape), max over scenes: %.5f m\n", worst_distortion);
  EXPECT_LE(std::abs(after.mean / kScenes), 0.003);
  EXPECT_LE(after.abs_mean / kScenes, 0.003);
  EXPECT_LE(after.stdev / kScenes, 0.015);
  EXPECT_LE(after.mean_abs / kScenes, 1.05 * exact.mean_abs / kScenes);
  EXPECT_LE(after.stdev / kScenes, 1.05 * exact.stdev / kScenes);
  EXPECT_LT(worst_distortion, 0.005);
  EXPECT_GT(before.stdev / kScenes, 2 * after.stdev / kScenes);
}

namespace {

/// A scan-like room and its truth: the floor-labelled vertices on the true floor (within
/// 1.5 cm of the warp) and the true height above the floor of every vertex.
struct ScanTruth {
  Scene scene;
  std::vector<std::size_t> floor, clutter;
  std::vector<double> above;
};

ScanTruth scan_truth(int index) {
  ProceduralOptions po;
  po.scan_like = true;
  ScanTruth t{build_scene(make_room_spec(po, 7, index)), {}, {}, {}};
  const FloorWarp& w = *t.scene.floor_truth;
  t.above.resize(t.scene.num_vertices());
  for (std::size_t v = 0; v < t.scene.num_vertices(); ++v) {
    const auto& p = t.scene.mesh.vertices[v];
    t.above[v] = p.z() - w.height(p.x(), p.y());
    if (!is_floor(t.scene.labels[v])) continue;
    (std::abs(t.above[v]) < 0.015 ? t.floor : t.clutter).push_back(v);
  }
  return t;
}

double mean_abs_z(const Scene& s, const std::vector<std::size_t>& ids) {
  double e = 0;
  for (auto v : ids) e += std::abs(s.mesh.vertices[v].z());
  return e / static_cast<double>(ids.size());
}

}  // namespace

TEST(FloorRefine, DecimatedScanLikeFloorsGrowTheirWindows) {
  // Scan-like rooms (procedural.scan_like: an 8 cm floor grid, 25-75 floor vertices in a 0.5 m
  // window, holes, floor-labelled clutter): windows with too few floor vertices grow up to
  // max_window_growth instead of being interpolated. Measured on the true floor vertices
  // against the known warp: never worse than before, within 12 mm, and better than without
  // growth (which ended up to 46 mm off, worse than before refinement in one room).
  double grown_total = 0, fixed_total = 0;
  for (int i = 0; i < 4; ++i) {
    const ScanTruth t = scan_truth(i);
    const Scene& s0 = t.scene;
    ASSERT_GT(t.floor.size(), 1000u);
    const auto error = [&](const Scene& s) { return mean_abs_z(s, t.floor); };
    Scene a = s0, b = s0, c = s0;
    FloorRefineOptions o;
    const FloorRefineResult ra = refine_floor(a, o);
    ASSERT_TRUE(ra.applied) << ra.skip_reason;
    std::size_t grown = 0;
    for (const auto& win : ra.windows)
      if (!win.interpolated && win.half_size > 0.5 * o.window_size + 1e-12) ++grown;
    EXPECT_GT(grown, 0u) << s0.id;
    EXPECT_LT(error(a), error(s0)) << s0.id;
    EXPECT_LT(error(a), 0.012) << s0.id;
    grown_total += error(a);
    // The reference implementation grows the same windows.
    const FloorRefineResult rb = refine_floor_ref(b, o);
    ASSERT_EQ(ra.windows.size(), rb.windows.size());
    for (std::size_t k = 0; k < ra.windows.size(); ++k) {
      ASSERT_EQ(ra.windows[k].floor_vertices, rb.windows[k].floor_vertices) << k;
      ASSERT_EQ(ra.windows[k].half_size, rb.windows[k].half_size) << k;
      ASSERT_NEAR(ra.windows[k].tz, rb.windows[k].tz, 1e-12) << k;
    }
    o.max_window_growth = 1.0;  // fixed windows, as before
    refine_floor(c, o);
    fixed_total += error(c);
  }
  EXPECT_LT(grown_total, 0.5 * fixed_total);
}

TEST(FloorRefine, ScanLikeClutterAndFurnitureBottomsDoNotMoveTheFloor) {
  // In scan-like rooms floor-labelled clutter (5-30 cm boxes, rugs) and furniture bottoms
  // outnumber the decimated floor's vertices in many windows. With area weights, the fits
  // started at the lower quartile and the one-sided sigma, the true floor ends within the
  // noise (1.5-3 mm) and the clutter keeps its height; the vertex-counted median-start fit
  // of before lifted the floor under clutter (proc0003: by 20 cm in places).
  double now_total = 0, old_total = 0;
  for (int i = 0; i < 4; ++i) {
    const ScanTruth t = scan_truth(i);
    ASSERT_GT(t.floor.size(), 1000u);
    ASSERT_GT(t.clutter.size(), 200u);
    Scene a = t.scene, b = t.scene;
    const FloorRefineResult r = refine_floor(a, FloorRefineOptions{});
    ASSERT_TRUE(r.applied) << r.skip_reason;
    const double err = mean_abs_z(a, t.floor);
    double clutter_err = 0;
    for (auto v : t.clutter) clutter_err += std::abs(a.mesh.vertices[v].z() - t.above[v]);
    clutter_err /= static_cast<double>(t.clutter.size());
    EXPECT_LT(err, 0.006) << t.scene.id;
    EXPECT_LT(clutter_err, 0.008) << t.scene.id;
    now_total += err;
    FloorRefineOptions old;
    old.area_weights = false;
    old.start_quantile = 0.5;
    old.lower_scale = false;
    ASSERT_TRUE(refine_floor(b, old).applied);
    old_total += mean_abs_z(b, t.floor);
  }
  EXPECT_LT(now_total, 0.75 * old_total);
}

TEST(FloorRefine, SafeguardLeavesNoRegionWorseThanBefore) {
  // Fixed 0.5 m windows on decimated floors: most windows are interpolated from a few, and
  // without the safeguard some regions end farther from z = 0 than they started. With it,
  // no window region does, by its own measure and by the true floor.
  std::size_t acted = 0, worse_without = 0;
  for (int i = 0; i < 3; ++i) {
    const ScanTruth t = scan_truth(i);
    FloorRefineOptions o;
    o.max_window_growth = 1.0;
    Scene a = t.scene, b = t.scene, c = t.scene;
    const FloorRefineResult ra = refine_floor(a, o);
    ASSERT_TRUE(ra.applied) << ra.skip_reason;
    EXPECT_LE(ra.worst_region_change, o.safeguard_tolerance) << t.scene.id;
    EXPECT_GT(ra.checked_regions, ra.windows.size() / 2) << t.scene.id;
    acted += ra.safeguard_interpolated + ra.safeguard_uncorrected;
    std::size_t flagged = 0;
    for (const auto& w : ra.windows) flagged += w.uncorrected ? 1u : 0u;
    EXPECT_EQ(flagged, ra.safeguard_uncorrected);
    // The reference takes the same decisions.
    const FloorRefineResult rc = refine_floor_ref(c, o);
    ASSERT_EQ(rc.windows.size(), ra.windows.size());
    for (std::size_t k = 0; k < ra.windows.size(); ++k) {
      ASSERT_EQ(rc.windows[k].interpolated, ra.windows[k].interpolated) << k;
      ASSERT_EQ(rc.windows[k].uncorrected, ra.windows[k].uncorrected) << k;
      ASSERT_NEAR(rc.windows[k].tz, ra.windows[k].tz, 1e-9) << k;
    }
    o.safeguard = false;
    const FloorRefineResult rb = refine_floor(b, o);
    ASSERT_TRUE(rb.applied);
    // The truth, per window region with enough true floor: mean |z| after vs before.
    for (const auto& w : ra.windows) {
      std::vector<std::size_t> ids;
      for (auto v : t.floor) {
        const auto& p = t.scene.mesh.vertices[v];
        if (std::abs(p.x() - w.center.x()) <= w.half_size &&
            std::abs(p.y() - w.center.y()) <= w.half_size)
          ids.push_back(v);
      }
      if (ids.size() < 20) continue;
      const double before = mean_abs_z(t.scene, ids);
      EXPECT_LT(mean_abs_z(a, ids), before + 0.005)
          << t.scene.id << " window at " << w.center.transpose();
      worse_without += mean_abs_z(b, ids) > before + 0.005 ? 1u : 0u;
    }
  }
  EXPECT_GT(acted, 0u);
  EXPECT_GT(worse_without, 0u);  // the test can fail: without the safeguard regions get worse
}
