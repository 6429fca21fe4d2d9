mogras_unit_test(test_mesh_io SOURCES test_ply.cpp test_obj.cpp test_real_meshes.cpp
                 LIBS mogras_io)
mogras_unit_test(test_npz SOURCES test_npz.cpp LIBS mogras_io)
mogras_unit_test(test_bvh SOURCES test_bvh.cpp LIBS mogras_io)
