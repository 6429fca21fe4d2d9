mogras_module(mogras_viz
  SOURCES image.cpp colormap.cpp png.cpp floor_map.cpp camera.cpp render.cpp scene_render.cpp
          xdmf.cpp
  DEPS mogras_base mogras_geometry mogras_io mogras_h5 mogras_parallel mogras_scene)
target_link_libraries(mogras_viz PRIVATE PNG::PNG)
target_link_libraries(mogras_viz PRIVATE OpenMP::OpenMP_CXX)
