#pragma once
// Translation of the run configuration into the options structs of the stages. Stages never
// see RunConfig: they take their own options, so they are usable (and tested) on their own.
#include "mogras/config/run_config.hpp"
#include "mogras/grasp/grasp_synthesis.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/clip_library.hpp"
#include "mogras/object/object_library.hpp"
#include "mogras/object/placement.hpp"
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
/// [grasp]
grasp::SynthesisOptions synthesis_options(const config::RunConfig& cfg);

}  // namespace mogras::dataset
