// The two least-squares backends on the same batch of grasp problems (grasp_problem.hpp: built-in
// body, table scene, sphere / cylinder / small box at 4 positions each = 12 problems, 114
// parameters, a few thousand residual rows): wall time per batch, mean final cost, iterations,
// residual evaluations, and the grasp's hard limits after the solve (bound violation, contact
// distance, hand / floor / table penetration, sole height).
//   LM batch: OpenMP over problems (threads = the benchmark argument).
//   TAO batch: serial (PETSc 3.18 is not thread-safe); TAO from OpenMP threads: every solve
//   takes the backend's process-wide mutex (measures the critical section).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <vector>

#include "mogras/grasp/levenberg_marquardt.hpp"
#include "mogras/grasp/tao_solver.hpp"
#include "tao_grasp_scenarios.hpp"

using namespace mogras;
using namespace mogras::grasp;

namespace {

constexpr int kProblems = 12;

testing::SolverScenarios& scenarios() {
  static testing::SolverScenarios s(kProblems);
  return s;
}

void report(benchmark::State& state, const std::vector<LmResult>& results) {
  auto& s = scenarios();
  double cost = 0, initial = 0, iterations = 0, evaluations = 0, violation = 0, contact = 0,
         hand = 0, sole = 0, floor = 0, table = 0, outside_limits = 0, good = 0;
  for (int i = 0; i < kProblems; ++i) {
    const LmResult& r = results[i];
    cost += r.cost / kProblems;
    initial += r.initial_cost / kProblems;
    iterations += double(r.iterations) / kProblems;
    evaluations += double(r.evaluations) / kProblems;
    const testing::GraspChecks c = s.check(i, r.x);
    violation = std::max(violation, c.bound_violation);
    contact = std::max(contact, c.contact_distance);
    hand = std::max(hand, c.hand_depth);
    sole = std::max(sole, c.sole_height);
    floor = std::max(floor, c.floor_depth);
    table = std::max(table, c.scene_depth);
    outside_limits += c.within_joint_limits ? 0 : 1;
    // The test_grasp_problem acceptance: contacts within 4 mm, hand at most 2 mm deep, soles
    // within 5 mm of the floor, at most 3 mm below it and 1 cm into the table.
    good += c.contact_distance < 0.004 && c.hand_depth < 0.002 && c.sole_height < 0.005 &&
            c.floor_depth < 0.003 && c.scene_depth < 0.01 && c.within_joint_limits;
  }
  state.counters["good"] = good;
  state.counters["cost"] = cost;
  state.counters["cost0"] = initial;
  state.counters["iters"] = iterations;
  state.counters["evals"] = evaluations;
  state.counters["bound_viol"] = violation;
  state.counters["contact_mm"] = 1e3 * contact;
  state.counters["hand_pen_mm"] = 1e3 * hand;
  state.counters["sole_mm"] = 1e3 * sole;
  state.counters["floor_pen_mm"] = 1e3 * floor;
  state.counters["table_pen_mm"] = 1e3 * table;
  state.counters["off_limits"] = outside_limits;
}

void BM_LmBatch(benchmark::State& state) {
  auto& s = scenarios();
  const int threads = int(state.range(0));
  std::vector<LmResult> results;
  for (auto _ : state) results = solve_lm_batch(s.pointers(), LmOptions{}, threads);
  report(state, results);
}
BENCHMARK(BM_LmBatch)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The grasp module's production path for reference: solve_grasp's two LM stages (pre-grasp
// stage, then the full weights), one thread. Iterations and evaluations: both stages.
void BM_LmTwoStage(benchmark::State& state) {
  auto& s = scenarios();
  std::vector<LmResult> results(kProblems);
  LmWorkspace ws;
  for (auto _ : state) {
    for (int i = 0; i < kProblems; ++i) {
      const GraspSolution g = solve_grasp(s.problems()[i], GraspSolveOptions{}, ws);
      results[i] = g.solve;
      results[i].initial_cost =
          g.pregrasp.iterations ? g.pregrasp.initial_cost : g.solve.initial_cost;
      results[i].iterations += g.pregrasp.iterations;
      results[i].evaluations += g.pregrasp.evaluations;
    }
  }
  report(state, results);
}
BENCHMARK(BM_LmTwoStage)->Unit(benchmark::kMillisecond)->UseRealTime();

// Regularisation 0: l2prox (PETSc's default type and weight 1e-4); 1: lm through the PETSc
// options (TaoOptions rejects lm for bounded problems; the result is projected into the
// bounds).
TaoOptions tao_options(int regularization) {
  TaoOptions o;
  if (regularization == 1) o.petsc_options = "-mogras_tao_brgn_regularization_type lm";
  return o;
}

void BM_TaoBatch(benchmark::State& state) {
  auto& s = scenarios();
  const TaoOptions o = tao_options(int(state.range(0)));
  std::vector<LmResult> results;
  for (auto _ : state) results = solve_tao_batch(s.pointers(), o);
  report(state, results);
}
BENCHMARK(BM_TaoBatch)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TaoFromThreads(benchmark::State& state) {
  auto& s = scenarios();
  const TaoOptions o = tao_options(0);
  std::vector<LmResult> results(kProblems);
  const int threads = int(state.range(0));
  for (auto _ : state) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int i = 0; i < kProblems; ++i)
      results[i] = solve_tao(*s.pointers()[i], s.pointers()[i]->initial_point(), o);
  }
  report(state, results);
}
BENCHMARK(BM_TaoFromThreads)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
