# Checks of the source tree itself (no compiled code), run with Debian's /usr/bin/python3.
set(_py /usr/bin/python3)
set(_graph ${PROJECT_BINARY_DIR}/mogras_layering.txt)  # written by src/CMakeLists.txt
add_test(NAME checks.layering
         COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py ${_graph} ${PROJECT_SOURCE_DIR})
add_test(NAME checks.layering_selftest
         COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/test_check_layering.py ${_graph}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(checks.layering checks.layering_selftest PROPERTIES LABELS unit TIMEOUT 120)
# The output file against docs/output-format.md: the check itself runs on the demo's output in
# e2e.demo_np1_vs_np2 (tests/regression/run_demo.sh); this is its self-test.
add_test(NAME checks.output_doc_selftest
         COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/test_check_output_doc.py)
set_tests_properties(checks.output_doc_selftest PROPERTIES LABELS unit TIMEOUT 120)
# The python examples of the docs pages for dataset users: run on the demo's output in
# e2e.demo_np1_vs_np2; this is the runner's self-test.
add_test(NAME checks.doc_examples_selftest
         COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/test_run_doc_examples.py)
set_tests_properties(checks.doc_examples_selftest PROPERTIES LABELS unit TIMEOUT 120)
