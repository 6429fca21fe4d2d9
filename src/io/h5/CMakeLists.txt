mogras_module(mogras_h5
  SOURCES
  DEPS mogras_base mogras_parallel)
target_link_libraries(mogras_h5 PUBLIC mogras_hdf5)
