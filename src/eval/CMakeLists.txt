mogras_module(mogras_eval
  SOURCES grasp_metrics.cpp frame_contacts.cpp motion_quality.cpp
  DEPS mogras_base mogras_geometry mogras_body)
