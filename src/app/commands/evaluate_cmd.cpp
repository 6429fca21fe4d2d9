// `mogras evaluate DATASET.h5 [--self] [--predictions PRED.h5] [--split test] [-o REPORT.json]
// [--csv SAMPLES.csv] [--strict]`: the grasp benchmark (the MOGRAS paper's Table 4) of a mogras
// dataset's split, for its own grasps and the methods of a predictions file
// (dataset/evaluation.hpp; docs/evaluation.md). Exit status 0: scored (skipped samples are
// listed); 1: refused (no sample in the split, an unusable predictions file, a scene that does
// not rebuild as stored, --strict with a skipped sample); 2: not a mogras output, bad options.
//
// `mogras baseline DATASET.h5 -o PRED.h5 [--split test]`: the scene-agnostic ablation as a
// predictions file (dataset/baseline.hpp).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../command.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/dataset/baseline.hpp"
#include "mogras/dataset/evaluation.hpp"
#include "mogras/dataset/output_info.hpp"
#include "mogras/dataset/predictions.hpp"

namespace mogras::app {

namespace {

/// Writes `text` to `path` through a temporary file and a rename; false (and an error
/// message) when that fails.
bool write_text(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) {
      log::error(path + ": cannot write the report (" + tmp + ")");
      std::remove(tmp.c_str());
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    log::error(path + ": cannot write the report: " + ec.message());
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace

void add_evaluate_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand(
      "evaluate",
      "Score grasps on a split of a mogras dataset with the MOGRAS paper's metrics (Table 4): "
      "the dataset's own (--self) and those of a predictions file");
  struct Opts {
    std::string input, predictions, json, csv;
    dataset::EvaluateOptions e;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("DATASET", o->input, "Output file of `mogras run` (.h5)")->required();
  cmd->add_option("--predictions", o->predictions,
                  "Predictions file: SMPL-X grasps per method and sample (docs/evaluation.md)");
  cmd->add_flag("--self", o->e.self, "Score the dataset's own grasps (method `dataset`)");
  cmd->add_option("--split", o->e.split, "train, val, test or all")->capture_default_str();
  cmd->add_option("-o,--json", o->json, "Write the report as JSON");
  cmd->add_option("--csv", o->csv, "Write one row per scored sample and method as CSV");
  cmd->add_flag("--strict", o->e.strict, "Fail when any sample is skipped");
  cmd->add_option("--max-root-distance", o->e.max_root_distance,
                  "m: a grasp whose root is farther from the object is skipped")
      ->capture_default_str();
  cmd->add_option("--threads", o->e.threads, "OpenMP threads per rank (0: OpenMP's default)")
      ->capture_default_str();
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      o->e.predictions = o->predictions;
      dataset::EvaluationReport rep;
      try {
        rep = dataset::evaluate_grasps(o->input, o->e, ctx.comm);
      } catch (const dataset::NotOutputError& err) {
        if (ctx.comm.is_root()) log::error(err.what());
        return 2;
      } catch (const dataset::PredictionsError& err) {
        if (ctx.comm.is_root()) log::error(err.what());
        return 1;
      } catch (const dataset::EvaluationError& err) {
        if (ctx.comm.is_root()) log::error(err.what());
        return 1;
      }
      if (!ctx.comm.is_root()) return 0;
      std::fputs(dataset::format_table(rep).c_str(), stdout);
      std::fflush(stdout);
      bool ok = true;
      if (!o->json.empty()) ok = write_text(o->json, dataset::report_json(rep)) && ok;
      if (!o->csv.empty()) ok = write_text(o->csv, dataset::report_csv(rep)) && ok;
      std::size_t skipped = 0;
      for (const auto& m : rep.methods) skipped += m.skipped.size();
      std::ostringstream m;
      m << "evaluate: " << rep.scored << " grasps of " << rep.methods.size() << " method(s) on "
        << rep.split_samples << " samples of split " << rep.split << ", " << skipped << " skipped; "
        << rep.scenes << " scenes rebuilt; " << rep.seconds << " s (set-up " << rep.setup_seconds
        << " s, scenes " << rep.scene_seconds << " s, scoring " << rep.score_seconds << " s)";
      log::info(m.str());
      return ok ? 0 : 1;
    };
  });

  auto* base = app.add_subcommand(
      "baseline",
      "Write the scene-agnostic ablation (the dataset's grasp synthesis without the body-scene "
      "terms and with scene-blind selection) as a predictions file for `mogras evaluate`");
  struct BaseOpts {
    std::string input, output;
    dataset::BaselineOptions b;
  };
  auto bo = std::make_shared<BaseOpts>();
  base->add_option("DATASET", bo->input, "Output file of `mogras run` (.h5)")->required();
  base->add_option("-o,--output", bo->output, "Predictions file to write (.h5)")->required();
  base->add_option("--split", bo->b.split, "train, val, test or all")->capture_default_str();
  base->add_flag("--overwrite", bo->b.overwrite, "Replace an existing predictions file");
  base->callback([&ctx, bo] {
    ctx.action = [&ctx, bo] {
      dataset::BaselineSummary s;
      try {
        s = dataset::write_scene_agnostic_baseline(bo->input, bo->output, bo->b, ctx.comm);
      } catch (const dataset::NotOutputError& err) {
        if (ctx.comm.is_root()) log::error(err.what());
        return 2;
      } catch (const dataset::EvaluationError& err) {
        if (ctx.comm.is_root()) log::error(err.what());
        return 1;
      }
      std::ostringstream m;
      m << "baseline: " << s.grasps << " scene-agnostic grasps (" << s.successes
        << " meeting the hard limits without the scene) for split " << bo->b.split << "; "
        << s.seconds << " s -> " << bo->output;
      log::info(m.str());
      return 0;
    };
  });
}

}  // namespace mogras::app
