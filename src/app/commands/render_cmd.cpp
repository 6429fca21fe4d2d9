// `mogras render OUTPUT.h5 --grasp ROW... | --sequence ROW... | --scene ROW... -o PATH`:
// rendered previews of samples (dataset/preview.hpp, docs/pictures.md). One row: -o is the PNG
// file; several: -o is a folder and each picture is <kind>-<row>.png. Pictures are shared
// among the MPI ranks (round-robin), each rendered with the rank's OpenMP threads.
#include <filesystem>
#include <optional>

#include "../command.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/dataset/output_info.hpp"
#include "mogras/dataset/preview.hpp"
#include "mogras/viz/png.hpp"

namespace mogras::app {

void add_render_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand(
      "render", "Render previews of grasps, sequences or scenes of an output file (PNG)");
  struct Opts {
    std::string file, out, export_dir, format = "ply";
    double scene_crop = 0.0;
    std::vector<std::int64_t> grasps, sequences, scenes;
    dataset::PreviewOptions preview;
    bool no_cutaway = false, no_shadows = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("OUTPUT", o->file, "Output file of `mogras run` (.h5)")->required();
  auto* g = cmd->add_option("--grasp", o->grasps, "Rows of /grasps: three views each");
  auto* q = cmd->add_option("--sequence", o->sequences,
                            "Rows of /sequences: a strip of frames each (--frames), or one "
                            "frame in three views (--frame)");
  auto* s = cmd->add_option("--scene", o->scenes, "Rows of /scenes: the room, no body");
  g->excludes(q)->excludes(s);
  q->excludes(s);
  auto* png = cmd->add_option("-o,--output", o->out,
                              "The PNG file (one row), or a folder for <kind>-<row>.png (several)");
  auto* exp = cmd->add_option("--export", o->export_dir,
                              "Write the meshes instead (Blender, MeshLab): DIR/body, object, "
                              "scene_crop (one row), or DIR/<kind>-<row>/ (several); a sequence "
                              "as body_0000, body_0001, ... of every frame");
  png->excludes(exp);
  cmd->add_option("--format", o->format,
                  "Mesh format of --export: ply (binary), obj, or xdmf (DIR/sample.xmf + "
                  "sample.h5 for ParaView: scene, refined floor, object, body; a sequence as a "
                  "time series)");
  cmd->add_option("--scene-crop", o->scene_crop,
                  "With --export: also the scene faces within this many metres of the body and "
                  "object (0: none)");
  cmd->add_option("--frames", o->preview.frames, "Frames in a sequence strip (1 .. 32)");
  cmd->add_option("--frame", o->preview.frame, "One frame of the sequence, in three views");
  cmd->add_option("--width", o->preview.width, "Width of each view in pixels");
  cmd->add_option("--height", o->preview.height, "Height of each view in pixels");
  cmd->add_option("--samples", o->preview.samples, "n x n rays per pixel (1 .. 4)");
  cmd->add_flag("--no-cutaway", o->no_cutaway, "Keep the walls between the camera and the body");
  cmd->add_flag("--no-shadows", o->no_shadows, "No shadows");
  cmd->add_option("--colours", o->preview.colours,
                  "The scene's colours: semantic (by NYU40 class, the default) or scan (the "
                  "scan's vertex colours)");
  cmd->footer("Example: mogras render output/demo.h5 --grasp 0 -o grasp0.png");
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      dataset::PreviewOptions opt = o->preview;
      opt.cutaway = !o->no_cutaway;
      opt.shadows = !o->no_shadows;
      std::vector<std::int64_t> rows = o->grasps;
      opt.kind = "grasp";
      if (!o->sequences.empty()) rows = o->sequences, opt.kind = "sequence";
      if (!o->scenes.empty()) rows = o->scenes, opt.kind = "scene";
      if (rows.empty())
        throw ConfigError("mogras render: give --grasp, --sequence or --scene rows");
      opt.row = rows.front();
      dataset::validate(opt);  // ConfigError before any work
      if (o->out.empty() && o->export_dir.empty())
        throw ConfigError("mogras render: give -o FILE.png (a picture) or --export DIR (meshes)");
      const bool meshes = !o->export_dir.empty();
      if (meshes && o->format != "ply" && o->format != "obj" && o->format != "xdmf")
        throw ConfigError("mogras render --format " + o->format + ": expected ply, obj or xdmf");
      const bool folder = rows.size() > 1;
      namespace fs = std::filesystem;
      if (folder && ctx.comm.is_root() && !meshes) fs::create_directories(o->out);
      ctx.comm.barrier();
      int failed = 0;
      std::optional<body::BodyModel> body;  // built once per rank (seconds for the built-in one)
      for (std::size_t k = static_cast<std::size_t>(ctx.comm.rank()); k < rows.size();
           k += static_cast<std::size_t>(ctx.comm.size())) {
        opt.row = rows[k];
        const fs::path out =
            folder ? fs::path(o->out) / (opt.kind + "-" + std::to_string(opt.row) + ".png")
                   : fs::path(o->out);
        try {
          Stopwatch t;
          if (!body && opt.kind != "scene") body.emplace(dataset::preview_body(o->file));
          const body::BodyModel* model = body ? &*body : nullptr;
          if (meshes) {
            const fs::path dir =
                folder ? fs::path(o->export_dir) / (opt.kind + "-" + std::to_string(opt.row))
                       : fs::path(o->export_dir);
            const auto info =
                dataset::export_sample(o->file, opt, dir, o->format, o->scene_crop, model);
            log::info(dir.string(), ": ", info.scene_id, ", ", info.caption, " (", t.seconds(),
                      " s)");
            continue;
          }
          dataset::PreviewInfo info;
          const viz::Image img = dataset::render_preview(o->file, opt, &info, model);
          viz::write_png(out, img);
          log::info(out.string(), ": ", info.scene_id, ", ", info.caption, " (", img.width(), " x ",
                    img.height(), ", ", t.seconds(), " s)");
        } catch (const dataset::NotOutputError& e) {
          throw ConfigError(e.what());  // the same for every row: stop (exit status 2)
        } catch (const ConfigError&) {
          throw;
        } catch (const std::exception& e) {
          log::error(out.string(), ": not rendered: ", e.what());
          ++failed;
        }
      }
      const auto all = ctx.comm.allreduce(static_cast<std::int64_t>(failed), parallel::Op::sum);
      return all == 0 ? 0 : 1;
    };
  });
}

}  // namespace mogras::app
