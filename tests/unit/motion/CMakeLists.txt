mogras_unit_test(test_gait SOURCES test_gait.cpp LIBS mogras_motion)
mogras_unit_test(test_alignment SOURCES test_alignment.cpp LIBS mogras_motion)
mogras_unit_test(test_amass SOURCES test_amass.cpp LIBS mogras_motion)
mogras_unit_test(test_babel SOURCES test_babel.cpp LIBS mogras_motion)
