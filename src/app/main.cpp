// mogras: init -> parse -> run -> finalize. All work is in the library (mogras_core).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "command.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/version.hpp"
#include "mogras/parallel/comm.hpp"

int main(int argc, char** argv) {
  mogras::parallel::Environment mpi(argc, argv);
  mogras::app::Context ctx{mogras::parallel::Comm::world(), {}};
  auto& comm = ctx.comm;

  CLI::App app{"mogras: human motion ending in a grasp, in 3D indoor scenes (SPMD solver)",
               "mogras"};
  app.set_version_flag("--version",
                       "mogras " + mogras::version() + " (commit " + mogras::git_commit() + ")");
  bool quiet = false, verbose = false;
  app.add_flag("-q,--quiet", quiet, "Print only warnings and errors");
  app.add_flag("-v,--verbose", verbose, "Print debugging detail");
  app.require_subcommand(1);
  app.fallthrough();  // -q / -v also after the subcommand
  mogras::app::add_run_command(app, ctx);
  mogras::app::add_config_command(app, ctx);
  mogras::app::add_synth_scenes_command(app, ctx);
  mogras::app::add_refine_floor_command(app, ctx);
  mogras::app::add_make_body_command(app, ctx);
  mogras::app::add_info_command(app, ctx);
  mogras::app::add_export_command(app, ctx);
  mogras::app::add_evaluate_command(app, ctx);
  mogras::app::add_merge_command(app, ctx);
  mogras::app::add_render_command(app, ctx);
  mogras::app::add_report_command(app, ctx);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help, version and usage errors: identical on every rank, printed once.
    const int rc = comm.is_root() ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 2);
    return rc;
  }
  mogras::log::init(comm.rank(), comm.size(),
                    quiet     ? mogras::log::Level::quiet
                    : verbose ? mogras::log::Level::verbose
                              : mogras::log::Level::normal);
  try {
    return ctx.action ? ctx.action() : 0;
  } catch (const mogras::EmptyRunError& e) {
    // Decided from reduced counts, identical on every rank: report once, no output written.
    if (comm.is_root()) mogras::log::error(e.what());
    return 3;
  } catch (const mogras::InterruptedError& e) {
    // Decided from reduced counts after every rank committed its scenes: report once.
    if (comm.is_root()) mogras::log::error(e.what());
    return 4;
  } catch (const mogras::ConfigError& e) {
    // Configuration errors are raised identically on every rank: report once, exit cleanly.
    if (comm.is_root()) mogras::log::error(e.what());
    return 2;
  } catch (const std::exception& e) {
    mogras::log::error(e.what());
    if (comm.size() > 1) comm.abort(1);  // other ranks may be waiting in a collective
    return 1;
  }
}
