#include "mogras/grasp/solver_backend.hpp"

#include "mogras/core/error.hpp"

// The rules in full (moved here from mogras/grasp/solver_backend.hpp; docs/ has the
// user-facing description).
//
// One entry point for the least-squares backends, so the pipeline picks the solver from its
// configuration:
//   "lm"  - the bounded Levenberg-Marquardt solver (levenberg_marquardt.hpp); the default;
//   "tao" - PETSc TAO, TAOBRGN (tao_solver.hpp).
// Rules:
// - The common options (max_iterations, gradient_tolerance, absolute_cost, record_history)
//   override the same settings of the backend's own options struct (lm / tao), whose other
//   fields are used as they are. gradient_tolerance is LM's |projected g|_inf bound and TAO's
//   gatol (2-norm of the projected gradient).
// - Both backends return LmResult (the cost is 1/2 |r|^2 without TAO's regulariser).
// - solve_batch: LM runs the problems in parallel over OpenMP (threads, 0 = OpenMP's default);
//   TAO runs them one after another (PETSc is not thread-safe). Results do not depend on the
//   thread count with either backend.

namespace mogras::grasp {

const char* to_string(SolverBackend b) {
  switch (b) {
    case SolverBackend::lm:
      return "lm";
    case SolverBackend::tao:
      return "tao";
  }
  return "unknown";
}

SolverBackend solver_backend_from_string(const std::string& s, const std::string& key) {
  if (s == "lm") return SolverBackend::lm;
  if (s == "tao") return SolverBackend::tao;
  throw ConfigError(std::string("[") + key + "]: unknown solver \"" + s +
                    "\" (expected \"lm\" or \"tao\")");
}

LmOptions lm_options(const SolverOptions& options) {
  LmOptions lm = options.lm;
  lm.max_iterations = options.max_iterations;
  lm.gradient_tolerance = options.gradient_tolerance;
  lm.absolute_cost = options.absolute_cost;
  lm.record_history = options.record_history;
  return lm;
}

TaoOptions tao_options(const SolverOptions& options) {
  TaoOptions tao = options.tao;
  tao.max_iterations = options.max_iterations;
  tao.gatol = options.gradient_tolerance;
  tao.absolute_cost = options.absolute_cost;
  tao.record_history = options.record_history;
  return tao;
}

LmResult solve(LeastSquaresProblem& problem, const Eigen::VectorXd& x0,
               const SolverOptions& options) {
  if (options.backend == SolverBackend::tao) return solve_tao(problem, x0, tao_options(options));
  LmWorkspace ws;
  return solve_lm(problem, x0, lm_options(options), ws);
}

std::vector<LmResult> solve_batch(std::span<LeastSquaresProblem* const> problems,
                                  const SolverOptions& options) {
  if (options.backend == SolverBackend::tao) return solve_tao_batch(problems, tao_options(options));
  return solve_lm_batch(problems, lm_options(options), options.threads);
}

}  // namespace mogras::grasp
