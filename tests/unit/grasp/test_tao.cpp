// The PETSc TAO backend (tao_solver.hpp) and the backend switch (solver_backend.hpp): known
// optima, agreement with the Levenberg-Marquardt solver, bounds, sparsity that grows during the
// solve, PETSc errors as mogras::Error, exceptions from evaluate(), repeated solves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/grasp/levenberg_marquardt.hpp"
#include "mogras/grasp/solver_backend.hpp"
#include "mogras/grasp/tao_solver.hpp"
#include "tao_grasp_scenarios.hpp"

using namespace mogras;
using namespace mogras::grasp;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Records the largest bound violation of any point it is evaluated at.
class Recording : public LeastSquaresProblem {
 public:
  double max_violation = 0.0;
  int evaluations = 0;

 protected:
  void record(const Eigen::VectorXd& x) {
    Eigen::VectorXd lo, hi;
    bounds(lo, hi);
    ++evaluations;
    for (int j = 0; j < x.size(); ++j)
      max_violation = std::max({max_violation, lo[j] - x[j], x[j] - hi[j]});
  }
};

// y_i = a exp(b t_i) + c sampled exactly at (a, b, c) = (2, -1.3, 0.5): optimum there, cost 0.
class ExponentialFit : public Recording {
 public:
  static constexpr double a = 2.0, b = -1.3, c = 0.5;
  ExponentialFit() {
    for (int i = 0; i < 20; ++i) {
      t_.push_back(0.2 * i);
      y_.push_back(a * std::exp(b * t_.back()) + c);
    }
  }
  int num_parameters() const override { return 3; }
  int num_residuals() const override { return static_cast<int>(t_.size()); }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector3d(1.0, -0.5, 0.0); }
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, JacobianRows* J) override {
    record(x);
    r.resize(num_residuals());
    if (J) J->begin(3);
    for (int i = 0; i < num_residuals(); ++i) {
      const double e = std::exp(x[1] * t_[i]);
      r[i] = x[0] * e + x[2] - y_[i];
      if (J) {
        J->add(0, e);
        J->add(1, x[0] * t_[i] * e);
        J->add(2, 1.0);
        J->end_row();
      }
    }
  }

 private:
  std::vector<double> t_, y_;
};

// Generalised Rosenbrock (as in test_levenberg_marquardt): optimum x = 1; optional upper bound
// on the odd components.
class Rosenbrock : public Recording {
 public:
  explicit Rosenbrock(int pairs, double upper = kInf) : pairs_(pairs), upper_(upper) {}
  int num_parameters() const override { return 2 * pairs_; }
  int num_residuals() const override { return 2 * pairs_; }
  Eigen::VectorXd initial_point() const override {
    Eigen::VectorXd x(2 * pairs_);
    for (int i = 0; i < pairs_; ++i) {
      x[2 * i] = -1.2;
      x[2 * i + 1] = std::min(1.0, upper_);
    }
    return x;
  }
  void bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override {
    lower = Eigen::VectorXd::Constant(2 * pairs_, -kInf);
    upper = Eigen::VectorXd::Constant(2 * pairs_, kInf);
    for (int i = 0; i < pairs_; ++i) upper[2 * i + 1] = upper_;
  }
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, JacobianRows* J) override {
    record(x);
    r.resize(2 * pairs_);
    if (J) J->begin(2 * pairs_);
    for (int i = 0; i < pairs_; ++i) {
      const double p = x[2 * i], q = x[2 * i + 1];
      r[2 * i] = 10 * (q - p * p);
      r[2 * i + 1] = 1 - p;
      if (J) {
        J->add(2 * i + 1, 10);  // columns in any order
        J->add(2 * i, -20 * p);
        J->end_row();
        J->add(2 * i, -1);
        J->end_row();
      }
    }
  }

 private:
  int pairs_;
  double upper_;
};

