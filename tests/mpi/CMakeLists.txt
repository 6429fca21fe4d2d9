
mogras_mpi_test(test_comm SOURCES test_comm.cpp LIBS mogras_parallel RANKS 1 2 3)
