mogras_module(mogras_grasp
  SOURCES least_squares.cpp levenberg_marquardt.cpp
  DEPS mogras_base mogras_geometry mogras_body OpenMP::OpenMP_CXX)
