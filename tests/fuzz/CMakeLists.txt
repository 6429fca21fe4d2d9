# libFuzzer targets for the input readers (docs/robustness.md, "Fuzzing"). A standalone project,
# built with Debian's clang by tests/fuzz/run_fuzz.sh (and by ctest's fuzz.build test): it
# compiles only the reader sources of ../../src and their small dependencies, not the solver.
#
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang
#   cmake --build build-fuzz -j 2
cmake_minimum_required(VERSION 3.25)
project(mogras_fuzz CXX C)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

get_filename_component(MOGRAS_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(SRC ${MOGRAS_ROOT}/src)

# The same packages as cmake/MograsDependencies.cmake, only those the readers use.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
# toml++ header-only (Debian's target links its shared library): the TOML parser itself is then
# compiled here, with coverage and the sanitizers. Its internal assertions are off, as in
# Debian's library: toml++ 3.3.0 asserts a precondition of parse_key() that a table header
# such as `[,` breaks (upstream marzer/tomlplusplus#301) and then reports the syntax error
# correctly, which is what mogras sees (exit status 2).
get_target_property(_toml_include tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
add_library(fuzz_toml_header_only INTERFACE)
target_include_directories(fuzz_toml_header_only SYSTEM INTERFACE ${_toml_include})
target_compile_definitions(fuzz_toml_header_only INTERFACE TOML_HEADER_ONLY=1)
target_compile_options(fuzz_toml_header_only INTERFACE "-DTOML_ASSERT(expr)=static_assert(true)")

# Flags of every object: coverage for libFuzzer, ASan and UBSan (every UBSan finding aborts,
# so libFuzzer sees it), optimised a little for speed, with debug info for the reports. No
# NDEBUG: MOGRAS_ASSERT is on, and a failed one is a finding (fuzz_support.hpp).
add_library(fuzz_flags INTERFACE)
target_compile_options(fuzz_flags INTERFACE
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
  -O1 -g -ffunction-sections -fdata-sections
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wnull-dereference)
# --gc-sections: a reader source may also hold functions that reach modules not compiled here
# (motion/babel.cpp's load_babel_walks loads AMASS clips, config/load.cpp's collective load
# broadcasts over MPI); the targets never call them, and the linker drops them with their
# references instead of this project building those modules. -z start-stop-gc: without it GNU
# ld keeps every section that libFuzzer's coverage tables (__start_/__stop_ symbols) name, and
# with them every function.
target_link_options(fuzz_flags INTERFACE -fsanitize=fuzzer,address,undefined -Wl,--gc-sections
                    -Wl,-z,start-stop-gc)

# The readers and what they need (core: errors, file reads, option checks; geometry: TriMesh;
# scene: the ScanNet reader with its labels, floor warp and centring). core/version.cpp, the
# one user of the generated version header (build/generated), is not needed.
add_library(mogras_fuzz_readers STATIC
  ${SRC}/core/error.cpp ${SRC}/core/file_read.cpp ${SRC}/core/option_check.cpp
  ${SRC}/geometry/mesh.cpp
  ${SRC}/io/ply.cpp ${SRC}/io/obj.cpp ${SRC}/io/mesh_io.cpp ${SRC}/io/npy.cpp ${SRC}/io/npz.cpp
  ${SRC}/io/bvh.cpp
  ${SRC}/scene/scannet.cpp ${SRC}/scene/labels.cpp ${SRC}/scene/floor_warp.cpp
  ${SRC}/scene/centering.cpp
  ${SRC}/motion/babel.cpp
  ${SRC}/config/load.cpp ${SRC}/config/schema.cpp)
target_include_directories(mogras_fuzz_readers PUBLIC ${MOGRAS_ROOT}/include)
# config/load.cpp is the one file that compiles toml++ (header-only here). toml++ 3.3.0 reaches
# a __builtin_unreachable() for some non-ASCII characters where it tests for whitespace
# (is_non_ascii_horizontal_whitespace; upstream marzer/tomlplusplus#190 and #295, fixed after
# 3.3.0; Debian's GCC build returns the right answer). UBSan's unreachable check is off for that
# file only, so the fuzzer gets past it; every other check stays on.
set_source_files_properties(${SRC}/config/load.cpp PROPERTIES COMPILE_OPTIONS
                            -fno-sanitize=unreachable)
target_link_libraries(mogras_fuzz_readers
  PUBLIC Eigen3::Eigen fuzz_flags
  PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json fuzz_toml_header_only)

foreach(format IN ITEMS ply obj bvh npz json toml)
  add_executable(fuzz_${format} fuzz_${format}.cpp)
  target_link_libraries(fuzz_${format} PRIVATE mogras_fuzz_readers fuzz_flags)
endforeach()
target_link_libraries(fuzz_npz PRIVATE ZLIB::ZLIB)  # builds archives around an .npy input
