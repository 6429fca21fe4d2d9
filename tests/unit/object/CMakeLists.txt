mogras_unit_test(test_object SOURCES test_object.cpp LIBS mogras_object)
mogras_unit_test(test_procedural_objects SOURCES test_procedural_objects.cpp LIBS mogras_object)
mogras_unit_test(test_object_library SOURCES test_object_library.cpp LIBS mogras_object)
mogras_unit_test(test_placement SOURCES test_placement.cpp LIBS mogras_object)
# The same SDF code with every allocation filled with junk first (uninitialised reads show).
mogras_unit_test(test_object_junk_heap JUNK_HEAP SOURCES test_object_junk_heap.cpp
                 LIBS mogras_object)
