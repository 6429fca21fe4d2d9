mogras_unit_test(test_config SOURCES test_config.cpp LIBS mogras_config)
