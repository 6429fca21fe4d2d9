# Walking clips (sources, retargeting) and their alignment to scenes. Each source group has
# its own list so the parts can grow independently.
set(MOTION_CLIP_SOURCES clip.cpp gait.cpp amass.cpp babel.cpp clip_library.cpp)
set(MOTION_RETARGET_SOURCES retarget.cpp bvh_clip.cpp)
set(MOTION_ALIGN_SOURCES free_space_map.cpp receptacle_footprint.cpp alignment.cpp infill.cpp
                         pelvis_augmentation.cpp)
mogras_module(mogras_motion
  SOURCES ${MOTION_CLIP_SOURCES} ${MOTION_RETARGET_SOURCES} ${MOTION_ALIGN_SOURCES}
  DEPS mogras_base mogras_geometry mogras_io mogras_body mogras_scene OpenMP::OpenMP_CXX)
target_link_libraries(mogras_motion PRIVATE nlohmann_json::nlohmann_json)
