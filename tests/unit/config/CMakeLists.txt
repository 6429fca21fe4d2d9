mogras_unit_test(test_config SOURCES test_config.cpp LIBS mogras_config)
# The schema against the stages' own validators (needs every stage module).
mogras_unit_test(test_schema_bounds SOURCES test_schema_bounds.cpp LIBS mogras_core)
