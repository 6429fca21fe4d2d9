#pragma once
// Generic bounded nonlinear least squares: minimise 1/2 sum_i r_i(x)^2 subject to
// lower <= x <= upper over x in R^n, m residuals, m and n fixed for the life of a problem.
// Every backend (levenberg_marquardt.hpp, tao_solver.hpp) talks to a problem only through
// this interface; the Jacobian is returned as sparse rows (JacobianRows).
// Details: docs/grasp.md; the rules in full at the top of grasp/least_squares.cpp.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace mogras::grasp {

/// A sparse m x n Jacobian in CSR form, filled row by row: begin(n), then for each row
/// add(col, value)... and end_row(). Storage is kept between refills (no allocation once
/// warm).
struct JacobianRows {
  int num_cols = 0;
  std::vector<std::int32_t> offsets{0};  ///< rows + 1
  std::vector<std::int32_t> cols;
  std::vector<double> values;

  int num_rows() const { return static_cast<int>(offsets.size()) - 1; }
  void begin(int n) {
    num_cols = n;
    offsets.resize(1);
    offsets[0] = 0;
    cols.clear();
    values.clear();
  }
  void add(int col, double value) {
    cols.push_back(col);
    values.push_back(value);
  }
  void end_row() { offsets.push_back(static_cast<std::int32_t>(cols.size())); }
  /// A row with no entries.
  void empty_row() { end_row(); }

  /// The dense (rows, num_cols) matrix (duplicate columns in a row are summed).
  Eigen::MatrixXd dense() const;
  /// J^T J (upper triangle filled, lower left untouched unless `full`) and J^T r, accumulated
  /// row by row from the sparse rows. jtj must be n x n, jtr n.
  void normal_equations(const Eigen::VectorXd& r, Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr,
                        bool full = false) const;
};

class LeastSquaresProblem {
 public:
  virtual ~LeastSquaresProblem() = default;
  virtual int num_parameters() const = 0;  ///< n
  virtual int num_residuals() const = 0;   ///< m
  /// The start point (n values, inside the bounds).
  virtual Eigen::VectorXd initial_point() const = 0;
  /// Box bounds, n values each; default: unbounded.
  virtual void bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const;
  /// residuals (resized to m) at x; the Jacobian too when jacobian != nullptr.
  virtual void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& residuals,
                        JacobianRows* jacobian) = 0;
};

/// 1/2 |r|^2.
inline double half_squared_norm(const Eigen::VectorXd& r) {
  return 0.5 * r.squaredNorm();
}

/// Central finite-difference Jacobian of problem at x (step h per component), dense (m, n);
/// for tests.
Eigen::MatrixXd finite_difference_jacobian(LeastSquaresProblem& problem, const Eigen::VectorXd& x,
                                           double h = 1e-6);

}  // namespace mogras::grasp
