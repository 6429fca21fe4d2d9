mogras_module(mogras_h5
  SOURCES error.cpp handle.cpp types.cpp object.cpp group.cpp file.cpp attribute.cpp dataset.cpp
          write.cpp read.cpp
  DEPS mogras_base mogras_parallel)
target_link_libraries(mogras_h5 PUBLIC mogras_hdf5)
