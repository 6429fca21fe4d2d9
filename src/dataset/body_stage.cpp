#include "mogras/dataset/body_stage.hpp"

#include <cstdint>
#include <string>
#include "mogras/body/model_io.hpp"
#include "mogras/body/skin.hpp"

#include "mogras/core/error.hpp"

namespace mogras::dataset {

namespace {
body::BodyModel load(const config::RunConfig& cfg) {
  if (cfg.body.model.empty()) {
    auto m = body::make_builtin_body();
    m.source = "built-in";
    return m;
  }
  return body::load_body_model(cfg.body.model);
}
}  // namespace

body::BodyModel load_run_body(const config::RunConfig& cfg, const parallel::Comm& comm) {
  // Every rank builds (or reads) the model at the same time: it is deterministic, so they all
  // get the same one, and start-up costs one build instead of one per rank in turn.
  std::string error;
  body::BodyModel model;
  try {
    model = load(cfg);
  } catch (const std::exception& e) {
    error = e.what();
    if (error.empty()) error = "unknown error";
  }
  const std::int64_t failed =
      comm.allreduce(static_cast<std::int64_t>(error.empty() ? 0 : 1), parallel::Op::max);
  if (failed) {
    // Rank 0's message when it failed, else this rank's (or that another rank failed).
    std::string root_error = error;
    comm.broadcast(root_error);
    const std::string& why = !root_error.empty() ? root_error : error;
    throw ConfigError("body.model: " + (why.empty() ? "could not be loaded on another rank" : why));
  }
  return model;
}

}  // namespace mogras::dataset
