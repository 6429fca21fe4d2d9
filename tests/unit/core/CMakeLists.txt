mogras_unit_test(test_core SOURCES test_rng.cpp test_error.cpp test_parallel_for.cpp
                 test_angles_options.cpp test_file_read.cpp test_base64.cpp
                 LIBS mogras_base OpenMP::OpenMP_CXX)
