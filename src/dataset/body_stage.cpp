#include "mogras/dataset/body_stage.hpp"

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
  std::string error;
  body::BodyModel model;
  if (comm.is_root()) {
    try {
      model = load(cfg);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  comm.broadcast(error);
  if (!error.empty()) throw ConfigError("body.model: " + error);
  if (!comm.is_root()) model = load(cfg);
  return model;
}

}  // namespace mogras::dataset
