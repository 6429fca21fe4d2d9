# Runs the deliberately failing tests/mpi/failure_report_selftest.cpp under mpirun -n 2 and
# checks what a failure on rank 1 looks like:
#   cmake -DMPIEXEC=... -DMPIEXEC_FLAGS="a,b" -DBINARY=... -P check_failure_report.cmake
string(REPLACE "," ";" flags "${MPIEXEC_FLAGS}")
execute_process(COMMAND ${MPIEXEC} -n 2 ${flags} ${BINARY} --gtest_color=no
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc TIMEOUT 120)
set(all "${out}\n${err}")
set(problems "")
if(rc EQUAL 0)
  string(APPEND problems "exit status 0 although tests failed\n")
endif()
if(rc MATCHES "[a-z]")
  string(APPEND problems "did not finish: ${rc}\n")
endif()
foreach(required
    # rank 1's failed assertion and test, with its rank
    "\\[rank 1\\] [^\n]*failure_report_selftest.cpp:[0-9]+: Failure"
    "\\[rank 1\\] [^\n]*deliberate failure on rank one"
    "\\[rank 1\\] \\[  FAILED  \\] FailureReport.FailsOnRankOneOnly"
    # rank 0's own listing shows its part of that test as passed
    "\\[       OK \\] FailureReport.FailsOnRankOneOnly"
    # the agreement: both ranks fail and name rank 1
    "\\[rank 1\\] [^\n]*comm.rank\\(\\) != 1 is false on rank 1\n"
    "\\[  FAILED  \\] FailureReport.AgreementStopsEveryRank"
    "comm.rank\\(\\) != 1 is false on rank 1 \\(true here\\); every rank stops this test"
    # both ranks then run the last test together
    "\\[       OK \\] FailureReport.RanksStillInStep"
    "\\[  FAILED  \\] on rank\\(s\\) 0 1 of 2")
  if(NOT all MATCHES "${required}")
    string(APPEND problems "missing: ${required}\n")
  endif()
endforeach()
foreach(forbidden "continued past a failed agreement" "\\[rank 0\\]"
        "\\[rank 1\\] [^\n]*RanksStillInStep")
  if(all MATCHES "${forbidden}")
    string(APPEND problems "present: ${forbidden}\n")
  endif()
endforeach()
if(problems)
  message(FATAL_ERROR "${problems}--- output of ${BINARY} (exit ${rc}):\n${all}")
endif()
message(STATUS "failure report as expected (exit ${rc})")
