#include "mogras/grasp/least_squares.hpp"

#include <limits>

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
