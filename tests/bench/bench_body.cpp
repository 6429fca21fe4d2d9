// Body kinematics: posing every vertex of a 10,475-vertex, 55-joint SMPL-X-layout model with
// at most four skinning influences per vertex, and 1,000 selected vertices with their
// Jacobian; with and without pose blend shapes (posedirs, as real SMPL-X files have).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <vector>

#include "../unit/body/synthetic_body.hpp"
#include "mogras/body/jacobian.hpp"
#include "mogras/body/lbs.hpp"

using namespace mogras;
using namespace mogras::body;

namespace {

constexpr int kVertices = 10475;

const BodyModel& model(bool posedirs) {
  static const BodyModel plain = [] {
    testing::SyntheticOptions o;
    o.num_vertices = kVertices;
    o.num_betas = 10;
    return testing::make_synthetic_model(o);
  }();
  if (!posedirs) return plain;
  static const BodyModel blended = [] {
    testing::SyntheticOptions o;
    o.num_vertices = kVertices;
    o.num_betas = 10;
    o.posedirs = true;
    return testing::make_synthetic_model(o);
  }();
  return blended;
}

FullPose some_pose(std::uint64_t i) {
  Rng rng({2024, i});
  return testing::random_pose(rng, kNumJoints, 0.4);
}

std::vector<std::uint32_t> selection(int n) {
  std::vector<std::uint32_t> idx;
  for (int i = 0; i < n; ++i) idx.push_back(std::uint32_t((std::int64_t(i) * kVertices) / n));
  return idx;
}

void BM_ForwardKinematics(benchmark::State& state) {
  const BodyModel& m = model(false);
  const ShapedBody s = shape_body(m, {});
  const FullPose p = some_pose(1);
  Kinematics k;
  for (auto _ : state) {
    forward_kinematics(m, s, p, k);
    benchmark::DoNotOptimize(k.skinning.data());
  }
}
BENCHMARK(BM_ForwardKinematics)->Unit(benchmark::kMicrosecond);

// Kinematics + all vertices of one pose, shape cached.
void BM_PoseAllVertices(benchmark::State& state) {
  const BodyModel& m = model(state.range(0) != 0);
  const std::vector<double> betas{0.5, -0.3, 0.2};
  const ShapedBody s = shape_body(m, betas);
  const FullPose p = some_pose(2);
  Kinematics k;
  RowMatX3d out;
  for (auto _ : state) {
    forward_kinematics(m, s, p, k);
    pose_vertices(m, s, k, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["vertices/s"] =
      benchmark::Counter(double(kVertices), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PoseAllVertices)->ArgName("posedirs")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Shape blend (10 betas) + joint regression + kinematics + all vertices, storage reused.
void BM_ShapeAndPoseAllVertices(benchmark::State& state) {
  const BodyModel& m = model(false);
  const std::vector<double> betas{0.5, -0.3, 0.2, 0.1, 0.0, 0.4, -0.2, 0.3, 0.1, -0.1};
  const FullPose p = some_pose(3);
  ShapedBody s;
  Kinematics k;
  RowMatX3d out;
  for (auto _ : state) {
    shape_body(m, betas, {}, s);
    forward_kinematics(m, s, p, k);
    pose_vertices(m, s, k, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_ShapeAndPoseAllVertices)->Unit(benchmark::kMicrosecond);

// The allocating convenience call pose_vertices(model, BodyPose): fresh buffers every call.
void BM_PoseVerticesConvenience(benchmark::State& state) {
  const BodyModel& m = model(false);
  BodyPose p = body_pose(some_pose(3));
  p.betas = {0.5, -0.3, 0.2, 0.1, 0.0, 0.4, -0.2, 0.3, 0.1, -0.1};
  for (auto _ : state) {
    RowMatX3d v = pose_vertices(m, p);
    benchmark::DoNotOptimize(v.data());
  }
}
BENCHMARK(BM_PoseVerticesConvenience)->Unit(benchmark::kMicrosecond);

void BM_Selected1000(benchmark::State& state) {
  const BodyModel& m = model(false);
  const ShapedBody s = shape_body(m, {});
  const FullPose p = some_pose(4);
  const auto idx = selection(1000);
  Kinematics k;
  RowMatX3d out;
  for (auto _ : state) {
    forward_kinematics(m, s, p, k);
    pose_vertices(m, s, k, idx, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_Selected1000)->Unit(benchmark::kMicrosecond);

// Kinematics + 1,000 vertices + their sparse block Jacobian.
void BM_Selected1000Jacobian(benchmark::State& state) {
  const BodyModel& m = model(state.range(0) != 0);
  const ShapedBody s = shape_body(m, {});
  const FullPose p = some_pose(5);
  const auto idx = selection(1000);
  Kinematics k;
  PosedPoints out;
  for (auto _ : state) {
    forward_kinematics(m, s, p, k);
    vertex_jacobian(m, s, k, idx, out);
    benchmark::DoNotOptimize(out.jacobian.blocks.data());
  }
  state.counters["blocks/vertex"] = double(out.jacobian.blocks.size()) / 1000.0;
}
BENCHMARK(BM_Selected1000Jacobian)
    ->ArgName("posedirs")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond);

void BM_JointJacobian(benchmark::State& state) {
  const BodyModel& m = model(false);
  const ShapedBody s = shape_body(m, {});
  const FullPose p = some_pose(6);
  Kinematics k;
  PosedPoints out;
  for (auto _ : state) {
    forward_kinematics(m, s, p, k);
    joint_jacobian(m, k, out);
    benchmark::DoNotOptimize(out.jacobian.blocks.data());
  }
}
BENCHMARK(BM_JointJacobian)->Unit(benchmark::kMicrosecond);

// 64 poses with all vertices, OpenMP over poses; time per batch.
void BM_PoseBatch64(benchmark::State& state) {
  const BodyModel& m = model(false);
  const ShapedBody s = shape_body(m, {});
  std::vector<FullPose> poses;
  for (int i = 0; i < 64; ++i) poses.push_back(some_pose(100 + std::uint64_t(i)));
  omp_set_num_threads(int(state.range(0)));
  std::vector<RowMatX3d> out;
  for (auto _ : state) {
    pose_vertices_batch(m, s, poses, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["poses/s"] =
      benchmark::Counter(64.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PoseBatch64)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