// Targets t_j pulled towards with r_j = x_j - t_j, a hinge w max(0, x_j - cap) that switches
// on during the solve (the Jacobian gains entries), coupling rows s (x_j - x_{j+1}) and box
// bounds lower <= x_j <= hi_j. Start below the cap: every hinge row empty at the start.
class HingeProblem : public Recording {
 public:
  static constexpr int n = 6;
  static constexpr double cap = 1.0, w = 2.0, s = 0.3;
  int num_parameters() const override { return n; }
  int num_residuals() const override { return 3 * n - 1; }
  Eigen::VectorXd initial_point() const override { return Eigen::VectorXd::Constant(n, 0.1); }
  void bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override {
    lower = Eigen::VectorXd::Constant(n, 0.0);
    upper = Eigen::VectorXd::Constant(n, kInf);
    upper[n - 1] = 0.8;  // the last component ends on this bound
  }
  static double target(int j) { return 0.5 + 0.4 * j; }
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, JacobianRows* J) override {
    record(x);
    r.resize(num_residuals());
    if (J) J->begin(n);
    for (int j = 0; j < n; ++j) {
      r[j] = x[j] - target(j);
      if (J) {
        J->add(j, 1.0);
        J->end_row();
      }
    }
    for (int j = 0; j < n; ++j) {
      const double e = x[j] - cap;
      r[n + j] = e > 0 ? w * e : 0.0;
      if (J) {
        if (e > 0) J->add(j, w);
        J->end_row();
      }
    }
    for (int j = 0; j + 1 < n; ++j) {
      r[2 * n + j] = s * (x[j] - x[j + 1]);
      if (J) {
        J->add(j, s);
        J->add(j + 1, -s);
        J->end_row();
      }
    }
  }
};

// Throws once x[0] exceeds a threshold.
class Throwing : public ExponentialFit {
 public:
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, JacobianRows* J) override {
    if (x[0] > 1.5) throw InputError("model.npz", "evaluate", "deliberate failure");
    ExponentialFit::evaluate(x, r, J);
  }
};

TaoOptions strict() {
  TaoOptions o;
  o.max_iterations = 200;
  o.gatol = 1e-12;
  return o;
}

LmOptions strict_lm() {
  LmOptions o;
  o.max_iterations = 200;
  o.gradient_tolerance = 1e-12;
  o.cost_tolerance = 0.0;
  return o;
}

TEST(TaoSolver, ExponentialFitKnownOptimumAndAgreesWithLm) {
  ExponentialFit p;
  TaoReport report;
  const LmResult tao = solve_tao(p, p.initial_point(), strict(), &report);
  EXPECT_NEAR(tao.x[0], ExponentialFit::a, 1e-6);
  EXPECT_NEAR(tao.x[1], ExponentialFit::b, 1e-6);
  EXPECT_NEAR(tao.x[2], ExponentialFit::c, 1e-6);
  EXPECT_LT(tao.cost, 1e-14);
  EXPECT_GT(tao.initial_cost, 1.0);
  EXPECT_EQ(tao.termination, LmTermination::gradient) << report.reason;
  EXPECT_GT(tao.iterations, 2);
  // Every evaluate() call is counted, and only those.
  EXPECT_EQ(tao.evaluations, p.evaluations);
  ASSERT_EQ(int(tao.cost_history.size()), tao.iterations + 1);
  EXPECT_EQ(tao.cost_history.front(), tao.initial_cost);
  EXPECT_NEAR(tao.cost_history.back(), tao.cost, 1e-14);

  ExponentialFit q;
  LmWorkspace ws;
  const LmResult lm = solve_lm(q, q.initial_point(), strict_lm(), ws);
  EXPECT_LT((tao.x - lm.x).norm(), 1e-6);
  EXPECT_NEAR(tao.cost, lm.cost, 1e-12);
}

TEST(TaoSolver, RosenbrockOptimum) {
  Rosenbrock p(3);
  const LmResult r = solve_tao(p, p.initial_point(), strict());
  EXPECT_LT(r.cost, 1e-16);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(r.x[j], 1.0, 1e-7);
}

