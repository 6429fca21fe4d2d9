#include "mogras/grasp/least_squares.hpp"

#include <limits>

// The rules in full (moved here from mogras/grasp/least_squares.hpp; docs/ has the
// user-facing description).
//
// Generic bounded nonlinear least squares: minimise
//   cost(x) = 1/2 sum_i r_i(x)^2   subject to   lower <= x <= upper (componentwise)
// over x in R^n with m residuals, m and n fixed for the life of a problem. Every solver
// backend (the Levenberg-Marquardt solver of levenberg_marquardt.hpp; a PETSc TAO backend,
// TAOBRGN) talks to a problem only through this interface.
//
// Rules:
// - evaluate() returns all m residuals; rows that are inactive at x (a hinge below its
//   threshold) are present with value 0 and no Jacobian entries.
// - The Jacobian is returned as compressed sparse rows (JacobianRows): row i lists the
//   columns of d r_i / d x that may be non-zero, each column at most once, in any order.
//   Columns not listed are zero. The sparsity may change from one x to the next (hinges
//   switch on and off): a backend that needs a fixed pattern must take the union itself or
//   rebuild its matrix.
// - evaluate() is not const: a problem owns its workspace (no allocation once warm) and is
//   used by one thread at a time. A batch solves distinct problem objects in parallel.
// - bounds(): -inf / +inf for unbounded components. The start point returned by
//   initial_point() lies inside the bounds.
// - Residuals and Jacobians are deterministic functions of x (no hidden state that changes
//   results between calls), so results are identical for any thread count.

namespace mogras::grasp {

Eigen::MatrixXd JacobianRows::dense() const {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(num_rows(), num_cols);
  for (int i = 0; i < num_rows(); ++i)
    for (int k = offsets[i]; k < offsets[i + 1]; ++k) J(i, cols[k]) += values[k];
  return J;
}

void JacobianRows::normal_equations(const Eigen::VectorXd& r, Eigen::MatrixXd& jtj,
                                    Eigen::VectorXd& jtr, bool full) const {
  jtj.setZero();
  jtr.setZero();
  const int rows = num_rows();
  for (int i = 0; i < rows; ++i) {
    const int b = offsets[i], e = offsets[i + 1];
    if (b == e) continue;
    const double ri = r[i];
    for (int p = b; p < e; ++p) {
      const int cp = cols[p];
      const double vp = values[p];
      jtr[cp] += vp * ri;
      for (int q = b; q < e; ++q) {
        const int cq = cols[q];
        // Upper triangle only (row index <= column index).
        if (cp <= cq) jtj(cp, cq) += vp * values[q];
      }
    }
  }
  if (full) jtj.triangularView<Eigen::StrictlyLower>() = jtj.transpose();
}

void LeastSquaresProblem::bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  const double inf = std::numeric_limits<double>::infinity();
  lower = Eigen::VectorXd::Constant(num_parameters(), -inf);
  upper = Eigen::VectorXd::Constant(num_parameters(), inf);
}

Eigen::MatrixXd finite_difference_jacobian(LeastSquaresProblem& problem, const Eigen::VectorXd& x,
                                           double h) {
  const int n = problem.num_parameters(), m = problem.num_residuals();
  Eigen::MatrixXd J(m, n);
  Eigen::VectorXd xp = x, rp, rm;
  for (int j = 0; j < n; ++j) {
    xp[j] = x[j] + h;
    problem.evaluate(xp, rp, nullptr);
    xp[j] = x[j] - h;
    problem.evaluate(xp, rm, nullptr);
    xp[j] = x[j];
    J.col(j) = (rp - rm) / (2 * h);
  }
  return J;
}

}  // namespace mogras::grasp
