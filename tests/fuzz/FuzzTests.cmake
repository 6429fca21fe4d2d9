# ctest tests of the fuzz targets, included by tests/CMakeLists.txt. The targets are their own
# clang project (tests/fuzz/CMakeLists.txt): fuzz.build configures and builds it once into
# build/fuzz (a fixture), then fuzz.<format> runs one target for MOGRAS_FUZZ_SECONDS on a copy
# of its seed corpus (tests/fuzz/run_fuzz.sh; docs/robustness.md, "Fuzzing"). Registered only
# when clang++ links a libFuzzer program (Debian: clang, libclang-rt-14-dev, libfuzzer-14-dev).
option(MOGRAS_FUZZ "Register the fuzz tests (fuzz.*) when clang++ with libFuzzer is found" ON)
set(MOGRAS_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzz.<format> test fuzzes its reader")
if(NOT MOGRAS_FUZZ)
  return()
endif()

find_program(MOGRAS_FUZZ_CXX NAMES clang++ clang++-14 DOC "clang++ for the fuzz targets")
find_program(MOGRAS_FUZZ_CC NAMES clang clang-14 DOC "clang for the fuzz targets")
if(MOGRAS_FUZZ_CXX AND MOGRAS_FUZZ_CC AND NOT MOGRAS_FUZZ_WORKS_WITH STREQUAL MOGRAS_FUZZ_CXX)
  set(_probe_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz-probe)
  file(WRITE ${_probe_dir}/probe.cpp
       "#include <cstddef>\n#include <cstdint>\n"
       "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(
    COMMAND ${MOGRAS_FUZZ_CXX} -fsanitize=fuzzer,address,undefined probe.cpp -o probe
    WORKING_DIRECTORY ${_probe_dir} RESULT_VARIABLE _probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(_probe_rc EQUAL 0)
    # Remembered, so a reconfiguration does not link the probe again.
    set(MOGRAS_FUZZ_WORKS_WITH ${MOGRAS_FUZZ_CXX} CACHE INTERNAL "clang++ that links libFuzzer")
  endif()
endif()
if(NOT MOGRAS_FUZZ_CXX OR NOT MOGRAS_FUZZ_CC OR NOT MOGRAS_FUZZ_WORKS_WITH STREQUAL MOGRAS_FUZZ_CXX)
  message(STATUS "Fuzz tests (fuzz.*) not registered: no clang++ that links "
                 "-fsanitize=fuzzer (Debian: clang, libclang-rt-14-dev, libfuzzer-14-dev)")
  return()
endif()
message(STATUS "Fuzz tests: fuzz.build + 6 readers x ${MOGRAS_FUZZ_SECONDS} s (${MOGRAS_FUZZ_CXX})")

set(_fuzz_dir ${PROJECT_BINARY_DIR}/fuzz)
set(_fuzz_run bash ${CMAKE_CURRENT_LIST_DIR}/run_fuzz.sh)
add_test(NAME fuzz.build COMMAND ${_fuzz_run} --build-only ${MOGRAS_FUZZ_SECONDS} ${_fuzz_dir})
set_tests_properties(fuzz.build PROPERTIES
  LABELS fuzz TIMEOUT 900 PROCESSORS 2 FIXTURES_SETUP mogras_fuzz_targets
  ENVIRONMENT "FUZZ_CXX=${MOGRAS_FUZZ_CXX};FUZZ_CC=${MOGRAS_FUZZ_CC};FUZZ_JOBS=2")
math(EXPR _fuzz_timeout "${MOGRAS_FUZZ_SECONDS} + 120")
foreach(format IN ITEMS ply obj bvh npz json toml)
  add_test(NAME fuzz.${format}
           COMMAND ${_fuzz_run} --no-build ${MOGRAS_FUZZ_SECONDS} ${_fuzz_dir} ${format})
  set_tests_properties(fuzz.${format} PROPERTIES
    LABELS fuzz TIMEOUT ${_fuzz_timeout} FIXTURES_REQUIRED mogras_fuzz_targets)
endforeach()
