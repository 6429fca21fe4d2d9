#pragma once
// Each subcommand lives in its own file under src/app/commands/ and registers itself here:
// it adds a CLI11 subcommand and, when chosen, stores the function to run in `action`.
#include <CLI/CLI.hpp>
#include <functional>

#include "mogras/dataset/pipeline.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::app {

struct Context {
  parallel::Comm comm;
  std::function<int()> action;  ///< set by the chosen subcommand's callback
};

void add_run_command(CLI::App& app, Context& ctx);
void add_config_command(CLI::App& app, Context& ctx);
void add_synth_scenes_command(CLI::App& app, Context& ctx);
void add_refine_floor_command(CLI::App& app, Context& ctx);
void add_make_body_command(CLI::App& app, Context& ctx);
void add_info_command(CLI::App& app, Context& ctx);
void add_export_command(CLI::App& app, Context& ctx);
void add_evaluate_command(CLI::App& app, Context& ctx);
void add_merge_command(CLI::App& app, Context& ctx);
void add_render_command(CLI::App& app, Context& ctx);
void add_report_command(CLI::App& app, Context& ctx);

/// The summary lines of `mogras run` and `mogras merge` (rank 0 logs them).
void log_run_summary(const dataset::RunSummary& s);
/// The run report next to the output (run.report; not for shard runs). Collective; a report
/// that cannot be written is a warning.
void write_run_report(const dataset::RunSummary& s, const parallel::Comm& comm);

}  // namespace mogras::app
