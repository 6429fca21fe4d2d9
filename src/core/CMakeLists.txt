mogras_module(mogras_base
  SOURCES error.cpp log.cpp rng.cpp version.cpp option_check.cpp file_read.cpp interrupt.cpp
          base64.cpp
  DEPS Eigen3::Eigen)
add_dependencies(mogras_base mogras_version_header)
