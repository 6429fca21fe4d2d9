// `mogras info OUTPUT.h5 [--config] [--json]`: a summary of a mogras output file and the
// consistency problems found (docs/output-info.md). Exit status 0: no problems; 1: problems
// found (listed); 2: not a mogras output (missing file, directory, not HDF5, other HDF5 file).
// A shard file (dataset/shard.hpp) is described instead (0), or its damage reported (1).
#include <iostream>

#include "../command.hpp"
#include "mogras/core/log.hpp"
#include "mogras/dataset/output_info.hpp"
#include "mogras/dataset/shard.hpp"

namespace mogras::app {

void add_info_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand(
      "info",
      "Summarise a mogras output file and check its consistency (exit 1: problems, "
      "2: not a mogras output)");
  struct Opts {
    std::string file;
    bool config = false, json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("OUTPUT", o->file, "Output file of `mogras run` (.h5)")->required();
  cmd->add_flag("--config", o->config, "Print the run's whole configuration (TOML)");
  cmd->add_flag("--json", o->json, "Print the summary as one JSON object (configuration in full)");
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      if (!ctx.comm.is_root()) return 0;  // serial read on rank 0
      dataset::OutputInfo info;
      try {
        info = dataset::read_output_info(o->file);
      } catch (const dataset::NotOutputError& e) {
        // A shard file of `mogras run --shard`: what it holds (status 0), or why it cannot be
        // merged (status 1).
        if (!dataset::looks_like_shard_file(o->file)) {
          log::error(e.what());
          return 2;
        }
        try {
          const auto shard = dataset::read_shard_file(o->file);
          std::cout << dataset::format_shard_info(shard);
          if (o->config) std::cout << shard.header.effective_config;
          return 0;
        } catch (const Error& s) {
          log::error(s.what());
          return 1;
        }
      }
      std::cout << (o->json ? dataset::output_info_json(info)
                            : dataset::format_output_info(info, o->config));
      return info.problems.empty() ? 0 : 1;
    };
  });
}

}  // namespace mogras::app
