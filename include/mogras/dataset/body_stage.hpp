#pragma once
// The run's body model: the SMPL-X file named by body.model, or the built-in body. Loaded once
// per rank at the start of a run, so a bad model file stops the run before any scene work
// (docs/body.md).
#include "mogras/body/lbs.hpp"
#include "mogras/config/run_config.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

/// Collective: rank 0 checks that the file can be loaded first and shares the outcome (an
/// unreadable model is a ConfigError on every rank); then every rank loads it.
body::BodyModel load_run_body(const config::RunConfig& cfg, const parallel::Comm& comm);

}  // namespace mogras::dataset
