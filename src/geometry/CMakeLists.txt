mogras_module(mogras_geometry
  SOURCES mesh.cpp
  DEPS mogras_base OpenMP::OpenMP_CXX)
