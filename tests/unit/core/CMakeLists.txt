mogras_unit_test(test_core SOURCES test_rng.cpp test_error.cpp LIBS mogras_base)
