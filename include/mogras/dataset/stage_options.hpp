#pragma once
// Translation of the run configuration into the options structs of the stages. Stages never
// see RunConfig: they take their own options, so they are usable (and tested) on their own.
// Each stage's public `validate(options)` is the one source of truth for its options; the
// schema's ranges (config/schema.cpp) are kept inside them (a test checks every bound), and
// validate_stage_options runs all of them at start-up (docs/configuration.md).
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/config/run_config.hpp"
#include "mogras/dataset/approach_stage.hpp"
#include "mogras/dataset/splits.hpp"
#include "mogras/grasp/grasp_synthesis.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/clip_library.hpp"
#include "mogras/motion/pelvis_augmentation.hpp"
#include "mogras/object/object_library.hpp"
#include "mogras/object/placement.hpp"
#include "mogras/parallel/comm.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/floor_refine.hpp"
#include "mogras/scene/procedural.hpp"
#include "mogras/scene/receptacles.hpp"
#include "mogras/scene/scannet.hpp"

namespace mogras::dataset {

scene::ProceduralOptions procedural_options(const config::RunConfig& cfg);
scene::ScanNetOptions scannet_options(const config::RunConfig& cfg);
scene::FloorRefineOptions floor_options(const config::RunConfig& cfg);
scene::CollisionOptions collision_options(const config::RunConfig& cfg);
scene::ReceptacleOptions receptacle_options(const config::RunConfig& cfg);
/// [clips]; the library's seed is run.seed.
motion::ClipLibraryOptions clip_library_options(const config::RunConfig& cfg);
/// [alignment]; the search seed is run.seed.
motion::AlignmentOptions alignment_options(const config::RunConfig& cfg);
/// [objects]
object::LibraryOptions object_library_options(const config::RunConfig& cfg);
/// The library entries of [objects]: "builtin:<name>" for each built-in (every one for "all"),
/// then the files.
std::vector<std::string> object_entries(const config::RunConfig& cfg);
/// [placement]
object::PlacementOptions placement_options(const config::RunConfig& cfg);
/// [splits]; the seed is run.seed when splits.seed is -1.
SplitOptions split_options(const config::RunConfig& cfg);
/// [grasp]
grasp::SynthesisOptions synthesis_options(const config::RunConfig& cfg);
/// [sequences] and [quality]
SequenceOptions sequence_options(const config::RunConfig& cfg);
/// [augmentation]
motion::AugmentationOptions augmentation_options(const config::RunConfig& cfg);
/// The approach chain: run.seed, the receptacle and per-receptacle rules of [alignment] and
/// [clips], grasp.enabled, and the alignment, placement and grasp options above.
ApproachOptions approach_options(const config::RunConfig& cfg);

/// Translates the options of every stage from `cfg` and runs each stage's validator, so a
/// configuration that the schema admits but a stage refuses stops before any work. Throws
/// ConfigError "[section] <stage> option <key> = <value>: expected <what>".
void validate_stage_options(const config::RunConfig& cfg);

/// The configuration of a command that runs stages: config::load_config_collective, then
/// validate_stage_options on every rank (the same outcome everywhere).
config::RunConfig load_run_config(const parallel::Comm& comm, const std::filesystem::path& path,
                                  const std::vector<std::string>& overrides = {});

}  // namespace mogras::dataset
