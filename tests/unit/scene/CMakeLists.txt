
mogras_unit_test(test_receptacles SOURCES test_receptacles.cpp LIBS mogras_scene)
mogras_unit_test(test_collision SOURCES test_collision.cpp LIBS mogras_scene)
mogras_unit_test(test_scenes SOURCES test_floor_warp.cpp test_procedural.cpp test_scannet.cpp LIBS mogras_scene)
mogras_unit_test(test_floor_refine SOURCES test_floor_refine.cpp LIBS mogras_scene)
mogras_unit_test(test_floor_surface SOURCES test_floor_surface.cpp LIBS mogras_scene)
