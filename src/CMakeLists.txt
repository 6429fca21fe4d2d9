# One static library per module; mogras_core is the umbrella that tests and the app link.
# Modules form layers and link only lower ones (docs/architecture.md); "a -> b": a links b;
# every module links core. 0 core; 1 parallel, geometry; 2 config -> parallel, h5 -> parallel,
# io -> geometry; 3 body, scene -> geometry, io; 4 motion -> body, scene, io, geometry;
# object -> scene, io, geometry; viz -> scene, io, geometry; eval -> body, geometry; 5 grasp -> body, eval, geometry (and
# PETSc + MPI::MPI_C: the TAO backend); 6 dataset -> all; 7 app (src/app) -> mogras_core.
# A module includes only what it links itself (PUBLIC or PRIVATE); mogras_module records the
# graph in build/mogras_layering.txt (end of this file) and checks.layering enforces it.
function(mogras_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${M_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                            ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(${name} PUBLIC ${M_DEPS} PRIVATE mogras_options)
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON
                                           MOGRAS_MODULE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
  set_property(GLOBAL APPEND PROPERTY MOGRAS_MODULES ${name})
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
add_subdirectory(viz)
add_subdirectory(eval)
add_subdirectory(grasp)
add_subdirectory(dataset)

add_library(mogras_core INTERFACE)
foreach(m IN ITEMS mogras_base mogras_parallel mogras_config mogras_geometry mogras_io mogras_h5
               mogras_scene mogras_motion mogras_object mogras_viz mogras_eval mogras_grasp mogras_dataset
               mogras_body)
  if(TARGET ${m})
    target_link_libraries(mogras_core INTERFACE ${m})
  endif()
endforeach()

add_subdirectory(app)
set_target_properties(mogras PROPERTIES MOGRAS_MODULE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/app)
set_property(GLOBAL APPEND PROPERTY MOGRAS_MODULES mogras mogras_core)

# The declared module graph, for tests/checks/check_layering.py: one line per target,
# "name<TAB>source dir (relative, empty for mogras_core)<TAB>linked items (;-separated)".
# Written here, after every module's target_link_libraries lines.
get_property(_modules GLOBAL PROPERTY MOGRAS_MODULES)
set(_graph "")
foreach(m IN LISTS _modules)
  get_target_property(_type ${m} TYPE)
  if(_type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(_links ${m} INTERFACE_LINK_LIBRARIES)
    set(_rel "")
  else()
    get_target_property(_links ${m} LINK_LIBRARIES)
    get_target_property(_dir ${m} MOGRAS_MODULE_DIR)
    file(RELATIVE_PATH _rel ${PROJECT_SOURCE_DIR} ${_dir})
  endif()
  string(APPEND _graph "${m}\t${_rel}\t${_links}\n")
endforeach()
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/mogras_layering.txt CONTENT "${_graph}")
