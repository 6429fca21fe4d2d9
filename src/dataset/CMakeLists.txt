mogras_module(mogras_dataset
  SOURCES
  DEPS mogras_base mogras_parallel mogras_config mogras_geometry mogras_io mogras_h5 mogras_scene)