TEST(TaoSolver, BoundedOptimumOnTheBoundAgreesWithLm) {
  // x_odd <= 0.5: each pair's optimum is on the bound, a the root of
  // -400 a (0.5 - a^2) - 2 (1 - a) = 0 (see test_levenberg_marquardt).
  Rosenbrock p(2, 0.5);
  const LmResult r = solve_tao(p, p.initial_point(), strict());
  EXPECT_DOUBLE_EQ(r.x[1], 0.5);
  EXPECT_DOUBLE_EQ(r.x[3], 0.5);
  EXPECT_NEAR(r.x[0], 0.7085, 1e-3);
  EXPECT_NEAR(-400 * r.x[0] * (0.5 - r.x[0] * r.x[0]) - 2 * (1 - r.x[0]), 0.0, 1e-4);
  EXPECT_EQ(p.max_violation, 0.0);  // never evaluated outside the bounds

  Rosenbrock q(2, 0.5);
  LmWorkspace ws;
  const LmResult lm = solve_lm(q, q.initial_point(), strict_lm(), ws);
  EXPECT_LT((r.x - lm.x).norm(), 1e-6);
  EXPECT_NEAR(r.cost, lm.cost, 1e-10);
}

TEST(TaoSolver, GrowingSparsitySparseEqualsDenseAndKnownOptimum) {
  HingeProblem sparse_p, dense_p, lm_p, default_p;
  // l2prox with PETSc's weight 1e-4 stops at a stationary point of the regularised objective
  // (|grad cost| <= lambda |last step|); with a negligible weight TAO is pure Gauss-Newton.
  const LmResult with_default = solve_tao(default_p, default_p.initial_point(), TaoOptions{});
  TaoOptions o = strict();
  o.regularization_weight = 1e-12;
  const LmResult sparse = solve_tao(sparse_p, sparse_p.initial_point(), o);
  o.dense_jacobian = true;
  const LmResult dense = solve_tao(dense_p, dense_p.initial_point(), o);
  EXPECT_LT((sparse.x - dense.x).norm(), 1e-10);
  EXPECT_EQ(sparse.iterations, dense.iterations);
  EXPECT_EQ(sparse_p.max_violation, 0.0);
  EXPECT_DOUBLE_EQ(sparse.x[HingeProblem::n - 1], 0.8);  // on its upper bound
  // Components beyond the cap: the hinges are active at the optimum (they started inactive).
  int above = 0;
  for (int j = 0; j < HingeProblem::n; ++j) above += sparse.x[j] > HingeProblem::cap;
  EXPECT_GE(above, 2);
  // Stationarity of the free components: (J^T r)_j = 0.
  Eigen::VectorXd r;
  JacobianRows J;
  sparse_p.evaluate(sparse.x, r, &J);
  const Eigen::VectorXd g = J.dense().transpose() * r;
  for (int j = 0; j + 1 < HingeProblem::n; ++j) EXPECT_NEAR(g[j], 0.0, 1e-9) << j;
  EXPECT_LT(g[HingeProblem::n - 1], 0.0);  // pushing against the upper bound

  LmWorkspace ws;
  const LmResult lm = solve_lm(lm_p, lm_p.initial_point(), strict_lm(), ws);
  EXPECT_LT((sparse.x - lm.x).norm(), 1e-8);
  EXPECT_NEAR(sparse.cost, lm.cost, 1e-12);
  EXPECT_LT((with_default.x - lm.x).norm(), 1e-3);
  EXPECT_NEAR(with_default.cost, lm.cost, 1e-6);
  EXPECT_EQ(default_p.max_violation, 0.0);
}

TEST(TaoSolver, OptionsPrefixReachesTao) {
  ExponentialFit p;
  TaoOptions o = strict();
  o.petsc_options = "-mogras_tao_max_it 2";
  const LmResult r = solve_tao(p, p.initial_point(), o);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_EQ(r.termination, LmTermination::max_iterations);
  // The option lives in this solve's database only.
  const LmResult again = solve_tao(p, p.initial_point(), strict());
  EXPECT_GT(again.iterations, 2);
  // A misspelt option: one warning, once.
  const long warnings = log::warning_count();
  o.petsc_options = "-mogras_tao_max_itt 2";
  EXPECT_GT(solve_tao(p, p.initial_point(), o).iterations, 2);
  EXPECT_EQ(log::warning_count(), warnings + 1);
  solve_tao(p, p.initial_point(), o);
  EXPECT_EQ(log::warning_count(), warnings + 1);
  o.petsc_options = "-mogras_tao_max_it 2";
  // Another prefix: the option no longer applies.
  o.options_prefix = "other_";
  EXPECT_GT(solve_tao(p, p.initial_point(), o).iterations, 2);
}

