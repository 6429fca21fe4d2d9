
mogras_unit_test(test_geometry_wrappers SOURCES test_wrappers.cpp LIBS mogras_geometry)
mogras_unit_test(test_voxel SOURCES test_voxel_grid.cpp test_rasterize.cpp test_distance.cpp
                 LIBS mogras_geometry)
mogras_unit_test(test_rotation SOURCES test_rotation.cpp LIBS mogras_geometry)
