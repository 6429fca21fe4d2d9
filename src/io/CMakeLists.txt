mogras_module(mogras_io
  SOURCES ply.cpp obj.cpp mesh_io.cpp npy.cpp npz.cpp bvh.cpp
  DEPS mogras_base mogras_geometry)
target_link_libraries(mogras_io PRIVATE ZLIB::ZLIB)
