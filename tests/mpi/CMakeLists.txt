
mogras_mpi_test(test_comm SOURCES test_comm.cpp LIBS mogras_parallel RANKS 1 2 3)
mogras_mpi_test(test_redistribute SOURCES test_redistribute.cpp LIBS mogras_dataset RANKS 1 2 3)
mogras_mpi_test(test_h5 SOURCES test_h5.cpp LIBS mogras_h5 RANKS 1 2 3)
mogras_mpi_test(test_output SOURCES test_output.cpp LIBS mogras_dataset RANKS 1 2 3)
