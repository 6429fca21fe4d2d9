// TAO under mogras' MPI environment (tests/support/mpi_main.cpp initialises MPI before any
// solve): PETSc joins the existing MPI, each rank solves on PETSC_COMM_SELF, and PETSc is
// finalised inside MPI_Finalize (checked by an exit handler that runs after main returned).
#include <gtest/gtest.h>
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <petscsys.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "mogras/grasp/tao_solver.hpp"
#include "mogras/parallel/comm.hpp"

using namespace mogras;
using namespace mogras::grasp;

namespace {

// r_i = x_i - (rank + i): optimum x_i = rank + i, cost 0.
class Shifted : public LeastSquaresProblem {
 public:
  explicit Shifted(int rank) : rank_(rank) {}
  int num_parameters() const override { return 4; }
  int num_residuals() const override { return 4; }
  Eigen::VectorXd initial_point() const override { return Eigen::VectorXd::Zero(4); }
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, JacobianRows* J) override {
    r.resize(4);
    if (J) J->begin(4);
    for (int i = 0; i < 4; ++i) {
      r[i] = std::sinh(x[i] - (rank_ + i));
      if (J) {
        J->add(i, std::cosh(x[i] - (rank_ + i)));
        J->end_row();
      }
    }
  }

 private:
  int rank_;
};

void check_petsc_finalised() {
  PetscBool finalised = PETSC_FALSE;
  PetscFinalized(&finalised);
  if (!finalised) {
    std::fprintf(stderr, "test_tao_mpi: PETSc was not finalised at MPI_Finalize\n");
    _exit(3);
  }
}

TEST(TaoMpi, SolvesOnEveryRankAndFinalisesAtMpiFinalize) {
  const auto comm = parallel::Comm::world();
  std::atexit(check_petsc_finalised);  // before the first solve: runs after mogras' handler
  Shifted p(comm.rank());
  TaoOptions o;
  o.gatol = 1e-12;
  o.regularization_weight = 1e-12;
  const LmResult r = solve_tao(p, p.initial_point(), o);
  EXPECT_TRUE(petsc_owned_by_mogras());
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.x[i], comm.rank() + i, 1e-9);
  // Ranks solve independently (PETSC_COMM_SELF): a different number of solves per rank.
  for (int k = 0; k < comm.rank(); ++k) EXPECT_LT(solve_tao(p, p.initial_point(), o).cost, 1e-20);
  comm.barrier();
}

}  // namespace
