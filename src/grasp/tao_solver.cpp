#include "mogras/grasp/tao_solver.hpp"

// petsc includes mpi.h; this file is the grasp module's only PETSc/MPI user. MPI's C API only
// (no C++ bindings to link).
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>
#include <petsctao.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <limits>
#include <mutex>
#include <set>
#include <string>

#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/timer.hpp"

// The rules in full (moved here from mogras/grasp/tao_solver.hpp; docs/ has the
// user-facing description).
//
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
//   LmResult::termination maps TAO's converged reason: GATOL/GRTOL/GTTOL -> gradient,
//   STEPTOL -> step, MINF -> absolute_cost, MAXITS/MAXFCN -> max_iterations, line-search /
//   trust-region failure or NaN -> damping (no descent found); TaoReport has TAO's own name.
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

namespace mogras::grasp {

const char* to_string(TaoRegularization r) {
  switch (r) {
    case TaoRegularization::l2_prox:
      return "l2prox";
    case TaoRegularization::l2_pure:
      return "l2pure";
    case TaoRegularization::lm:
      return "lm";
  }
  return "unknown";
}

TaoRegularization tao_regularization_from_string(const std::string& s, const std::string& key) {
  for (TaoRegularization r :
       {TaoRegularization::l2_prox, TaoRegularization::l2_pure, TaoRegularization::lm})
    if (s == to_string(r)) return r;
  throw ConfigError(std::string("[") + key + "]: unknown TAO regularization \"" + s +
                    "\" (expected \"l2prox\", \"l2pure\" or \"lm\")");
}

namespace {

// --- Process-wide PETSc state (all under petsc_mutex) ---------------------------------------

std::mutex& petsc_mutex() {
  static std::mutex m;
  return m;
}

enum class PetscState { uninitialised, owned, foreign, finalised };
PetscState g_state = PetscState::uninitialised;
int g_self_keyval = MPI_KEYVAL_INVALID;

// The message of the error being propagated (PETSC_ERROR_INITIAL) and the functions it passed.
struct ErrorCapture {
  std::string message, origin, trace;
};
ErrorCapture g_error;

PetscErrorCode capture_error(MPI_Comm, int line, const char* func, const char* file,
                             PetscErrorCode code, PetscErrorType type, const char* message, void*) {
  if (type == PETSC_ERROR_INITIAL) {
    g_error.message = message ? message : "";
    g_error.origin = std::string(func ? func : "?") + " (" + (file ? file : "?") + ":" +
                     std::to_string(line) + ")";
    g_error.trace.clear();
  } else if (func) {
    if (!g_error.trace.empty()) g_error.trace += " <- ";
    g_error.trace += func;
  }
  return code;
}

[[noreturn]] void throw_petsc_error(PetscErrorCode code, const char* call) {
  std::string name(call);
  name = name.substr(0, name.find('('));
  const char* text = nullptr;
  PetscErrorMessage(code, &text, nullptr);
  std::string msg = std::string("PETSc error ") + std::to_string(code) + " in " + name;
  if (text) msg += std::string(": ") + text;
  if (!g_error.message.empty()) msg += std::string(": ") + g_error.message;
  if (!g_error.origin.empty()) msg += std::string(" [raised in ") + g_error.origin + "]";
  g_error = {};
  throw Error(msg);
}

#define MOGRAS_PETSC_CALL(expr)                                            \
  do {                                                                     \
    const PetscErrorCode mogras_petsc_rc_ = (expr);                        \
    if (mogras_petsc_rc_ != 0) throw_petsc_error(mogras_petsc_rc_, #expr); \
  } while (0)

void finalise_owned_petsc() {
  if (g_state != PetscState::owned) return;
  g_state = PetscState::finalised;
  PetscBool finalised = PETSC_FALSE;
  PetscFinalized(&finalised);
  if (!finalised) PetscFinalize();
}

// MPI_Finalize deletes MPI_COMM_SELF's attributes first, while MPI is still fully usable
// (MPI-2.2 and later): PETSc goes before MPI.
int finalise_at_mpi_finalize(MPI_Comm, int, void*, void*) {
  std::lock_guard lock(petsc_mutex());
  finalise_owned_petsc();
  return MPI_SUCCESS;
}

void finalise_at_exit() {
  std::lock_guard lock(petsc_mutex());
  if (g_state != PetscState::owned) return;
  int mpi_finalised = 0;
  MPI_Finalized(&mpi_finalised);
  if (mpi_finalised) {
    g_state = PetscState::finalised;  // too late: MPI went away without the callback
    return;
  }
  finalise_owned_petsc();  // also finalises MPI if PETSc initialised it
}

void petsc_environment_locked() {
  switch (g_state) {
    case PetscState::owned:
      return;
    case PetscState::foreign: {
      PetscBool finalised = PETSC_FALSE;
      PetscFinalized(&finalised);
      if (finalised) throw Error("PETSc was finalised by its owner: no TAO solve is possible");
      return;
    }
    case PetscState::finalised:
      throw Error("PETSc was finalised (at MPI_Finalize or exit): no TAO solve is possible");
    case PetscState::uninitialised:
      break;
  }
  PetscBool initialised = PETSC_FALSE;
  PetscInitialized(&initialised);
  if (initialised) {
    g_state = PetscState::foreign;
    return;
  }
  int mpi_initialised = 0, mpi_finalised = 0;
  MPI_Initialized(&mpi_initialised);
  MPI_Finalized(&mpi_finalised);
  if (mpi_finalised) throw Error("MPI was finalised: PETSc (TAO) cannot be initialised");
  // Before PetscInitialize: keep the program's own signal handling (crashes, sanitizers).
  if (PetscOptionsSetValue(nullptr, "-no_signal_handler", nullptr) != 0)
    throw Error("PETSc: could not set -no_signal_handler before PetscInitialize");
  const PetscErrorCode rc = PetscInitializeNoArguments();
  if (rc != 0) throw Error(std::string("PetscInitialize failed with code ") + std::to_string(rc));
  g_state = PetscState::owned;
  if (mpi_initialised) {
    if (MPI_Comm_create_keyval(MPI_COMM_NULL_COPY_FN, finalise_at_mpi_finalize, &g_self_keyval,
                               nullptr) != MPI_SUCCESS ||
        MPI_Comm_set_attr(MPI_COMM_SELF, g_self_keyval, nullptr) != MPI_SUCCESS)
      throw Error("MPI: could not register PETSc finalisation at MPI_Finalize");
  }
  std::atexit(finalise_at_exit);
}

// --- RAII for PETSc objects ---------------------------------------------------------------

struct VecHandle {
  Vec v = nullptr;
  ~VecHandle() { VecDestroy(&v); }
};
struct MatHandle {
  Mat m = nullptr;
  ~MatHandle() { MatDestroy(&m); }
};
struct TaoHandle {
  Tao t = nullptr;
  ~TaoHandle() { TaoDestroy(&t); }
};
// A private options database, pushed as PETSc's default for the solve.
struct OptionsScope {
  PetscOptions db = nullptr;
  bool pushed = false;
  ~OptionsScope() {
    if (pushed) PetscOptionsPop();
    PetscOptionsDestroy(&db);
  }
};
struct ErrorHandlerScope {
  bool pushed = false;
  ~ErrorHandlerScope() {
    if (pushed) PetscPopErrorHandler();
  }
};

// --- The problem as seen from TAO ---------------------------------------------------------

struct SolveContext {
  LeastSquaresProblem* problem = nullptr;
  int n = 0, m = 0;
  bool dense = false;
  Mat jacobian = nullptr;
  // The last evaluation (with Jacobian).
  Eigen::VectorXd x, r;
  JacobianRows rows;
  bool cached = false;
  int evaluations = 0;
  std::exception_ptr error;
  // AIJ: the union pattern (sorted columns per row) and each row entry's slot in it.
  std::vector<PetscInt> pattern_offsets, pattern_cols, slot;
  bool pattern_built = false;
  // History.
  bool record = false;
  std::vector<double> history;

  // Evaluates at X unless the cache holds exactly X.
  void evaluate_at(const PetscScalar* X) {
    if (cached) {
      bool same = true;
      for (int j = 0; j < n && same; ++j) same = (x[j] == X[j]);
      if (same) return;
    }
    for (int j = 0; j < n; ++j) x[j] = X[j];
    cached = false;
    problem->evaluate(x, r, &rows);
    ++evaluations;
    MOGRAS_CHECK(r.size() == m, "solve_tao: evaluate returned " << r.size() << " residuals, "
                                                                << "expected " << m);
    MOGRAS_CHECK(rows.num_rows() == m && rows.num_cols == n,
                 "solve_tao: evaluate returned a " << rows.num_rows() << " x " << rows.num_cols
                                                   << " Jacobian, expected " << m << " x " << n);
    cached = true;
  }

  void evaluate_at(Vec X) {
    const PetscScalar* a = nullptr;
    MOGRAS_PETSC_CALL(VecGetArrayRead(X, &a));
    try {
      evaluate_at(a);
    } catch (...) {
      VecRestoreArrayRead(X, &a);
      throw;
    }
    MOGRAS_PETSC_CALL(VecRestoreArrayRead(X, &a));
  }

  // Slots of every entry of `rows` in the pattern; false if an entry is outside it.
  bool map_to_pattern() {
    slot.resize(rows.cols.size());
    for (int i = 0; i < m; ++i) {
      const PetscInt* b = pattern_cols.data() + pattern_offsets[i];
      const PetscInt* e = pattern_cols.data() + pattern_offsets[i + 1];
      for (int k = rows.offsets[i]; k < rows.offsets[i + 1]; ++k) {
        const PetscInt* p = std::lower_bound(b, e, static_cast<PetscInt>(rows.cols[k]));
        if (p == e || *p != rows.cols[k]) return false;
        slot[k] = p - pattern_cols.data();
      }
    }
    return true;
  }

  // Grows the pattern to the union with the current rows and re-preallocates the matrix.
  void grow_pattern() {
    std::vector<PetscInt> offsets(m + 1, 0), cols;
    cols.reserve(pattern_cols.size() + rows.cols.size());
    std::vector<PetscInt> row;
    for (int i = 0; i < m; ++i) {
      row.clear();
      if (pattern_built)
        row.insert(row.end(), pattern_cols.begin() + pattern_offsets[i],
                   pattern_cols.begin() + pattern_offsets[i + 1]);
      for (int k = rows.offsets[i]; k < rows.offsets[i + 1]; ++k) {
        MOGRAS_CHECK(rows.cols[k] >= 0 && rows.cols[k] < n,
                     "solve_tao: Jacobian column " << rows.cols[k] << " out of range in row " << i);
        row.push_back(rows.cols[k]);
      }
      std::sort(row.begin(), row.end());
      row.erase(std::unique(row.begin(), row.end()), row.end());
      cols.insert(cols.end(), row.begin(), row.end());
      offsets[i + 1] = static_cast<PetscInt>(cols.size());
    }
    pattern_offsets = std::move(offsets);
    pattern_cols = std::move(cols);
    pattern_built = true;
    // Values NULL: the pattern is inserted as zeros and the matrix assembled.
    MOGRAS_PETSC_CALL(MatSeqAIJSetPreallocationCSR(jacobian, pattern_offsets.data(),
                                                   pattern_cols.data(), nullptr));
  }

  // Writes the cached Jacobian rows into the PETSc matrix.
  void fill_jacobian() {
    if (dense) {
      PetscScalar* a = nullptr;
      PetscInt lda = 0;
      MOGRAS_PETSC_CALL(MatDenseGetLDA(jacobian, &lda));
      MOGRAS_PETSC_CALL(MatDenseGetArray(jacobian, &a));
      for (int j = 0; j < n; ++j) std::fill(a + j * lda, a + j * lda + m, 0.0);
      for (int i = 0; i < m; ++i)
        for (int k = rows.offsets[i]; k < rows.offsets[i + 1]; ++k)
          a[static_cast<std::ptrdiff_t>(rows.cols[k]) * lda + i] += rows.values[k];
      MOGRAS_PETSC_CALL(MatDenseRestoreArray(jacobian, &a));
      return;
    }
    if (!pattern_built || !map_to_pattern()) {
      grow_pattern();
      MOGRAS_CHECK(map_to_pattern(), "solve_tao: Jacobian pattern inconsistent");
    }
    PetscScalar* a = nullptr;
    MOGRAS_PETSC_CALL(MatSeqAIJGetArray(jacobian, &a));
    std::fill(a, a + pattern_cols.size(), 0.0);
    for (std::size_t k = 0; k < rows.values.size(); ++k) a[slot[k]] += rows.values[k];
    MOGRAS_PETSC_CALL(MatSeqAIJRestoreArray(jacobian, &a));
  }
};

// C callbacks: no exception crosses them.
PetscErrorCode residual_callback(Tao, Vec X, Vec F, void* ctx) {
  auto* c = static_cast<SolveContext*>(ctx);
  try {
    c->evaluate_at(X);
    PetscScalar* f = nullptr;
    MOGRAS_PETSC_CALL(VecGetArray(F, &f));
    for (int i = 0; i < c->m; ++i) f[i] = c->r[i];
    MOGRAS_PETSC_CALL(VecRestoreArray(F, &f));
  } catch (...) {
    if (!c->error) c->error = std::current_exception();
    return PETSC_ERR_USER;
  }
  return 0;
}

PetscErrorCode jacobian_callback(Tao, Vec X, Mat, Mat, void* ctx) {
  auto* c = static_cast<SolveContext*>(ctx);
  try {
    c->evaluate_at(X);
    c->fill_jacobian();
  } catch (...) {
    if (!c->error) c->error = std::current_exception();
    return PETSC_ERR_USER;
  }
  return 0;
}

PetscErrorCode monitor_callback(Tao tao, void* ctx) {
  auto* c = static_cast<SolveContext*>(ctx);
  try {
    PetscInt its = 0;
    MOGRAS_PETSC_CALL(TaoGetIterationNumber(tao, &its));
    if (its == 0) return 0;  // the start (recorded by solve_tao)
    Vec X = nullptr;
    MOGRAS_PETSC_CALL(TaoGetSolution(tao, &X));
    c->evaluate_at(X);
    c->history.push_back(half_squared_norm(c->r));
  } catch (...) {
    if (!c->error) c->error = std::current_exception();
    return PETSC_ERR_USER;
  }
  return 0;
}

LmTermination termination_of(TaoConvergedReason reason) {
  switch (reason) {
    case TAO_CONVERGED_GATOL:
    case TAO_CONVERGED_GRTOL:
    case TAO_CONVERGED_GTTOL:
      return LmTermination::gradient;
    case TAO_CONVERGED_STEPTOL:
      return LmTermination::step;
    case TAO_CONVERGED_MINF:
      return LmTermination::absolute_cost;
    case TAO_DIVERGED_MAXITS:
    case TAO_DIVERGED_MAXFCN:
    case TAO_CONTINUE_ITERATING:
      return LmTermination::max_iterations;
    default:
      return LmTermination::damping;
  }
}

void create_vec(int size, VecHandle& h) {
  MOGRAS_PETSC_CALL(VecCreateSeq(PETSC_COMM_SELF, size, &h.v));
}

void copy_to_vec(const Eigen::VectorXd& src, Vec dst) {
  PetscScalar* a = nullptr;
  MOGRAS_PETSC_CALL(VecGetArray(dst, &a));
  for (Eigen::Index i = 0; i < src.size(); ++i) a[i] = src[i];
  MOGRAS_PETSC_CALL(VecRestoreArray(dst, &a));
}

double finite_or(double v, double replacement) {
  return std::isfinite(v) ? v : replacement;
}

// Options with the solver's prefix that no PETSc object read (a misspelt key): one warning per
// option name and process.
void warn_unused_options(PetscOptions db, const std::string& prefix) {
  static std::set<std::string> warned;
  PetscInt count = 0;
  char **names = nullptr, **values = nullptr;
  MOGRAS_PETSC_CALL(PetscOptionsLeftGet(db, &count, &names, &values));
  for (PetscInt i = 0; i < count; ++i) {
    const std::string name = names[i] ? names[i] : "";
    if (name.rfind(prefix, 0) != 0 || !warned.insert(name).second) continue;
    log::warn("PETSc option -", name, " (TAO solver, prefix ", prefix,
              ") was not used by any PETSc object");
  }
  MOGRAS_PETSC_CALL(PetscOptionsLeftRestore(db, &count, &names, &values));
}

LmResult solve_tao_locked(LeastSquaresProblem& problem, const Eigen::VectorXd& x0,
                          const TaoOptions& options, TaoReport* report) {
  Stopwatch clock;
  petsc_environment_locked();
  ErrorHandlerScope handler;
  MOGRAS_PETSC_CALL(PetscPushErrorHandler(capture_error, nullptr));
  handler.pushed = true;
  g_error = {};

  const int n = problem.num_parameters(), m = problem.num_residuals();
  MOGRAS_CHECK(x0.size() == n, "solve_tao: start point has the wrong size");
  MOGRAS_CHECK(n > 0 && m > 0,
               "solve_tao: empty problem (" << n << " parameters, " << m << " residuals)");
  Eigen::VectorXd lower, upper;
  problem.bounds(lower, upper);
  MOGRAS_CHECK(lower.size() == n && upper.size() == n, "solve_tao: bounds of wrong size");

  SolveContext ctx;
  ctx.problem = &problem;
  ctx.n = n;
  ctx.m = m;
  ctx.dense = options.dense_jacobian;
  ctx.record = options.record_history;
  ctx.x.resize(n);
  const Eigen::VectorXd start = x0.cwiseMax(lower).cwiseMin(upper);
  if (options.regularization == TaoRegularization::lm &&
      (lower.array().isFinite().any() || upper.array().isFinite().any()))
    throw ConfigError(
        "TAO regularization \"lm\" uses a unit line search that leaves the bounds: use "
        "\"l2prox\" or \"l2pure\" for a bounded problem");

  // Options: TaoOptions as defaults, then the configured string, then PETSC_OPTIONS.
  OptionsScope db;
  MOGRAS_PETSC_CALL(PetscOptionsCreate(&db.db));
  const std::string reg_key =
      std::string("-") + options.options_prefix + "tao_brgn_regularization_type";
  MOGRAS_PETSC_CALL(
      PetscOptionsSetValue(db.db, reg_key.c_str(), to_string(options.regularization)));
  MOGRAS_PETSC_CALL(PetscOptionsInsertString(db.db, options.petsc_options.c_str()));
  if (const char* env = std::getenv("PETSC_OPTIONS"))
    MOGRAS_PETSC_CALL(PetscOptionsInsertString(db.db, env));
  MOGRAS_PETSC_CALL(PetscOptionsPush(db.db));
  db.pushed = true;

  VecHandle X, F, XL, XU;
  create_vec(n, X);
  create_vec(m, F);
  create_vec(n, XL);
  create_vec(n, XU);
  copy_to_vec(start, X.v);
  Eigen::VectorXd lo(n), hi(n);
  for (int j = 0; j < n; ++j) {
    lo[j] = finite_or(lower[j], PETSC_NINFINITY);
    hi[j] = finite_or(upper[j], PETSC_INFINITY);
  }
  copy_to_vec(lo, XL.v);
  copy_to_vec(hi, XU.v);

  MatHandle J;
  if (ctx.dense) {
    MOGRAS_PETSC_CALL(MatCreateSeqDense(PETSC_COMM_SELF, m, n, nullptr, &J.m));
  } else {
    MOGRAS_PETSC_CALL(MatCreate(PETSC_COMM_SELF, &J.m));
    MOGRAS_PETSC_CALL(MatSetSizes(J.m, m, n, m, n));
    MOGRAS_PETSC_CALL(MatSetType(J.m, MATSEQAIJ));
  }
  ctx.jacobian = J.m;

  // The start: evaluated once (initial cost, the first Jacobian pattern).
  LmResult result;
  ctx.evaluate_at(start.data());
  ctx.fill_jacobian();
  if (ctx.dense) {
    MOGRAS_PETSC_CALL(MatAssemblyBegin(J.m, MAT_FINAL_ASSEMBLY));
    MOGRAS_PETSC_CALL(MatAssemblyEnd(J.m, MAT_FINAL_ASSEMBLY));
  }
  result.initial_cost = half_squared_norm(ctx.r);
  if (ctx.record) {
    ctx.history.reserve(options.max_iterations + 1);
    ctx.history.push_back(result.initial_cost);
  }

  TaoHandle tao;
  MOGRAS_PETSC_CALL(TaoCreate(PETSC_COMM_SELF, &tao.t));
  MOGRAS_PETSC_CALL(TaoSetType(tao.t, TAOBRGN));
  MOGRAS_PETSC_CALL(TaoSetOptionsPrefix(tao.t, options.options_prefix.c_str()));
  MOGRAS_PETSC_CALL(TaoSetSolution(tao.t, X.v));
  MOGRAS_PETSC_CALL(TaoSetResidualRoutine(tao.t, F.v, residual_callback, &ctx));
  MOGRAS_PETSC_CALL(TaoSetJacobianResidualRoutine(tao.t, J.m, J.m, jacobian_callback, &ctx));
  MOGRAS_PETSC_CALL(TaoSetVariableBounds(tao.t, XL.v, XU.v));
  MOGRAS_PETSC_CALL(TaoSetTolerances(tao.t, options.gatol, options.grtol, options.gttol));
  MOGRAS_PETSC_CALL(TaoSetMaximumIterations(tao.t, options.max_iterations));
  MOGRAS_PETSC_CALL(TaoSetMaximumFunctionEvaluations(tao.t, options.max_evaluations));
  MOGRAS_PETSC_CALL(TaoSetFunctionLowerBound(tao.t, options.absolute_cost));
  MOGRAS_PETSC_CALL(TaoBRGNSetRegularizerWeight(tao.t, options.regularization_weight));
  Tao sub = nullptr;
  MOGRAS_PETSC_CALL(TaoBRGNGetSubsolver(tao.t, &sub));
  // BRGN names its subsolver "tao_brgn_subsolver_" without the parent's prefix.
  const std::string sub_prefix = options.options_prefix + "tao_brgn_subsolver_";
  MOGRAS_PETSC_CALL(TaoSetOptionsPrefix(sub, sub_prefix.c_str()));
  MOGRAS_PETSC_CALL(TaoSetFromOptions(tao.t));
  // BRGN propagates tolerances and limits to its subsolver at setup, but not these.
  MOGRAS_PETSC_CALL(TaoSetFunctionLowerBound(sub, options.absolute_cost));
  if (ctx.record) MOGRAS_PETSC_CALL(TaoSetMonitor(sub, monitor_callback, &ctx, nullptr));

  const PetscErrorCode rc = TaoSolve(tao.t);
  if (ctx.error) std::rethrow_exception(ctx.error);
  if (rc != 0) throw_petsc_error(rc, "TaoSolve");

  warn_unused_options(db.db, options.options_prefix);

  TaoConvergedReason reason = TAO_CONTINUE_ITERATING;
  PetscInt its = 0, ksp_its = 0;
  PetscReal f = 0, gnorm = 0, cnorm = 0, xdiff = 0;
  MOGRAS_PETSC_CALL(TaoGetSolutionStatus(tao.t, &its, &f, &gnorm, &cnorm, &xdiff, &reason));
  MOGRAS_PETSC_CALL(TaoGetLinearSolveIterations(tao.t, &ksp_its));
  Vec solution = nullptr;
  MOGRAS_PETSC_CALL(TaoGetSolution(tao.t, &solution));
  ctx.evaluate_at(solution);
  // BNLS keeps its iterates feasible; a unit line search (regularization "lm", or one chosen
  // through the options) need not: the result is projected back into the bounds.
  const Eigen::VectorXd projected = ctx.x.cwiseMax(lower).cwiseMin(upper);
  const bool clamped = projected != ctx.x;
  if (clamped) ctx.evaluate_at(projected.data());

  result.x = ctx.x;
  result.cost = half_squared_norm(ctx.r);
  result.iterations = static_cast<int>(its);
  result.accepted = static_cast<int>(its);
  result.evaluations = ctx.evaluations;
  result.termination = termination_of(reason);
  result.cost_history = std::move(ctx.history);
  if (report) {
    report->reason = TaoConvergedReasons[reason];
    report->linear_iterations = static_cast<int>(ksp_its);
    report->gradient_norm = gnorm;
    report->projected = clamped;
  }
  result.seconds = clock.seconds();
  return result;
}

}  // namespace

void petsc_environment() {
  std::lock_guard lock(petsc_mutex());
  petsc_environment_locked();
}

bool petsc_owned_by_mogras() {
  std::lock_guard lock(petsc_mutex());
  return g_state == PetscState::owned;
}

LmResult solve_tao(LeastSquaresProblem& problem, const Eigen::VectorXd& x0,
                   const TaoOptions& options, TaoReport* report) {
  std::lock_guard lock(petsc_mutex());
  return solve_tao_locked(problem, x0, options, report);
}

std::vector<LmResult> solve_tao_batch(std::span<LeastSquaresProblem* const> problems,
                                      const TaoOptions& options) {
  std::vector<LmResult> results(problems.size());
  std::exception_ptr first;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    try {
      results[i] = solve_tao(*problems[i], problems[i]->initial_point(), options);
    } catch (...) {
      if (!first) first = std::current_exception();
    }
  }
  if (first) std::rethrow_exception(first);
  return results;
}

}  // namespace mogras::grasp
