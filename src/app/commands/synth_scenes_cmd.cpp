// `mogras synth-scenes OUTDIR --count N --seed S`: writes built-in procedural rooms in the
// ScanNet v2 layout (readable by the ScanNet loader), with the floor-warp ground truth.
#include <cstdio>

#include "../command.hpp"
#include "mogras/config/load.hpp"
#include "mogras/core/log.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/parallel/partition.hpp"
#include "mogras/scene/procedural.hpp"
#include "mogras/scene/scannet.hpp"

namespace mogras::app {

void add_synth_scenes_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand(
      "synth-scenes", "Write procedural rooms in the ScanNet v2 layout (ground truth included)");
  struct Opts {
    std::string outdir;
    std::int64_t count = 8;
    std::int64_t seed = 1;
    std::vector<std::string> overrides;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("OUTDIR", o->outdir, "Folder to create the scene folders in")->required();
  cmd->add_option("--count", o->count, "Number of rooms")->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", o->seed, "Seed (the same seed and index give the same room)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--set", o->overrides,
                  "Override a [procedural] key, e.g. procedural.noise_sigma=0");
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      auto overrides = o->overrides;
      overrides.push_back("run.seed=" + std::to_string(o->seed));
      const auto cfg = config::parse_config("", "synth-scenes", overrides);
      const auto opt = dataset::procedural_options(cfg);
      // Rooms are independent: ranks take every P-th one.
      for (std::int64_t i = ctx.comm.rank(); i < o->count; i += ctx.comm.size()) {
        const auto spec =
            scene::make_room_spec(opt, static_cast<std::uint64_t>(o->seed), static_cast<int>(i));
        const auto s = scene::build_scene(spec);
        scene::write_scannet_scene(s, o->outdir);
        log::debug("wrote ", s.id, " (", s.num_vertices(), " vertices)");
      }
      ctx.comm.barrier();
      log::info("wrote ", o->count, " procedural scenes to ", o->outdir);
      return 0;
    };
  });
}

}  // namespace mogras::app
