mogras_module(mogras_dataset
  SOURCES scene_catalog.cpp scene_record.cpp scene_stage.cpp stage_options.cpp redistribute.cpp
          output.cpp output_path.cpp pipeline.cpp body_stage.cpp run_resources.cpp splits.cpp
          statistics.cpp scene_store.cpp checkpoint.cpp shard.cpp
          # the approach stage: the chain (approach_stage.cpp) and its stages, in order
          approach_stage.cpp receptacle_filter.cpp clip_draw.cpp alignment_stage.cpp
          placement_stage.cpp grasp_stage.cpp sequence_stage.cpp augmentation_stage.cpp
          # `mogras info`: summary and consistency checks of an output file
          output_file.cpp output_info.cpp
          # scenes rebuilt from an output's stored configuration and the /sequences columns
          # read whole (export, evaluate)
          scene_rebuild.cpp sequence_table.cpp
          # `mogras export`: frames for learned grasp models (GNet++ data)
          gnet_export.cpp
          # `mogras evaluate`: the grasp benchmark (Table 4) and its baseline predictions
          evaluation.cpp predictions.cpp baseline.cpp
          # `mogras render`: previews of samples from an output file
          preview.cpp
          # the HTML run report (`mogras report`, run.report)
          report.cpp
  DEPS mogras_base mogras_parallel mogras_config mogras_geometry mogras_io mogras_h5 mogras_scene mogras_body
       mogras_motion mogras_object mogras_grasp mogras_eval mogras_viz OpenMP::OpenMP_CXX)
target_link_libraries(mogras_dataset PRIVATE nlohmann_json::nlohmann_json)
