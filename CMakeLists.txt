cmake_minimum_required(VERSION 3.25)
project(mogras VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MOGRAS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MOGRAS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MOGRAS_BUILD_BENCH "Build the Google Benchmark targets (not part of ctest)" ON)
option(MOGRAS_NATIVE "Optimise for the build machine (-march=native)" OFF)
option(MOGRAS_POISON "Make reads of uninitialised memory visible: Eigen matrices start as NaN \
and every heap allocation in the test binaries starts filled with 0xFF bytes" OFF)
option(MOGRAS_WERROR "Treat compiler warnings as errors in every mogras target (-Werror)" OFF)
option(MOGRAS_GLIBCXX_ASSERTIONS "Bounds and precondition checks in the C++ standard library \
(-D_GLIBCXX_ASSERTIONS) in every mogras target and test" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(MograsDependencies)
include(MograsWarnings)
include(MograsVersion)

add_subdirectory(src)
add_subdirectory(input)

if(MOGRAS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
