mogras_unit_test(test_viz SOURCES test_viz.cpp LIBS mogras_viz)
