# Records the project version and the git commit in a generated header. The commit is read at
# build time (not only at configure time) so `mogras --version` names the commit it was built
# from; the header is rewritten only when the text changes, so nothing rebuilds needlessly.
set(MOGRAS_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/mogras/core/version_info.hpp)
add_custom_target(mogras_version_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${MOGRAS_VERSION_HEADER}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${MOGRAS_VERSION_HEADER}
  COMMENT "Recording the git commit in version_info.hpp")
