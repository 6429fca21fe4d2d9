#pragma once
// PETSc TAO backend for a LeastSquaresProblem (least_squares.hpp): TAOBRGN, bounded regularised
// Gauss-Newton, one problem at a time on PETSC_COMM_SELF (calls from threads serialised). x0
// is clamped into the bounds and the result stays inside them; PETSc errors become
// mogras::Error; options come from TaoOptions and the PETSc options database (prefix
// "mogras_").
// Details: docs/grasp.md; the rules in full at the top of grasp/tao_solver.cpp.
#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "mogras/grasp/least_squares.hpp"
#include "mogras/grasp/levenberg_marquardt.hpp"

namespace mogras::grasp {

enum class TaoRegularization {
  l2_prox,  ///< lambda/2 |x - x_k|^2 (proximal point; PETSc's default "l2prox")
  l2_pure,  ///< lambda/2 |x|^2 ("l2pure")
  lm,       ///< damping lambda diag(J^T J) in the Hessian only, unit line search ("lm");
            ///< unbounded problems only (its iterates leave the bounds: ConfigError otherwise)
};
const char* to_string(TaoRegularization r);
/// "l2prox" | "l2pure" | "lm"; throws ConfigError naming `key` otherwise.
TaoRegularization tao_regularization_from_string(const std::string& s,
                                                 const std::string& key = "regularization");

struct TaoOptions {
  int max_iterations = 60;
  int max_evaluations = 1000;  ///< TAO's max function evaluations
  double gatol = 1e-10;        ///< |g| <= gatol
  double grtol = 0.0;          ///< |g| / |f| <= grtol
  double gttol = 0.0;          ///< |g| / |g0| <= gttol
  double absolute_cost = 0.0;  ///< TaoSetFunctionLowerBound: stop when cost <= this
  TaoRegularization regularization = TaoRegularization::l2_prox;
  double regularization_weight = 1e-4;  ///< BRGN lambda
  bool dense_jacobian = false;          ///< MATSEQDENSE instead of MATSEQAIJ
  bool record_history = true;
  std::string options_prefix = "mogras_";  ///< PETSc options prefix of the Tao
  std::string petsc_options;               ///< e.g. "-mogras_tao_brgn_subsolver_tao_monitor"
};

/// TAO's own account of a solve.
struct TaoReport {
  std::string reason;         ///< TaoConvergedReasons name, e.g. "CONVERGED_GATOL"
  int linear_iterations = 0;  ///< total KSP iterations
  double gradient_norm = 0.0;
  bool projected = false;  ///< TAO's solution was outside the bounds and was projected
};

/// Solves from x0 (clamped into the bounds).
LmResult solve_tao(LeastSquaresProblem& problem, const Eigen::VectorXd& x0,
                   const TaoOptions& options = {}, TaoReport* report = nullptr);
/// Solves every problem from its initial_point(), one after another (PETSc is not
/// thread-safe). If a solve throws, the first failing problem's exception is rethrown after
/// the others have been solved (as solve_lm_batch).
std::vector<LmResult> solve_tao_batch(std::span<LeastSquaresProblem* const> problems,
                                      const TaoOptions& options = {});

/// Makes sure PETSc is initialised (rules in grasp/tao_solver.cpp); throws mogras::Error if PETSc
/// cannot be initialised or was finalised already. Thread-safe.
void petsc_environment();
/// True once mogras has initialised PETSc itself (false if someone else did).
bool petsc_owned_by_mogras();

}  // namespace mogras::grasp
