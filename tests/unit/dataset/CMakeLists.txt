mogras_unit_test(test_dataset SOURCES test_scene_record.cpp test_stage_options.cpp
                 test_receptacle_filter.cpp test_clip_draw.cpp test_alignment_stage.cpp
                 test_placement_stage.cpp test_sequence_stage.cpp test_output_info.cpp
                 test_splits.cpp test_statistics.cpp test_gnet_export.cpp
                 test_augmentation_stage.cpp test_shard.cpp
                 LIBS mogras_dataset)
