mogras_module(mogras_scene
  SOURCES labels.cpp floor_warp.cpp procedural.cpp scannet.cpp receptacles.cpp collision.cpp centering.cpp
    floor_refine.cpp floor_refine_ref.cpp floor_refine_shared.cpp floor_table.cpp floor_surface.cpp
  DEPS mogras_base mogras_geometry mogras_io)
target_link_libraries(mogras_scene PRIVATE nlohmann_json::nlohmann_json)
