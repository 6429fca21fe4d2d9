mogras_unit_test(test_body SOURCES test_skeleton.cpp test_rest_pose.cpp
                 LIBS mogras_body)
mogras_unit_test(test_lbs SOURCES test_lbs.cpp LIBS mogras_body)
mogras_unit_test(test_body_jacobian SOURCES test_jacobian.cpp LIBS mogras_body)
mogras_unit_test(test_skin SOURCES test_skin.cpp LIBS mogras_body mogras_geometry)
mogras_unit_test(test_model_io SOURCES test_model_io.cpp LIBS mogras_body mogras_io)
mogras_unit_test(test_vertex_groups SOURCES test_vertex_groups.cpp LIBS mogras_body)
mogras_unit_test(test_builtin_shape SOURCES test_builtin_shape.cpp LIBS mogras_body)
