// `mogras config`: print the configuration reference, the defaults, or a file's effective
// configuration after validation.
#include <iostream>

#include "../command.hpp"
#include "mogras/config/load.hpp"
#include "mogras/config/schema.hpp"
#include "mogras/dataset/stage_options.hpp"

namespace mogras::app {

void add_config_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand("config", "Validate a configuration or print the key reference");
  struct Opts {
    std::string file;
    std::vector<std::string> overrides;
    bool docs = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("CONFIG", o->file, "TOML file to validate; prints its effective configuration");
  cmd->add_option("--set", o->overrides, "Override a key: section.key=value (repeatable)");
  cmd->add_flag("--docs", o->docs,
                "Print the Markdown reference of every key (docs/configuration.md)");
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      if (!ctx.comm.is_root()) return 0;
      if (o->docs) {
        std::cout << config::schema_markdown();
      } else {
        // The same checks as `mogras run`: the schema, then every stage's own validator.
        const auto cfg = o->file.empty() ? config::parse_config("", "defaults", o->overrides)
                                         : config::load_config_file(o->file, o->overrides);
        dataset::validate_stage_options(cfg);
        std::cout << cfg.effective_toml;
      }
      return 0;
    };
  });
}

}  // namespace mogras::app
