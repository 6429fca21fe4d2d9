include(GoogleTest)

# MPI launch: --oversubscribe for more ranks than cores, --allow-run-as-root when root.
set(MOGRAS_MPIEXEC_PREFLAGS ${MPIEXEC_PREFLAGS} --oversubscribe)
execute_process(COMMAND id -u OUTPUT_VARIABLE _uid OUTPUT_STRIP_TRAILING_WHITESPACE)
if(_uid STREQUAL "0")
  list(APPEND MOGRAS_MPIEXEC_PREFLAGS --allow-run-as-root)
endif()

set(MOGRAS_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "The read-only shared folder with real test data (tests skip when it is absent)")

add_library(mogras_test_support INTERFACE)
target_compile_definitions(mogras_test_support INTERFACE
  MOGRAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MOGRAS_SHARED_DIR="${MOGRAS_SHARED_DIR}"
  MOGRAS_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(mogras_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)

# Junk heap (support/junk_heap.cpp): every allocation starts filled with 0xFF bytes. Test
# binaries get it with JUNK_HEAP, or all of them with MOGRAS_POISON.
set(MOGRAS_JUNK_HEAP ${CMAKE_CURRENT_SOURCE_DIR}/support/junk_heap.cpp)
set(MOGRAS_TEST_POISON_SOURCES "")
if(MOGRAS_POISON)
  set(MOGRAS_TEST_POISON_SOURCES ${MOGRAS_JUNK_HEAP})
endif()

# mogras_unit_test(NAME [JUNK_HEAP] SOURCES ... LIBS ...): one GoogleTest executable, one rank.
function(mogras_unit_test name)
  cmake_parse_arguments(T "JUNK_HEAP" "" "SOURCES;LIBS" ${ARGN})
  set(junk ${MOGRAS_TEST_POISON_SOURCES})
  if(T_JUNK_HEAP)
    set(junk ${MOGRAS_JUNK_HEAP})
  endif()
  add_executable(${name} ${T_SOURCES} ${junk})
  target_link_libraries(${name} PRIVATE ${T_LIBS} mogras_test_support mogras_options
                        GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
                       PROPERTIES LABELS unit TIMEOUT 300
                       WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
endfunction()

# mogras_mpi_test(NAME SOURCES ... LIBS ... RANKS 1 2 3): GoogleTest under mpirun at each
# rank count, with a main that initialises MPI (support/mpi_main.cpp).
function(mogras_mpi_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;RANKS" ${ARGN})
  add_executable(${name} ${T_SOURCES} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support/mpi_main.cpp
                 ${MOGRAS_TEST_POISON_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} mogras_test_support mogras_options
                        GTest::gtest)
  foreach(n IN LISTS T_RANKS)
    add_test(NAME ${name}.np${n}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${n} ${MOGRAS_MPIEXEC_PREFLAGS}
                     $<TARGET_FILE:${name}> ${MPIEXEC_POSTFLAGS}
             WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
    set_tests_properties(${name}.np${n} PROPERTIES LABELS mpi TIMEOUT 300 PROCESSORS ${n}
                         ENVIRONMENT "OMP_NUM_THREADS=1")
  endforeach()
endfunction()

add_subdirectory(unit)
add_subdirectory(mpi)
add_subdirectory(regression)
add_subdirectory(checks)
# libFuzzer targets of the readers, a separate clang project (docs/robustness.md, "Fuzzing").
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz/FuzzTests.cmake)
if(MOGRAS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
