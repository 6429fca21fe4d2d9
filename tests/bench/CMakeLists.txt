
add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE mogras_io benchmark::benchmark mogras_options)
add_executable(bench_voxel bench_voxel.cpp)
target_link_libraries(bench_voxel PRIVATE mogras_geometry benchmark::benchmark mogras_options)
add_executable(bench_floor bench_floor.cpp)
target_link_libraries(bench_floor PRIVATE mogras_scene benchmark::benchmark mogras_options)
add_executable(bench_body bench_body.cpp)
target_link_libraries(bench_body PRIVATE mogras_body benchmark::benchmark mogras_options)
add_executable(bench_align bench_align.cpp)
target_link_libraries(bench_align PRIVATE mogras_motion benchmark::benchmark mogras_options
                      mogras_test_support)
add_executable(bench_solvers bench_solvers.cpp)
target_link_libraries(bench_solvers PRIVATE mogras_grasp benchmark::benchmark mogras_options
                      mogras_test_support)
target_include_directories(bench_solvers PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/grasp)
add_executable(bench_motion bench_motion.cpp)
target_link_libraries(bench_motion PRIVATE mogras_motion benchmark::benchmark mogras_options
                      mogras_test_support)
add_executable(bench_grasp bench_grasp.cpp)
target_link_libraries(bench_grasp PRIVATE mogras_grasp benchmark::benchmark mogras_options
                      mogras_test_support)
target_include_directories(bench_grasp PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/grasp)
add_executable(bench_bvh bench_bvh.cpp)
target_link_libraries(bench_bvh PRIVATE mogras_motion benchmark::benchmark mogras_options
                      mogras_test_support)
add_executable(bench_object bench_object.cpp)
target_link_libraries(bench_object PRIVATE mogras_object benchmark::benchmark mogras_options
                      mogras_test_support)
add_executable(grasp_acceptance grasp_acceptance.cpp)
target_link_libraries(grasp_acceptance PRIVATE mogras_grasp mogras_object mogras_scene mogras_io
                      OpenMP::OpenMP_CXX mogras_options)
add_executable(infill_peer infill_peer.cpp)
target_link_libraries(infill_peer PRIVATE mogras_dataset benchmark::benchmark mogras_options mogras_test_support)
add_executable(free_space_report free_space_report.cpp)
target_link_libraries(free_space_report PRIVATE mogras_dataset mogras_options mogras_test_support)
add_executable(bench_evaluate bench_evaluate.cpp)
target_link_libraries(bench_evaluate PRIVATE mogras_eval mogras_object mogras_grasp benchmark::benchmark
                      mogras_options mogras_test_support)
add_executable(bench_viz bench_viz.cpp)
target_link_libraries(bench_viz PRIVATE mogras_viz mogras_body benchmark::benchmark mogras_options
                      mogras_test_support)
