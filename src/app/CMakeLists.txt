add_executable(mogras main.cpp commands/run_cmd.cpp commands/config_cmd.cpp
               commands/synth_scenes_cmd.cpp commands/refine_floor_cmd.cpp
               commands/make_body_cmd.cpp commands/info_cmd.cpp
               commands/export_cmd.cpp commands/evaluate_cmd.cpp
               commands/merge_cmd.cpp commands/render_cmd.cpp commands/report_cmd.cpp)
target_link_libraries(mogras PRIVATE mogras_core mogras_body CLI11::CLI11 MPI::MPI_CXX mogras_options)
set_target_properties(mogras PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
