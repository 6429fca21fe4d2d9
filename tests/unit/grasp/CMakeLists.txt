mogras_unit_test(test_grasp_lm SOURCES test_levenberg_marquardt.cpp LIBS mogras_grasp)
mogras_unit_test(test_tao SOURCES test_tao.cpp LIBS mogras_grasp)