TEST(TaoSolver, PetscErrorsBecomeMograsErrors) {
  ExponentialFit p;
  TaoOptions o;
  o.petsc_options = "-mogras_tao_max_it abc";
  try {
    solve_tao(p, p.initial_point(), o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("PETSc error"), std::string::npos) << what;
    EXPECT_NE(what.find("abc"), std::string::npos) << what;
  }
  o.petsc_options = "-mogras_tao_brgn_regularization_type bogus";
  try {
    solve_tao(p, p.initial_point(), o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bogus"), std::string::npos) << e.what();
  }
  // PETSc is still usable afterwards.
  EXPECT_LT(solve_tao(p, p.initial_point(), strict()).cost, 1e-14);
}

TEST(TaoSolver, EvaluateExceptionPassesThroughUnchanged) {
  Throwing p;
  EXPECT_THROW(solve_tao(p, p.initial_point(), strict()), InputError);
  ExponentialFit q;
  EXPECT_LT(solve_tao(q, q.initial_point(), strict()).cost, 1e-14);
}

TEST(TaoSolver, RegularizationTypes) {
  for (TaoRegularization reg :
       {TaoRegularization::l2_prox, TaoRegularization::l2_pure, TaoRegularization::lm}) {
    ExponentialFit p;
    TaoOptions o = strict();
    o.regularization = reg;
    o.regularization_weight = reg == TaoRegularization::l2_pure ? 1e-12 : 1e-4;
    const LmResult r = solve_tao(p, p.initial_point(), o);
    EXPECT_NEAR(r.x[0], ExponentialFit::a, 1e-5) << to_string(reg);
    EXPECT_NEAR(r.x[1], ExponentialFit::b, 1e-5) << to_string(reg);
  }
  EXPECT_EQ(tao_regularization_from_string("lm"), TaoRegularization::lm);
  // "lm" (unit line search) on a bounded problem: refused as an option, projected into the
  // bounds when chosen through the PETSc options.
  Rosenbrock bounded(2, 0.5);
  TaoOptions o = strict();
  o.regularization = TaoRegularization::lm;
  EXPECT_THROW(solve_tao(bounded, bounded.initial_point(), o), ConfigError);
  o.regularization = TaoRegularization::l2_prox;
  o.petsc_options = "-mogras_tao_brgn_regularization_type lm";
  const LmResult r = solve_tao(bounded, bounded.initial_point(), o);
  EXPECT_LE(r.x[1], 0.5);
  EXPECT_LE(r.x[3], 0.5);
  EXPECT_THROW(tao_regularization_from_string("l1"), ConfigError);
}

TEST(TaoSolver, RepeatedSolvesAreIdentical) {
  petsc_environment();
  petsc_environment();  // idempotent
  EXPECT_TRUE(petsc_owned_by_mogras());
  Rosenbrock first(2);
  const LmResult ref = solve_tao(first, first.initial_point(), strict());
  for (int k = 0; k < 50; ++k) {
    Rosenbrock p(2);
    const LmResult r = solve_tao(p, p.initial_point(), strict());
    ASSERT_TRUE(r.x == ref.x) << k;
    ASSERT_EQ(r.iterations, ref.iterations);
  }
}

TEST(TaoSolver, BatchEqualsSingleSolves) {
  std::vector<Rosenbrock> problems;
  for (int i = 0; i < 4; ++i) problems.emplace_back(i + 1, i % 2 ? 0.5 : kInf);
  std::vector<LeastSquaresProblem*> ptrs;
  for (auto& p : problems) ptrs.push_back(&p);
  const auto batch = solve_tao_batch(ptrs, strict());
  for (int i = 0; i < 4; ++i) {
    Rosenbrock p(i + 1, i % 2 ? 0.5 : kInf);
    const LmResult one = solve_tao(p, p.initial_point(), strict());
    EXPECT_TRUE(batch[i].x == one.x) << i;
  }
}

// solve_tao from several OpenMP threads: serialised by the backend's mutex, same results (the
// MPI thread level aside: PETSc started MPI here; see tao_solver.hpp for FUNNELED programs).
TEST(TaoSolver, CallsFromThreadsAreSerialisedAndIdentical) {
  std::vector<Rosenbrock> serial_p, threaded_p;
  for (int i = 0; i < 6; ++i) {
    serial_p.emplace_back(i + 1, i % 2 ? 0.5 : kInf);
    threaded_p.emplace_back(i + 1, i % 2 ? 0.5 : kInf);
  }
  std::vector<LmResult> serial(6), threaded(6);
  for (int i = 0; i < 6; ++i) serial[i] = solve_tao(serial_p[i], serial_p[i].initial_point());
#pragma omp parallel for num_threads(2) schedule(dynamic, 1)
  for (int i = 0; i < 6; ++i) threaded[i] = solve_tao(threaded_p[i], threaded_p[i].initial_point());
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(serial[i].x == threaded[i].x) << i;
    EXPECT_EQ(serial[i].iterations, threaded[i].iterations);
  }
}

