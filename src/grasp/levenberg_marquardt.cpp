#include "mogras/grasp/levenberg_marquardt.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <utility>

#include "mogras/core/error.hpp"
#include "mogras/core/parallel_for.hpp"
#include "mogras/core/timer.hpp"

// The rules in full (moved here from mogras/grasp/levenberg_marquardt.hpp; docs/ has the
// user-facing description).
//
// Bounded Levenberg-Marquardt over a LeastSquaresProblem (least_squares.hpp).
//
// Iteration k at x (inside the bounds), with r, J and the gradient g = J^T r:
// - Active set: a component at its lower bound with g_j > 0, or at its upper bound with
//   g_j < 0, is fixed for this step (its row and column of the system are replaced by the
//   identity, step 0).
// - Step: (J^T J + lambda D) dx = -g over the free components, D = diag(max(diag(J^T J),
//   min_diagonal)) (Marquardt scaling), solved by Cholesky (LLT; lambda is raised on failure).
// - Trial x' = clamp(x + dx, lower, upper), evaluated with its Jacobian (kept if accepted). The
// gain ratio rho = (cost - cost') /
//   (predicted decrease of the linear model for the projected step). Accept when rho > 0
//   (and cost' < cost): lambda *= max(1/3, 1 - (2 rho - 1)^3), nu = 2; otherwise lambda *=
//   nu, nu *= 2 (Nielsen's rule).
// - Stop: |g_free|_inf <= gradient_tolerance; |dx| <= step_tolerance (|x| + step_tolerance);
//   relative cost decrease of an accepted step < cost_tolerance; cost <= absolute_cost;
//   lambda > max_lambda; max_iterations reached.
// Normal equations: accumulated from the sparse Jacobian rows (default) or formed densely
// (J dense, then J^T J); both give the same result up to rounding.
// All storage is allocated once in an LmWorkspace sized for the problem; the iteration loop
// does not allocate (the problem's evaluate() is responsible for its own storage).

