mogras_module(mogras_parallel
  SOURCES comm.cpp partition.cpp progress.cpp work_queue.cpp
  DEPS mogras_base)
target_link_libraries(mogras_parallel PRIVATE MPI::MPI_CXX)
