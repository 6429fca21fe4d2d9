// Grasp problem on the built-in body (10k vertices): residual + Jacobian evaluation (whole
// problem and per block), one LM iteration, a full two-stage solve, and batch throughput at 1
// and 2 threads. Problems: the sphere / cylinder / small box next to a floor and a table of
// tests/unit/grasp (contacts power / tripod / pinch).
#include <benchmark/benchmark.h>

#include <deque>
#include <memory>

#include "grasp_fixture.hpp"
#include "mogras/grasp/grasp_problem.hpp"

using namespace mogras;
using namespace mogras::grasp;
using namespace mogras::grasp::testing;

namespace {

struct Scenes {
  geometry::DistanceField table;
  std::deque<geometry::DistanceField> fields;
  std::vector<GraspInputs> inputs;
};

const Scenes& scenes() {
  static const Scenes* s = [] {
    auto* x = new Scenes;
    const BodyFixture& f = body_fixture();
    const body::FullPose start = standing_pose();
    x->table = sample_field(
        [](const Vec3d& p) {
          return box_sdf(p - Vec3d(-0.3, -0.75, 0.48), Vec3d(0.4, 0.35, 0.48));
        },
        Vec3d(-1.5, -1.5, -0.2), Vec3d(1.5, 1.5, 2.2), 0.02);
    struct Obj {
      std::function<double(const Vec3d&)> phi;
      Vec3d half, position;
    };
    const std::vector<Obj> objs = {
        {[](const Vec3d& p) { return sphere_sdf(p, 0.04); }, Vec3d::Constant(0.04),
         Vec3d(-0.25, -0.35, 1.0)},
        {[](const Vec3d& p) { return cylinder_sdf(p, 0.03, 0.08); }, Vec3d(0.03, 0.03, 0.08),
         Vec3d(-0.3, -0.4, 1.04)},
        {[](const Vec3d& p) { return box_sdf(p, Vec3d(0.01, 0.01, 0.03)); },
         Vec3d(0.01, 0.01, 0.03), Vec3d(-0.2, -0.4, 0.99)}};
    for (const Obj& o : objs) {
      x->fields.push_back(object_field(o.phi, o.half.maxCoeff()));
      const GraspObject obj =
          make_grasp_object(box_corners(o.half), x->fields.back(), Mat3d::Identity(), o.position);
      x->inputs.push_back(default_grasp_inputs(f.grasp_body, start, obj, &x->table));
    }
    return x;
  }();
  return *s;
}

GraspProblem problem(int scenario, const GraspOptions& options = {}) {
  return GraspProblem(body_fixture().grasp_body, scenes().inputs[scenario], options);
}

// The pose after the pre-grasp stage (hinges active near the object).
Eigen::VectorXd mid_solve_point(GraspProblem& p) {
  GraspSolveOptions o;
  LmWorkspace ws;
  o.lm.max_iterations = 5;
  return solve_grasp(p, o, ws).solve.x;
}

void BM_Evaluate(benchmark::State& state) {
  GraspProblem p = problem(0);
  const Eigen::VectorXd x = mid_solve_point(p);
  const bool jac = state.range(0) != 0;
  JacobianRows J;
  Eigen::VectorXd r;
  for (auto _ : state) {
    p.evaluate(x, r, jac ? &J : nullptr);
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["rows"] = p.num_residuals();
  state.counters["jacobian_entries"] = double(J.values.size());
}
BENCHMARK(BM_Evaluate)->ArgName("jacobian")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One block weighted, every other block at weight 0 (skipped): the block's cost on top of the
// kinematics and posing of all used vertices (Arg -1: every block at 0).
void BM_EvaluateBlock(benchmark::State& state) {
  const int block = int(state.range(0));
  GraspOptions options;
  GraspWeights w = options.weights;
  for (int b = 0; b < kNumBlocks; ++b)
    if (b != block) w[Block(b)] = 0.0;
  w.prior_global = w.prior_reach_arm = w.prior_other_arm = w.prior_hand =
      block == int(Block::prior) ? 1.0 : 0.0;
  if (block == int(Block::palm_target)) w.palm_target = 100.0;
  GraspProblem full = problem(0);
  const Eigen::VectorXd x = mid_solve_point(full);
  options.weights = w;
  GraspProblem p = problem(0, options);
  JacobianRows J;
  Eigen::VectorXd r;
  for (auto _ : state) {
    p.evaluate(x, r, &J);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetLabel(block < 0 ? "base (no block)" : std::string(block_name(Block(block))));
  state.counters["jacobian_entries"] = double(J.values.size());
}
BENCHMARK(BM_EvaluateBlock)->DenseRange(-1, kNumBlocks - 1)->Unit(benchmark::kMicrosecond);

// One LM iteration: normal equations, Cholesky, trial evaluation with Jacobian.
void BM_LmIteration(benchmark::State& state) {
  GraspProblem p = problem(0);
  const Eigen::VectorXd x = mid_solve_point(p);
  LmOptions o;
  o.dense_normal_equations = state.range(0) != 0;
  o.max_iterations = 1;
  o.record_history = false;
  LmWorkspace ws;
  // A solve of one iteration; the iteration alone = this - BM_LmInitialEvaluation.
  for (auto _ : state) benchmark::DoNotOptimize(solve_lm(p, x, o, ws).cost);
  state.SetLabel(o.dense_normal_equations ? "dense normal equations"
                                          : "sparse-row normal equations");
}
BENCHMARK(BM_LmIteration)->ArgName("dense")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_LmInitialEvaluation(benchmark::State& state) {
  GraspProblem p = problem(0);
  const Eigen::VectorXd x = mid_solve_point(p);
  LmOptions o;
  o.max_iterations = 0;
  LmWorkspace ws;
  for (auto _ : state) benchmark::DoNotOptimize(solve_lm(p, x, o, ws).cost);
}
BENCHMARK(BM_LmInitialEvaluation)->Unit(benchmark::kMicrosecond);

void BM_FullSolve(benchmark::State& state) {
  GraspProblem p = problem(int(state.range(0)));
  GraspSolveOptions o;
  o.lm.dense_normal_equations = state.range(1) != 0;
  LmWorkspace ws;
  int iterations = 0;
  for (auto _ : state) {
    const GraspSolution s = solve_grasp(p, o, ws);
    iterations = s.pregrasp.iterations + s.solve.iterations;
  }
  state.counters["iterations"] = iterations;
  state.SetLabel(std::string(to_string(p.inputs().grasp_template.kind)));
}
BENCHMARK(BM_FullSolve)
    ->ArgNames({"scenario", "dense"})
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Unit(benchmark::kMillisecond);

// 12 problems (4 of each scenario) solved with 1 or 2 threads; items = grasps.
void BM_Batch(benchmark::State& state) {
  const int threads = int(state.range(0));
  std::vector<GraspProblem> problems;
  for (int i = 0; i < 12; ++i) problems.push_back(problem(i % 3));
  for (auto _ : state) benchmark::DoNotOptimize(solve_grasps(problems, {}, threads).data());
  state.SetItemsProcessed(state.iterations() * std::int64_t(problems.size()));
}
BENCHMARK(BM_Batch)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
