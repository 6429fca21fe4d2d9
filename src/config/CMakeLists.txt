mogras_module(mogras_config
  SOURCES schema.cpp load.cpp
  DEPS mogras_base mogras_parallel)
target_link_libraries(mogras_config PRIVATE tomlplusplus::tomlplusplus)
