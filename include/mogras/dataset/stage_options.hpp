#pragma once
// Translation of the run configuration into the options structs of the stages. Stages never
// see RunConfig: they take their own options, so they are usable (and tested) on their own.
#include "mogras/config/run_config.hpp"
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

}  // namespace mogras::dataset
