mogras_module(mogras_body
  SOURCES skeleton.cpp rest_pose.cpp lbs.cpp jacobian.cpp reposing.cpp
          joint_limits.cpp posed_mesh.cpp skin.cpp model_io.cpp vertex_groups.cpp
  DEPS mogras_base mogras_geometry mogras_io OpenMP::OpenMP_CXX)
target_link_libraries(mogras_body PRIVATE CGAL::CGAL)
