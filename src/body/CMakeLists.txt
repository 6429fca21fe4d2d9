mogras_module(mogras_body
  SOURCES rotation.cpp skeleton.cpp rest_pose.cpp lbs.cpp jacobian.cpp reposing.cpp
          joint_limits.cpp posed_mesh.cpp
  DEPS mogras_base mogras_geometry OpenMP::OpenMP_CXX)
