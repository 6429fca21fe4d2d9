// `mogras export OUTPUT.h5 -o EXPORT.h5 [--split test] [options]`: the frames of a run's kept
// sequences with a stable right-hand grasp and no scene intersection, with BEV height images
// and voxel crops around the object, for learned grasp models (dataset/gnet_export.hpp;
// docs/dataset.md, "Export for learned grasp models"). Exit status 0: written; 1: refused
// (no sequences, no frame meets the conditions, a scene that does not rebuild as stored);
// 2: not a mogras output, or bad options.
#include <sstream>

#include "../command.hpp"
#include "mogras/core/log.hpp"
#include "mogras/dataset/gnet_export.hpp"
#include "mogras/dataset/output_info.hpp"

namespace mogras::app {

void add_export_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand(
      "export",
      "Export the stable right-hand grasp frames of a run's output for learned grasp models "
      "(GNet++ data): SMPL-X parameters, object pose, BEV height images, voxel crops");
  struct Opts {
    std::string input, output;
    dataset::ExportOptions e;
    bool no_palm = false, all_poses = false;
  };
  auto o = std::make_shared<Opts>();
  auto& e = o->e;
  cmd->add_option("OUTPUT", o->input, "Output file of `mogras run` (.h5)")->required();
  cmd->add_option("-o,--output", o->output, "Export file to write (.h5)")->required();
  cmd->add_option("--split", e.split, "train, val, test or all")->capture_default_str();
  cmd->add_option("--min-hand-contacts", e.rule.min_hand_contacts,
                  "Right-hand vertices in contact with the object, at least")
      ->capture_default_str();
  cmd->add_option("--min-fingertips", e.rule.min_fingertips,
                  "Right fingertips touching the object, at least (or the palm)")
      ->capture_default_str();
  cmd->add_flag("--no-palm", o->no_palm,
                "The palm does not replace the fingertips in the contact condition");
  cmd->add_option("--max-hand-speed", e.rule.max_hand_speed,
                  "m/s: an infill frame is held when no right-hand vertex moves faster to "
                  "either neighbour")
      ->capture_default_str();
  cmd->add_option("--max-inside-fraction", e.rule.max_inside_fraction,
                  "Fraction of body vertices in occupied voxels, at most")
      ->capture_default_str();
  cmd->add_flag("--all-poses", o->all_poses,
                "Export every frame, also the held grasp's identical copies");
  cmd->add_option("--bev-size", e.crop.bev_size, "m: side of the BEV image")->capture_default_str();
  cmd->add_option("--bev-pixels", e.crop.bev_pixels, "Pixels per side of the BEV image")
      ->capture_default_str();
  cmd->add_option("--bev-top", e.crop.bev_top, "m: height the BEV rays start from")
      ->capture_default_str();
  cmd->add_option("--voxel-extent", e.crop.voxel_extent, "m: x y z size of the voxel crop")
      ->capture_default_str();
  cmd->add_option("--voxel-z-min", e.crop.voxel_z_min, "m: bottom of the voxel crop")
      ->capture_default_str();
  cmd->add_option("--compression", e.deflate, "Deflate level of the image and voxel datasets")
      ->capture_default_str();
  cmd->add_flag("--overwrite", e.overwrite, "Replace an existing export file");
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      o->e.rule.palm_counts = !o->no_palm;
      o->e.rule.distinct_poses = !o->all_poses;
      dataset::ExportSummary s;
      try {
        s = dataset::export_grasp_frames(o->input, o->output, o->e, ctx.comm);
      } catch (const dataset::NotOutputError& err) {
        if (ctx.comm.is_root()) log::error(err.what());
        return 2;
      } catch (const dataset::ExportError& err) {
        if (ctx.comm.is_root()) log::error(err.what());
        return 1;
      }
      std::ostringstream m;
      m << "export: " << s.frames[0] + s.frames[1] + s.frames[2] << " frames (train / val / test "
        << s.frames[0] << " / " << s.frames[1] << " / " << s.frames[2] << ") from "
        << s.sequences[0] + s.sequences[1] + s.sequences[2] << " of " << s.candidate_sequences
        << " kept sequences, " << s.scenes << " scenes rebuilt; of " << s.frames_seen
        << " frames rejected: contact " << s.rejected[0] << ", not held " << s.rejected[1]
        << ", scene " << s.rejected[2] << ", repeated pose " << s.rejected[3] << "; " << s.seconds
        << " s (set-up " << s.setup_seconds << " s, scenes " << s.scene_seconds
        << " s, frames and crops " << s.frame_seconds << " s, write " << s.write_seconds
        << " s) -> " << o->output;
      log::info(m.str());
      return 0;
    };
  });
}

}  // namespace mogras::app
