#pragma once
// The per-scene pipeline at this stage: load -> validate -> summarise -> floor -> collision
// fields -> receptacles -> approaches (-> optional export). OpenMP threads share the work inside
// each step (docs/architecture.md, step 4 of the data flow).
#include "mogras/config/run_config.hpp"
#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_catalog.hpp"
#include "mogras/dataset/scene_record.hpp"

namespace mogras::dataset {

/// Processes one scene. A failure is recorded as a skipped result naming the stage and the
/// reason, unless run.on_error = "stop", in which case the error propagates (with the scene
/// id in its message).
/// With `resources` (and approaches_enabled(cfg)), the approach stage follows the receptacles.
SceneResult process_scene(const SceneRef& ref, const config::RunConfig& cfg, int rank,
                          const RunResources* resources = nullptr);

}  // namespace mogras::dataset
