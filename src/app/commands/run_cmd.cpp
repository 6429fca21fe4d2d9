// `mogras run CONFIG.toml [--set section.key=value ...]`: the SPMD pipeline.
#include <cstdio>

#include "../command.hpp"
#include "mogras/core/interrupt.hpp"
#include "mogras/core/log.hpp"
#include "mogras/dataset/pipeline.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/dataset/statistics.hpp"

namespace mogras::app {

void log_run_summary(const dataset::RunSummary& s) {
  char line[512];
  std::snprintf(line, sizeof line,
                "done: %lld scenes (%lld processed, %lld skipped), %lld approaches, %lld grasps "
                "(%lld meet every hard limit) in %.2f s wall; scene work %.2f s, per rank "
                "%.2f-%.2f s (ranks idle %.1f%% of the scene phase); output %s",
                static_cast<long long>(s.scenes), static_cast<long long>(s.processed),
                static_cast<long long>(s.skipped), static_cast<long long>(s.approaches),
                static_cast<long long>(s.grasps), static_cast<long long>(s.grasp_successes),
                s.wall_seconds, s.scene_seconds, s.min_rank_seconds, s.max_rank_seconds,
                s.scene_phase_seconds > 0 && s.ranks > 0
                    ? 100.0 * (1.0 - s.scene_seconds / (s.scene_phase_seconds * s.ranks))
                    : 0.0,
                s.output.c_str());
  log::info(line);
  if (s.sequences > 0) {
    std::string drops;
    for (int d = 1; d < dataset::kNumSequenceDrops; ++d) {
      const auto n = s.sequence_drops[static_cast<std::size_t>(d)];
      if (n == 0) continue;
      drops += std::string(drops.empty() ? "" : ", ") +
               dataset::sequence_drop_name(static_cast<dataset::SequenceDrop>(d)) + " " +
               std::to_string(n);
    }
    log::info("sequences: ", s.sequences_kept, " of ", s.sequences, " kept (",
              s.scenes > 0 ? static_cast<double>(s.sequences_kept) / s.scenes : 0.0,
              " per scene); dropped: ", drops.empty() ? "none" : drops);
  }
  if (s.augmentations > 0) {
    std::snprintf(
        line, sizeof line,
        "augmented grasp positions: %lld samples, %lld positions kept (%.1f "
        "collision-free per sample), %.1f ms per sample",
        static_cast<long long>(s.augmentations), static_cast<long long>(s.augmented_points),
        static_cast<double>(s.augmentation_collision_free) / static_cast<double>(s.augmentations),
        1e3 * s.augmentation_seconds / static_cast<double>(s.augmentations));
    std::string verified;
    if (s.verified_points > 0)
      verified = "; verified: " + std::to_string(s.verified_successes) + " of " +
                 std::to_string(s.verified_points) + " grasps meet every hard limit";
    log::info(line, verified);
  }
  if (s.grasp_successes > 0 || s.sequences_kept > 0) {
    std::snprintf(line, sizeof line,
                  "feet on the floor surface: grasps %.3f%% of foot vertices below it "
                  "(plane z = 0: %.3f%%), deepest %.1f mm; kept sequences %.3f%% of foot "
                  "vertex-frames below it, deepest %.1f mm",
                  100 * s.grasp_surface_fraction, 100 * s.grasp_plane_fraction,
                  1e3 * s.grasp_surface_depth, 100 * s.sequence_surface_fraction,
                  1e3 * s.sequence_surface_depth);
    log::info(line);
  }
  if (s.shard) {
    log::info(
        "shard file written; `mogras merge OUTPUT <output>.shard-*-of-N` writes the "
        "dataset once every shard is done");
  } else if (s.sequences > 0) {
    log::info("statistics per split (docs/dataset.md, also in /statistics):");
    const std::string table = dataset::format_statistics(s.statistics);
    std::size_t a = 0;
    while (a < table.size()) {
      const std::size_t b = table.find('\n', a);
      log::info("  ", table.substr(a, b - a));
      a = b == std::string::npos ? table.size() : b + 1;
    }
  }
}

void add_run_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand("run", "Run the pipeline on the scenes of a configuration");
  struct Opts {
    std::string file;
    std::vector<std::string> overrides;
    bool restart = false, fresh = false;
    std::string shard;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("CONFIG", o->file, "TOML configuration (see docs/configuration.md)")->required();
  cmd->add_option("--set", o->overrides,
                  "Override a configuration key: section.key=value (repeatable)");
  auto* restart = cmd->add_flag(
      "--restart", o->restart,
      "Continue from the checkpoint of an interrupted run; fail if there is none "
      "(run.restart = \"require\"; without either flag a matching checkpoint is continued)");
  cmd->add_flag("--fresh", o->fresh,
                "Discard an existing checkpoint and start over (run.restart = \"never\")")
      ->excludes(restart);
  cmd->add_option("--shard", o->shard,
                  "Compute only shard I of N (I/N, 0 <= I < N) and write the shard file "
                  "<output>.shard-I-of-N (run.shard); `mogras merge` joins the N shards");
  cmd->footer(
      "Example: mpirun -n 2 mogras run input/demo.toml --set scenes.count=4\n"
      "OMP_NUM_THREADS sets the threads per rank.");
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      auto overrides = o->overrides;
      if (o->restart) overrides.push_back("run.restart=require");
      if (o->fresh) overrides.push_back("run.restart=never");
      if (!o->shard.empty()) overrides.push_back("run.shard=" + o->shard);
      const auto cfg = dataset::load_run_config(ctx.comm, o->file, overrides);
      // SIGTERM, SIGINT, SIGUSR1: finish and commit the current scene, then exit with status 4.
      install_interrupt_handlers();
      const auto s = dataset::run_pipeline(cfg, ctx.comm);
      if (interrupt_signal() != 0)
        log::warn("received ", signal_name(interrupt_signal()),
                  " after the last scene; the output was completed anyway");
      log_run_summary(s);
      write_run_report(s, ctx.comm);
      return 0;
    };
  });
}

}  // namespace mogras::app
