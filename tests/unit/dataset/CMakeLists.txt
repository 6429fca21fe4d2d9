mogras_unit_test(test_dataset SOURCES test_scene_record.cpp test_stage_options.cpp
                 LIBS mogras_dataset)
