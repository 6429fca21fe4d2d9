// `mogras report OUTPUT.h5 [-o REPORT.html] [--previews N]`: the run report, a self-contained
// HTML page (dataset/report.hpp, docs/pictures.md); also written at the end of `mogras run`
// and `mogras merge` (run.report). Previews are shared among the MPI ranks.
#include "../command.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/dataset/output_info.hpp"
#include "mogras/dataset/report.hpp"

namespace mogras::app {

void write_run_report(const dataset::RunSummary& s, const parallel::Comm& comm) {
  if (!s.report || s.shard) return;
  const auto html = dataset::default_report_path(s.output);
  dataset::ReportOptions opt;
  opt.previews = s.report_previews;
  try {
    Stopwatch t;
    const auto info = dataset::write_report(s.output, html, opt, comm, s.body.get());
    if (comm.is_root()) {
      log::info("report: ", html.string(), " (", info.previews, " previews, ", t.seconds(), " s)");
      for (const auto& e : info.preview_errors) log::warn("report: preview ", e);
    }
  } catch (const std::exception& e) {
    // The dataset is written; a report that cannot be is worth a warning, not a failure.
    if (comm.is_root()) log::warn("report: ", html.string(), " not written: ", e.what());
  }
}

void add_report_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand(
      "report", "Write the run report of an output file: one self-contained HTML page");
  struct Opts {
    std::string file, out;
    dataset::ReportOptions report;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("OUTPUT", o->file, "Output file of `mogras run` (.h5)")->required();
  cmd->add_option("-o,--output", o->out,
                  "The HTML file (default: next to the output, demo.h5 -> demo.report.html)");
  cmd->add_option("--previews", o->report.previews,
                  "Rendered previews: the first kept sequence as a strip, then successful "
                  "grasps, one per scene first (0 .. 12)");
  cmd->add_option("--width", o->report.width, "Width of each preview view in pixels");
  cmd->add_option("--height", o->report.height, "Height of each preview view in pixels");
  cmd->footer("Example: mogras report output/demo.h5 && chromium output/demo.report.html");
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      dataset::validate(o->report);  // ConfigError (status 2) before any work
      const std::filesystem::path html =
          o->out.empty() ? dataset::default_report_path(o->file) : std::filesystem::path(o->out);
      Stopwatch t;
      dataset::ReportInfo info;
      try {
        info = dataset::write_report(o->file, html, o->report, ctx.comm);
      } catch (const dataset::NotOutputError& e) {
        throw ConfigError(e.what());
      }
      if (ctx.comm.is_root()) {
        log::info(html.string(), ": ", info.bytes, " bytes, ", info.previews, " previews (",
                  t.seconds(), " s)");
        for (const auto& e : info.preview_errors) log::warn("preview ", e);
      }
      return 0;
    };
  });
}

}  // namespace mogras::app