namespace mogras::grasp {

const char* to_string(LmTermination t) {
  switch (t) {
    case LmTermination::gradient:
      return "gradient";
    case LmTermination::step:
      return "step";
    case LmTermination::cost:
      return "cost";
    case LmTermination::absolute_cost:
      return "absolute_cost";
    case LmTermination::damping:
      return "damping";
    case LmTermination::max_iterations:
      return "max_iterations";
  }
  return "unknown";
}

void LmWorkspace::resize(int n, int m) {
  for (Eigen::VectorXd* v : {&x, &trial, &step, &g, &lower, &upper, &tmp})
    if (v->size() != n) v->resize(n);
  for (Eigen::VectorXd* v : {&r, &trial_r})
    if (v->size() != m) v->resize(m);
  if (jtj.rows() != n) jtj.resize(n, n);
  if (system.rows() != n) system.resize(n, n);
  fixed.resize(n);
  if (!llt || llt->rows() != n) llt.emplace(n);
}

namespace {

void form_normal_equations(const LmOptions& options, LmWorkspace& ws) {
  if (options.dense_normal_equations) {
    ws.dense_j = ws.jacobian.dense();
    ws.jtj.setZero();
    ws.jtj.selfadjointView<Eigen::Upper>().rankUpdate(ws.dense_j.transpose());
    ws.g.noalias() = ws.dense_j.transpose() * ws.r;
  } else {
    ws.jacobian.normal_equations(ws.r, ws.jtj, ws.g);
  }
}

}  // namespace

LmResult solve_lm(LeastSquaresProblem& problem, const LmOptions& options) {
  LmWorkspace ws;
  return solve_lm(problem, problem.initial_point(), options, ws);
}

LmResult solve_lm(LeastSquaresProblem& problem, const Eigen::VectorXd& x0, const LmOptions& options,
                  LmWorkspace& ws) {
  Stopwatch clock;
  const int n = problem.num_parameters(), m = problem.num_residuals();
  MOGRAS_CHECK(x0.size() == n, "solve_lm: start point has the wrong size");
  ws.resize(n, m);
  problem.bounds(ws.lower, ws.upper);
  MOGRAS_CHECK(ws.lower.size() == n && ws.upper.size() == n, "solve_lm: bounds of wrong size");
  ws.x = x0.cwiseMax(ws.lower).cwiseMin(ws.upper);

  LmResult result;
  if (options.record_history) result.cost_history.reserve(options.max_iterations + 1);
  problem.evaluate(ws.x, ws.r, &ws.jacobian);
  ++result.evaluations;
  MOGRAS_CHECK(ws.r.size() == m, "solve_lm: evaluate returned the wrong number of residuals");
  double cost = half_squared_norm(ws.r);
  result.initial_cost = cost;
  if (options.record_history) result.cost_history.push_back(cost);

  double lambda = options.initial_lambda, nu = 2.0;
  bool need_normal = true;
  result.termination = LmTermination::max_iterations;
  while (result.iterations < options.max_iterations) {
    if (cost <= options.absolute_cost) {
      result.termination = LmTermination::absolute_cost;
      break;
    }
    if (need_normal) {
      form_normal_equations(options, ws);
      need_normal = false;
    }
    double gmax = 0.0;
    for (int j = 0; j < n; ++j) {
      ws.fixed[j] =
          (ws.x[j] <= ws.lower[j] && ws.g[j] > 0) || (ws.x[j] >= ws.upper[j] && ws.g[j] < 0);
      if (!ws.fixed[j]) gmax = std::max(gmax, std::abs(ws.g[j]));
    }
    if (gmax <= options.gradient_tolerance) {
      result.termination = LmTermination::gradient;
      break;
    }
    ws.system.triangularView<Eigen::Upper>() = ws.jtj.triangularView<Eigen::Upper>();
    for (int j = 0; j < n; ++j) {
      if (ws.fixed[j]) {
        ws.system.col(j).head(j).setZero();
        ws.system.row(j).tail(n - j).setZero();
        ws.system(j, j) = 1.0;
        ws.step[j] = 0.0;
      } else {
        ws.system(j, j) += lambda * std::max(ws.jtj(j, j), options.min_diagonal);
        ws.step[j] = -ws.g[j];
      }
    }
    ++result.iterations;
    ws.llt->compute(ws.system);
    if (ws.llt->info() != Eigen::Success) {
      lambda *= nu;
      nu *= 2;
      if (lambda > options.max_lambda) {
        result.termination = LmTermination::damping;
        break;
      }
      if (options.record_history) result.cost_history.push_back(cost);
      continue;
    }
    ws.llt->solveInPlace(ws.step);
    ws.trial = (ws.x + ws.step).cwiseMax(ws.lower).cwiseMin(ws.upper);
    ws.step = ws.trial - ws.x;  // the projected step
    if (ws.step.norm() <= options.step_tolerance * (ws.x.norm() + options.step_tolerance)) {
      result.termination = LmTermination::step;
      if (options.record_history) result.cost_history.push_back(cost);
      break;
    }
    problem.evaluate(ws.trial, ws.trial_r, &ws.trial_jacobian);
    ++result.evaluations;
    const double trial_cost = half_squared_norm(ws.trial_r);
    ws.tmp.noalias() = ws.jtj.selfadjointView<Eigen::Upper>() * ws.step;
    const double predicted = -(ws.g.dot(ws.step) + 0.5 * ws.step.dot(ws.tmp));
    if (std::isfinite(trial_cost) && trial_cost < cost && predicted > 0) {
      const double rho = (cost - trial_cost) / predicted;
      const double relative = (cost - trial_cost) / std::max(cost, 1e-300);
      std::swap(ws.x, ws.trial);
      std::swap(ws.r, ws.trial_r);
      std::swap(ws.jacobian, ws.trial_jacobian);
      cost = trial_cost;
      need_normal = true;
      ++result.accepted;
      const double t = 2 * rho - 1;
      lambda *= std::max(1.0 / 3.0, 1.0 - t * t * t);
      nu = 2.0;
      if (options.record_history) result.cost_history.push_back(cost);
      if (relative < options.cost_tolerance) {
        result.termination = LmTermination::cost;
        break;
      }
    } else {
      lambda *= nu;
      nu *= 2;
      if (options.record_history) result.cost_history.push_back(cost);
      if (lambda > options.max_lambda) {
        result.termination = LmTermination::damping;
        break;
      }
    }
  }
  result.x = ws.x;
  result.cost = cost;
  result.seconds = clock.seconds();
  return result;
}

std::vector<LmResult> solve_lm_batch(std::span<LeastSquaresProblem* const> problems,
                                     const LmOptions& options, int threads) {
  std::vector<LmResult> results(problems.size());
  // Errors: the first failing problem in index order (independent of the thread count).
  parallel_for_with<LmWorkspace>(
      static_cast<int>(problems.size()), threads, [&](int i, LmWorkspace& ws) {
        results[i] = solve_lm(*problems[i], problems[i]->initial_point(), options, ws);
      });
  return results;
}

}  // namespace mogras::grasp
