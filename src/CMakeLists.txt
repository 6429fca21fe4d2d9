# One static library per module; mogras_core is the umbrella that tests and the app link.
# Module dependencies point one way: core <- parallel <- config; core <- geometry <- io <-
# scene <- motion/object <- grasp <- dataset; body sits beside scene; h5 beside io.
function(mogras_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${M_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                            ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(${name} PUBLIC ${M_DEPS} PRIVATE mogras_options)
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

add_subdirectory(core)
add_subdirectory(parallel)
add_subdirectory(config)
add_subdirectory(geometry)
add_subdirectory(body)
add_subdirectory(io)
add_subdirectory(io/h5)
add_subdirectory(scene)
add_subdirectory(motion)
add_subdirectory(object)
add_subdirectory(eval)
add_subdirectory(grasp)
add_subdirectory(dataset)

add_library(mogras_core INTERFACE)
foreach(m IN ITEMS mogras_base mogras_parallel mogras_config mogras_geometry mogras_io mogras_h5
               mogras_scene mogras_motion mogras_object mogras_eval mogras_grasp mogras_dataset
               mogras_body)
  if(TARGET ${m})
    target_link_libraries(mogras_core INTERFACE ${m})
  endif()
endforeach()

add_subdirectory(app)
