mogras_module(mogras_object
  SOURCES object.cpp procedural_objects.cpp object_library.cpp placement.cpp
  DEPS mogras_base mogras_geometry mogras_io mogras_scene OpenMP::OpenMP_CXX)
target_link_libraries(mogras_object PRIVATE CGAL::CGAL nanoflann::nanoflann)
