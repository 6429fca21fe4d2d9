mogras_module(mogras_geometry
  SOURCES mesh.cpp ray_caster.cpp mesh_predicates.cpp voxel_grid.cpp rasterize.cpp
          distance_transform.cpp distance_field.cpp large_buffer.cpp rotation.cpp
          height_map.cpp
  DEPS mogras_base OpenMP::OpenMP_CXX)
target_link_libraries(mogras_geometry PRIVATE embree CGAL::CGAL)
