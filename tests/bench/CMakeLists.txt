
add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE mogras_io benchmark::benchmark mogras_options)
