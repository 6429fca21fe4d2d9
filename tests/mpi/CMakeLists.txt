mogras_mpi_test(test_comm SOURCES test_comm.cpp LIBS mogras_parallel RANKS 1 2 3)
mogras_mpi_test(test_redistribute SOURCES test_redistribute.cpp LIBS mogras_dataset RANKS 1 2 3)
mogras_mpi_test(test_h5 SOURCES test_h5.cpp LIBS mogras_h5 RANKS 1 2 3)
mogras_mpi_test(test_output SOURCES test_output.cpp test_output_path.cpp LIBS mogras_dataset RANKS 1 2 3)
mogras_mpi_test(test_statistics SOURCES test_statistics.cpp LIBS mogras_dataset RANKS 1 2 3)
mogras_mpi_test(test_predictions SOURCES test_predictions.cpp LIBS mogras_dataset RANKS 1 2 3)
mogras_mpi_test(test_checkpoint SOURCES test_checkpoint.cpp LIBS mogras_dataset RANKS 1 2 3)

# The MPI test main itself: a binary of deliberately failing tests, run under mpirun -n 2 by a
# script that checks the exit status and that rank 1's failures are printed with its rank.
add_executable(mpi_failure_report_selftest failure_report_selftest.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/../support/mpi_main.cpp)
target_link_libraries(mpi_failure_report_selftest PRIVATE mogras_parallel mogras_test_support
                      mogras_options GTest::gtest)
string(REPLACE ";" "," _mpi_flags "${MOGRAS_MPIEXEC_PREFLAGS}")
add_test(NAME mpi_failure_report
         COMMAND ${CMAKE_COMMAND} -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DMPIEXEC_FLAGS=${_mpi_flags}
                 -DBINARY=$<TARGET_FILE:mpi_failure_report_selftest>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_failure_report.cmake
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(mpi_failure_report PROPERTIES LABELS mpi TIMEOUT 150 PROCESSORS 2
                     ENVIRONMENT "OMP_NUM_THREADS=1")
