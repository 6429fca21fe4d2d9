mogras_module(mogras_grasp
  SOURCES least_squares.cpp levenberg_marquardt.cpp pose_parameters.cpp grasp_template.cpp
          grasp_body.cpp grasp_problem.cpp
          tao_solver.cpp solver_backend.cpp
          grasp_synthesis.cpp
  DEPS mogras_base mogras_geometry mogras_body OpenMP::OpenMP_CXX PkgConfig::PETSC MPI::MPI_C)
target_link_libraries(mogras_grasp PUBLIC mogras_eval)
