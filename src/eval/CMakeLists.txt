mogras_module(mogras_eval
  SOURCES grasp_metrics.cpp frame_contacts.cpp motion_quality.cpp scene_penetration.cpp benchmark.cpp
          object_distances.cpp
  DEPS mogras_base mogras_geometry mogras_body)
