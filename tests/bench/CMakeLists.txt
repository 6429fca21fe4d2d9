
add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE mogras_io benchmark::benchmark mogras_options)
add_executable(bench_voxel bench_voxel.cpp)
target_link_libraries(bench_voxel PRIVATE mogras_geometry benchmark::benchmark mogras_options)
add_executable(bench_floor bench_floor.cpp)
target_link_libraries(bench_floor PRIVATE mogras_scene benchmark::benchmark mogras_options)
add_executable(bench_body bench_body.cpp)
target_link_libraries(bench_body PRIVATE mogras_body benchmark::benchmark mogras_options)
