# End-to-end runs of the executable (need /usr/bin/python3 with h5py: python3-h5py).
string(REPLACE ";" " " _preflags "${MOGRAS_MPIEXEC_PREFLAGS}")
add_test(NAME e2e.demo_np1_vs_np2
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_demo.sh $<TARGET_FILE:mogras>
                 ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_demo)
set_tests_properties(e2e.demo_np1_vs_np2 PROPERTIES LABELS e2e TIMEOUT 600 PROCESSORS 2)
add_test(NAME e2e.scannet_roundtrip_and_bad_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_scannet.sh $<TARGET_FILE:mogras>
                 ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_scannet)
set_tests_properties(e2e.scannet_roundtrip_and_bad_input PROPERTIES LABELS e2e TIMEOUT 600
                     PROCESSORS 2 ENVIRONMENT "OMP_NUM_THREADS=1")
add_test(NAME e2e.refine_floor
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_refine_floor.sh $<TARGET_FILE:mogras>
                 ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_refine_floor)
set_tests_properties(e2e.refine_floor PROPERTIES LABELS e2e TIMEOUT 600 PROCESSORS 2
                     ENVIRONMENT "OMP_NUM_THREADS=1")
add_test(NAME e2e.make_body
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_make_body.sh $<TARGET_FILE:mogras>
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_make_body)
set_tests_properties(e2e.make_body PROPERTIES LABELS e2e TIMEOUT 600)
add_test(NAME e2e.bvh_clip_tao
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_clips.sh $<TARGET_FILE:mogras>
                 ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_clips ${MOGRAS_SHARED_DIR})
set_tests_properties(e2e.bvh_clip_tao PROPERTIES LABELS e2e TIMEOUT 600 PROCESSORS 2
                     SKIP_RETURN_CODE 77)
add_test(NAME e2e.config_errors_exit_2
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_config_errors.sh $<TARGET_FILE:mogras>
                 ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_config_errors)
set_tests_properties(e2e.config_errors_exit_2 PROPERTIES LABELS e2e TIMEOUT 600 PROCESSORS 2
                     ENVIRONMENT "OMP_NUM_THREADS=1")
add_test(NAME e2e.info_good_damaged_foreign
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_info.sh $<TARGET_FILE:mogras>
                 ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_info)
set_tests_properties(e2e.info_good_damaged_foreign PROPERTIES LABELS e2e TIMEOUT 600 PROCESSORS 2)
add_test(NAME e2e.export_gnet
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_export.sh $<TARGET_FILE:mogras>
                 ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_export)
set_tests_properties(e2e.export_gnet PROPERTIES LABELS e2e TIMEOUT 600 PROCESSORS 2)

# Viewer files and the run report (docs/pictures.md): the XDMF files of `mogras render --export
# --format xdmf` loaded by ParaView's readers (pvbatch: Debian's paraview + python3-paraview),
# the HTML run report loaded by headless Chromium (Debian's chromium).
find_program(MOGRAS_PVBATCH NAMES pvbatch pvbatch3.11 pvbatch3)
find_program(MOGRAS_CHROMIUM NAMES chromium chromium-browser)
if(MOGRAS_PVBATCH AND MOGRAS_CHROMIUM)
  add_test(NAME e2e.viewers
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_viewers.sh $<TARGET_FILE:mogras>
                   ${MOGRAS_PVBATCH} ${MOGRAS_CHROMIUM} $<TARGET_FILE:png_probe>
                   ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/test-scratch/e2e_viewers)
  set_tests_properties(e2e.viewers PROPERTIES LABELS e2e TIMEOUT 600 PROCESSORS 2)
else()
  message(STATUS "pvbatch or chromium not found (Debian: paraview python3-paraview chromium): "
                 "no e2e.viewers test")
endif()

# The hostile-input corpus (docs/robustness.md): every reader on broken and hostile files
# (bad_input_probe), and `mogras run` on careless configurations; each case checks its exit
# status, its message, a memory bound and a time bound.
add_executable(bad_input_probe bad_input_probe.cpp)
target_link_libraries(bad_input_probe PRIVATE mogras_core mogras_options)
add_test(NAME e2e.bad_input_corpus
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_bad_input.sh $<TARGET_FILE:bad_input_probe>
                 $<TARGET_FILE:mogras> ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_bad_input)
set_tests_properties(e2e.bad_input_corpus PROPERTIES LABELS e2e TIMEOUT 300 PROCESSORS 2
                     ENVIRONMENT "OMP_NUM_THREADS=1")

# `mogras render` (docs/pictures.md): previews from an output file, checked by png_probe.
add_executable(png_probe png_probe.cpp)
target_link_libraries(png_probe PRIVATE mogras_viz mogras_options)
add_test(NAME e2e.render
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_render.sh $<TARGET_FILE:mogras>
                 $<TARGET_FILE:png_probe> ${MPIEXEC_EXECUTABLE} "${_preflags}"
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test-scratch/e2e_render)
set_tests_properties(e2e.render PROPERTIES LABELS e2e TIMEOUT 600 PROCESSORS 2)

# `mogras evaluate` and `mogras baseline` (docs/evaluation.md).
add_test(NAME e2e.evaluate
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_evaluate.sh $<TARGET_FILE:mogras>
                 ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_evaluate)
set_tests_properties(e2e.evaluate PROPERTIES LABELS e2e TIMEOUT 900 PROCESSORS 2)
# The kill -9 trials of e2e.restart (about 12 s each): 8 in the suite; the 20 of issue 16's
# figures (docs/performance.md) with -DMOGRAS_RESTART_TRIALS=20.
set(MOGRAS_RESTART_TRIALS 8 CACHE STRING "kill -9 trials of e2e.restart")
add_test(NAME e2e.restart
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_restart.sh $<TARGET_FILE:mogras>
                 ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_restart ${MOGRAS_RESTART_TRIALS})
set_tests_properties(e2e.restart PROPERTIES LABELS e2e TIMEOUT 1200 PROCESSORS 2)
add_test(NAME e2e.shards
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_shards.sh $<TARGET_FILE:mogras>
                 ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_shards)
set_tests_properties(e2e.shards PROPERTIES LABELS e2e TIMEOUT 900 PROCESSORS 2)
add_test(NAME e2e.slurm
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_slurm.sh $<TARGET_FILE:mogras>
                 ${MPIEXEC_EXECUTABLE} "${_preflags}" ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/test-scratch/e2e_slurm)
set_tests_properties(e2e.slurm PROPERTIES LABELS e2e TIMEOUT 900 PROCESSORS 2)
