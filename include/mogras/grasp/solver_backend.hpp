#pragma once
// One entry point for the least-squares backends, so the pipeline picks the solver from its
// configuration: "lm" (levenberg_marquardt.hpp, the default) or "tao" (tao_solver.hpp).
// Details: docs/grasp.md; the rules in full at the top of grasp/solver_backend.cpp.
#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "mogras/grasp/least_squares.hpp"
#include "mogras/grasp/levenberg_marquardt.hpp"
#include "mogras/grasp/tao_solver.hpp"

namespace mogras::grasp {

enum class SolverBackend { lm, tao };
const char* to_string(SolverBackend b);
/// "lm" | "tao"; throws ConfigError naming `key` otherwise.
SolverBackend solver_backend_from_string(const std::string& s,
                                         const std::string& key = "grasp.solver");

struct SolverOptions {
  SolverBackend backend = SolverBackend::lm;
  int max_iterations = 60;
  double gradient_tolerance = 1e-10;
  double absolute_cost = 0.0;
  bool record_history = true;
  int threads = 0;  ///< LM batches: OpenMP threads (0: OpenMP's default)
  LmOptions lm;     ///< LM-only settings (damping, step and cost tolerances ...)
  TaoOptions tao;   ///< TAO-only settings (grtol, gttol, regularisation, PETSc options ...)
};

/// The backend options with the common settings applied.
LmOptions lm_options(const SolverOptions& options);
TaoOptions tao_options(const SolverOptions& options);

/// Solves from x0 (clamped into the bounds) with the selected backend.
LmResult solve(LeastSquaresProblem& problem, const Eigen::VectorXd& x0,
               const SolverOptions& options = {});
/// Solves every problem from its initial_point() with the selected backend.
std::vector<LmResult> solve_batch(std::span<LeastSquaresProblem* const> problems,
                                  const SolverOptions& options = {});

}  // namespace mogras::grasp
