#pragma once
// Bounded Levenberg-Marquardt over a LeastSquaresProblem (least_squares.hpp): active-set
// projected steps on the damped normal equations, with a reusable workspace (no allocation
// once warm).
// Details: docs/grasp.md; the iteration in full at the top of grasp/levenberg_marquardt.cpp.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mogras/grasp/least_squares.hpp"

namespace mogras::grasp {

struct LmOptions {
  int max_iterations = 60;
  double initial_lambda = 1e-3;
  double max_lambda = 1e10;
  double min_diagonal = 1e-9;
  double gradient_tolerance = 1e-10;
  double step_tolerance = 1e-9;
  double cost_tolerance = 1e-7;  ///< relative decrease of an accepted step
  double absolute_cost = 0.0;    ///< stop when cost <= this
  bool dense_normal_equations = false;
  bool record_history = true;  ///< cost after every iteration in LmResult::cost_history
};

enum class LmTermination {
  gradient,        ///< projected gradient below gradient_tolerance
  step,            ///< step below step_tolerance
  cost,            ///< relative cost decrease below cost_tolerance
  absolute_cost,   ///< cost <= absolute_cost
  damping,         ///< lambda exceeded max_lambda (no descent found)
  max_iterations,  ///< max_iterations reached
};
const char* to_string(LmTermination t);

struct LmResult {
  Eigen::VectorXd x;
  double initial_cost = 0.0, cost = 0.0;
  int iterations = 0;   ///< accepted + rejected steps (each one linear solve)
  int accepted = 0;     ///< accepted steps
  int evaluations = 0;  ///< residual evaluations (with or without Jacobian)
  LmTermination termination = LmTermination::max_iterations;
  std::vector<double> cost_history;  ///< cost before iteration 0, then after each iteration
  double seconds = 0.0;
};

/// Per-problem storage of the solver.
struct LmWorkspace {
  Eigen::VectorXd x, trial, step, r, trial_r, g, lower, upper, tmp;
  Eigen::MatrixXd jtj, system, dense_j;
  std::vector<char> fixed;
  /// Sized by resize() in place (emplace): Eigen's LLT(n) leaves its status field unset, so
  /// assigning a fresh one would read an uninitialised enum (UBSan).
  std::optional<Eigen::LLT<Eigen::MatrixXd, Eigen::Upper>> llt;
  JacobianRows jacobian, trial_jacobian;
  void resize(int n, int m);
};

/// Solves from problem.initial_point().
LmResult solve_lm(LeastSquaresProblem& problem, const LmOptions& options = {});
/// The same from x0 (clamped into the bounds) with caller-provided workspace.
LmResult solve_lm(LeastSquaresProblem& problem, const Eigen::VectorXd& x0, const LmOptions& options,
                  LmWorkspace& workspace);

/// Solves every problem (OpenMP over problems, dynamic schedule; results do not depend on
/// the thread count: each problem is solved by one thread from its own start). threads <= 0:
/// OpenMP's default.
std::vector<LmResult> solve_lm_batch(std::span<LeastSquaresProblem* const> problems,
                                     const LmOptions& options = {}, int threads = 0);

}  // namespace mogras::grasp
