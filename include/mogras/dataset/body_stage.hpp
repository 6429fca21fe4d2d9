#pragma once
// The run's body model: the SMPL-X file named by body.model, or the built-in body. Loaded once
// per rank at the start of a run, so a bad model file stops the run before any scene work
// (docs/body.md).
#include "mogras/body/lbs.hpp"
#include "mogras/config/run_config.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

/// Collective: every rank loads the model at once (deterministic: the same model everywhere);
/// a model that cannot be loaded on some rank is a ConfigError on every rank, with rank 0's
/// message when it failed there.
body::BodyModel load_run_body(const config::RunConfig& cfg, const parallel::Comm& comm);

}  // namespace mogras::dataset
