#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mogras/grasp/levenberg_marquardt.hpp"

using namespace mogras;
using namespace mogras::grasp;

namespace {

// Generalised Rosenbrock: r_{2i} = 10 (x_{2i+1} - x_{2i}^2), r_{2i+1} = 1 - x_{2i}; optimum
// x = 1, cost 0. Optional box bounds.
class Rosenbrock : public LeastSquaresProblem {
 public:
  explicit Rosenbrock(int pairs, double upper = std::numeric_limits<double>::infinity())
      : pairs_(pairs), upper_(upper) {}
  int num_parameters() const override { return 2 * pairs_; }
  int num_residuals() const override { return 2 * pairs_; }
  Eigen::VectorXd initial_point() const override {
    Eigen::VectorXd x(2 * pairs_);
    for (int i = 0; i < pairs_; ++i) {
      x[2 * i] = -1.2;
      x[2 * i + 1] = std::min(1.0, upper_);
    }
    return x;
  }
  void bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override {
    lower = Eigen::VectorXd::Constant(2 * pairs_, -std::numeric_limits<double>::infinity());
    upper = Eigen::VectorXd::Constant(2 * pairs_, std::numeric_limits<double>::infinity());
    for (int i = 0; i < pairs_; ++i) upper[2 * i + 1] = upper_;
  }
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, JacobianRows* J) override {
    r.resize(2 * pairs_);
    if (J) J->begin(2 * pairs_);
    for (int i = 0; i < pairs_; ++i) {
      const double a = x[2 * i], b = x[2 * i + 1];
      r[2 * i] = 10 * (b - a * a);
      r[2 * i + 1] = 1 - a;
      if (J) {
        J->add(2 * i, -20 * a);
        J->add(2 * i + 1, 10);
        J->end_row();
        J->add(2 * i, -1);
        J->end_row();
      }
    }
  }

 private:
  int pairs_;
  double upper_;
};

TEST(LevenbergMarquardt, RosenbrockOptimum) {
  Rosenbrock problem(3);
  LmOptions options;
  options.max_iterations = 200;
  const LmResult result = solve_lm(problem, options);
  EXPECT_LT(result.cost, 1e-16);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(result.x[j], 1.0, 1e-7);
  EXPECT_GT(result.accepted, 5);
  // The history is monotone (only accepted steps change the cost).
  for (std::size_t k = 1; k < result.cost_history.size(); ++k)
    EXPECT_LE(result.cost_history[k], result.cost_history[k - 1]);
  EXPECT_EQ(result.cost_history.front(), result.initial_cost);
  EXPECT_EQ(result.cost_history.back(), result.cost);
  EXPECT_EQ(int(result.cost_history.size()), result.iterations + 1);
}

TEST(LevenbergMarquardt, BoundedOptimumOnTheBound) {
  // With x_odd <= 0.5 (x_even unbounded) the optimum of each pair is on the bound b = 0.5: minimise
  // 100 (0.5 - a^2)^2 + (1 - a)^2 over a; stationary: -400 a (0.5 - a^2) - 2 (1 - a) = 0.
  Rosenbrock problem(2, 0.5);
  LmOptions options;
  options.max_iterations = 200;
  const LmResult result = solve_lm(problem, options);
  const double a = result.x[0];
  EXPECT_NEAR(-400 * a * (0.5 - a * a) - 2 * (1 - a), 0.0, 1e-4);
  EXPECT_NEAR(a, 0.7085, 1e-3);  // root of the stationarity condition
  EXPECT_DOUBLE_EQ(result.x[1], 0.5);
  EXPECT_DOUBLE_EQ(result.x[3], 0.5);
  EXPECT_NE(result.termination, LmTermination::max_iterations);
}

TEST(LevenbergMarquardt, SparseAndDenseNormalEquationsAgree) {
  Rosenbrock problem(4);
  JacobianRows J;
  Eigen::VectorXd r, x = Eigen::VectorXd::LinSpaced(8, -1, 2);
  problem.evaluate(x, r, &J);
  Eigen::MatrixXd jtj(8, 8);
  Eigen::VectorXd jtr(8);
  J.normal_equations(r, jtj, jtr, true);
  const Eigen::MatrixXd D = J.dense();
  EXPECT_LT((jtj - D.transpose() * D).norm(), 1e-12);
  EXPECT_LT((jtr - D.transpose() * r).norm(), 1e-12);
  EXPECT_LT((finite_difference_jacobian(problem, x) - D).norm(), 1e-6);

  LmOptions sparse, dense;
  dense.dense_normal_equations = true;
  const LmResult a = solve_lm(problem, sparse), b = solve_lm(problem, dense);
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_LT((a.x - b.x).norm(), 1e-9);
}

TEST(LevenbergMarquardt, BatchIndependentOfThreads) {
  std::vector<Rosenbrock> problems;
  for (int i = 0; i < 6; ++i) problems.emplace_back(i + 1);
  std::vector<LeastSquaresProblem*> ptrs;
  for (auto& p : problems) ptrs.push_back(&p);
  const auto one = solve_lm_batch(ptrs, {}, 1), two = solve_lm_batch(ptrs, {}, 2);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(one[i].iterations, two[i].iterations);
    EXPECT_TRUE(one[i].x == two[i].x);
    EXPECT_EQ(one[i].cost, two[i].cost);
  }
}

}  // namespace