TEST(SolverBackend, DispatchAndCommonOptions) {
  EXPECT_EQ(solver_backend_from_string("tao"), SolverBackend::tao);
  EXPECT_EQ(solver_backend_from_string("lm"), SolverBackend::lm);
  try {
    solver_backend_from_string("ceres");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("grasp.solver"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("ceres"), std::string::npos);
  }
  SolverOptions o;
  o.max_iterations = 200;
  o.gradient_tolerance = 1e-12;
  o.lm.cost_tolerance = 0.0;
  EXPECT_EQ(tao_options(o).max_iterations, 200);
  EXPECT_EQ(tao_options(o).gatol, 1e-12);
  EXPECT_EQ(lm_options(o).gradient_tolerance, 1e-12);

  std::vector<Rosenbrock> problems;
  for (int i = 0; i < 3; ++i) problems.emplace_back(i + 1, 0.5);
  std::vector<LeastSquaresProblem*> ptrs;
  for (auto& p : problems) ptrs.push_back(&p);
  o.backend = SolverBackend::lm;
  const auto lm = solve_batch(ptrs, o);
  o.backend = SolverBackend::tao;
  const auto tao = solve_batch(ptrs, o);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT((lm[i].x - tao[i].x).norm(), 1e-6) << i;
    EXPECT_NEAR(lm[i].cost, tao[i].cost, 1e-10) << i;
    const LmResult single = solve(*ptrs[i], ptrs[i]->initial_point(), o);
    EXPECT_TRUE(single.x == tao[i].x);
  }
  // max_iterations reaches the backend.
  o.max_iterations = 1;
  EXPECT_EQ(solve(*ptrs[2], ptrs[2]->initial_point(), o).iterations, 1);
}

// Both backends on a grasp problem of grasp_problem.hpp (built-in body, a sphere on a table):
// both bring the cost down by more than 3 orders of magnitude within the default 60
// iterations, stay within the joint limits, and end at grasps of similar quality.
TEST(TaoSolver, GraspProblemBothBackends) {
  grasp::testing::SolverScenarios scenarios(1);
  LeastSquaresProblem& problem = *scenarios.pointers()[0];
  SolverOptions o;
  const LmResult lm = solve(problem, problem.initial_point(), o);
  o.backend = SolverBackend::tao;
  const LmResult tao = solve(problem, problem.initial_point(), o);
  EXPECT_EQ(lm.initial_cost, tao.initial_cost);
  for (const LmResult* r : {&lm, &tao}) {
    EXPECT_LT(r->cost, 1e-3 * r->initial_cost);
    const grasp::testing::GraspChecks c = scenarios.check(0, r->x);
    EXPECT_EQ(c.bound_violation, 0.0);
    EXPECT_TRUE(c.within_joint_limits);
    EXPECT_LT(c.contact_distance, 0.01);
    EXPECT_LT(c.hand_depth, 0.003);
    EXPECT_LT(c.floor_depth, 0.003);
  }
  EXPECT_LT(tao.cost, 2.0 * lm.cost);
  EXPECT_LT(lm.cost, 2.0 * tao.cost);
  std::printf("grasp: lm cost %.4g (%d it, %.3f s), tao cost %.4g (%d it, %.3f s)\n", lm.cost,
              lm.iterations, lm.seconds, tao.cost, tao.iterations, tao.seconds);
}

}  // namespace
