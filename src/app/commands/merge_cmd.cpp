// `mogras merge OUTPUT.h5 SHARD...`: the dataset of a single run from the shard files of
// `mogras run --shard I/N` (dataset/shard.hpp, docs/cluster.md).
#include "../command.hpp"
#include "mogras/core/interrupt.hpp"
#include "mogras/dataset/pipeline.hpp"

namespace mogras::app {

void add_merge_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand(
      "merge", "Write the dataset of a single run from the shard files of `mogras run --shard`");
  struct Opts {
    std::string output;
    std::vector<std::string> shards, overrides;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("OUTPUT", o->output, "HDF5 dataset to write")->required();
  cmd->add_option("SHARD", o->shards,
                  "The N shard files <output>.shard-I-of-N of one configuration, any order")
      ->required();
  cmd->add_option("--set", o->overrides,
                  "Override a key that cannot change results (run.overwrite, output.*): "
                  "section.key=value (repeatable)");
  cmd->footer(
      "Example: mpirun -n 2 mogras merge out/run.h5 out/run.h5.shard-*-of-4\n"
      "Nothing is computed: the configuration, inputs and mogras build must be the shards'.");
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      install_interrupt_handlers();
      const auto s = dataset::merge_shards(o->output, o->shards, o->overrides, ctx.comm);
      log_run_summary(s);
      write_run_report(s, ctx.comm);
      return 0;
    };
  });
}

}  // namespace mogras::app
