#pragma once
// PETSc TAO backend for a LeastSquaresProblem (least_squares.hpp): TAOBRGN, bounded regularised
// Gauss-Newton (TAO's BNLS bounded Newton line search on
//   f(x) = 1/2 |r(x)|^2 + regulariser,
// Hessian J^T J + regulariser Hessian applied matrix-free by BRGN).
//
// Rules:
// - Every solve runs on PETSC_COMM_SELF with its own Tao, Vecs and Jacobian Mat (created and
//   destroyed per call). The residual Jacobian is a MATSEQAIJ whose pattern is the union of
//   every pattern evaluate() has returned during this solve (grown when a hinge switches on;
//   missing entries of the union hold 0), or a MATSEQDENSE matrix (TaoOptions::dense_jacobian).
// - TAO evaluates the residual and then the Jacobian at the same point: the solver calls
//   problem.evaluate() once with the Jacobian and serves both from that (LmResult::evaluations
//   counts evaluate() calls).
// - x0 is clamped into the bounds; -inf / +inf bounds become PETSC_NINFINITY / PETSC_INFINITY.
// - The returned x lies inside the bounds (a TAO solution outside them - possible only with a
//   unit line search chosen through the PETSc options - is projected; TaoReport::projected).
//   l2prox / l2pure: BNLS's projected line search never evaluates outside the bounds.
//   l2prox stops at a stationary point of cost + lambda/2 |x - x_prev|^2, so the gradient of
//   the cost there is up to lambda |last step| (use a small weight for tight agreement).
// - The returned cost is 1/2 |r|^2 at the returned x (without the regulariser).
//   LmResult::iterations and ::accepted are TAO's iteration count (each accepted Newton step);
//   cost_history is the cost before iteration 0 and after each TAO iteration.
//   LmResult::termination maps TAO's converged reason: GATOL/GRTOL/GTTOL -> kGradient,
//   STEPTOL -> kStep, MINF -> kAbsoluteCost, MAXITS/MAXFCN -> kMaxIterations, line-search /
//   trust-region failure or NaN -> kDamping (no descent found); TaoReport has TAO's own name.
// - Options: TaoOptions below are applied first; then the PETSc options database is read with
//   the prefix options_prefix (default "mogras_": -mogras_tao_max_it 50,
//   -mogras_tao_brgn_regularization_type lm, -mogras_tao_brgn_subsolver_tao_monitor ...).
//   Each solve reads a private options database holding TaoOptions::petsc_options followed by
//   the PETSC_OPTIONS environment variable (later entries win), so a solve never changes the
//   options of another and the environment can override the configuration. An option with
//   the prefix that no PETSc object read (a misspelt key) gives one log warning per name.
// - Errors: every PETSc call is checked; a failing call throws mogras::Error with PETSc's
//   message and the failing function ("PETSc error 62 in TaoSetFromOptions: ..."). An
//   exception thrown by problem.evaluate() inside TAO is caught at the C boundary and
//   rethrown unchanged after TAO has unwound.
// - PETSc initialisation (petsc_environment()): PetscInitialize once, on the first solve, only
//   if PETSc is not initialised yet; uses MPI if the program initialised it (mogras'
//   parallel::Environment) and then finalises PETSc from a delete callback on MPI_COMM_SELF,
//   i.e. at the start of MPI_Finalize, before MPI goes away; if MPI was not initialised
//   PETSc initialises it and an atexit handler calls PetscFinalize (which finalises MPI).
//   If someone else initialised PETSc, they own finalisation. PETSc's signal handlers are off.
// - Threads: Debian's PETSc 3.18 is not thread-safe. Every TAO solve takes one process-wide
//   mutex (PETSc calls and the problem's evaluate() run under it), so solve_tao may be called
//   from several threads but solves run one at a time; solve_tao_batch runs serially on the
//   calling thread. PETSc makes MPI calls (communicator attributes of PETSC_COMM_SELF) inside a
//   solve: with MPI initialised as MPI_THREAD_FUNNELED (parallel::Environment) call TAO from
//   the main thread only (solve_tao_batch), or initialise MPI with MPI_THREAD_SERIALIZED.
#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "mogras/grasp/least_squares.hpp"
#include "mogras/grasp/levenberg_marquardt.hpp"

namespace mogras::grasp {

enum class TaoRegularization {
  kL2Prox,  ///< lambda/2 |x - x_k|^2 (proximal point; PETSc's default "l2prox")
  kL2Pure,  ///< lambda/2 |x|^2 ("l2pure")
  kLm,      ///< damping lambda diag(J^T J) in the Hessian only, unit line search ("lm");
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
  TaoRegularization regularization = TaoRegularization::kL2Prox;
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

/// Makes sure PETSc is initialised (see the rules above); throws mogras::Error if PETSc
/// cannot be initialised or was finalised already. Thread-safe.
void petsc_environment();
/// True once mogras has initialised PETSc itself (false if someone else did).
bool petsc_owned_by_mogras();

}  // namespace mogras::grasp
