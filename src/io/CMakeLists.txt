mogras_module(mogras_io
  SOURCES ply.cpp obj.cpp mesh_io.cpp
  DEPS mogras_base mogras_geometry)
