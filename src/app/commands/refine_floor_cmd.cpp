// `mogras refine-floor SCENE_DIR_OR_PLY... [-o OUTDIR] [--set key=value ...]`: floor
// refinement on its own. Writes each refined scene in the ScanNet layout with a per-scene
// report, and prints the paper's Table 1 statistics before and after.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "../command.hpp"
#include "mogras/config/load.hpp"
#include "mogras/core/bytes.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/io/ply.hpp"
#include "mogras/scene/centering.hpp"
#include "mogras/scene/floor_refine.hpp"
#include "mogras/scene/floor_table.hpp"
#include "mogras/scene/scannet.hpp"
#include "mogras/viz/floor_map.hpp"
#include "mogras/viz/png.hpp"

namespace mogras::app {

namespace {

namespace fs = std::filesystem;

/// A ScanNet scene folder, a `<id>_vh_clean_2.labels.ply` inside one, or any PLY mesh with
/// a `label` vertex property (NYU40 ids).
scene::Scene load_input(const fs::path& in, const config::RunConfig& cfg) {
  const auto opt = dataset::scannet_options(cfg);
  if (fs::is_directory(in)) return scene::read_scannet_scene(in, opt);
  const std::string name = in.filename().string();
  const std::string suffix = "_vh_clean_2.labels.ply";
  if (name.size() > suffix.size() && name.ends_with(suffix) &&
      in.parent_path().filename().string() == name.substr(0, name.size() - suffix.size()))
    return scene::read_scannet_scene(in.parent_path(), opt);
  io::require_regular_file(in);
  const std::string label = "label";
  auto pm = io::read_ply_mesh(in, std::span<const std::string>(&label, 1));
  scene::Scene s;
  s.id = in.stem().string();
  s.source = in.string();
  s.mesh = std::move(pm.mesh);
  for (double l : pm.vertex_columns[0]) {
    const bool ok = l >= 0 && l < scene::nyu40::num_classes && l == static_cast<int>(l);
    s.labels.push_back(ok ? static_cast<scene::Label>(l) : scene::Label{0});
    s.invalid_label_count += ok ? 0 : 1;
  }
  if (opt.center_on_floor) scene::center_on_floor(s);
  return s;
}

struct Outcome {
  std::int64_t index = 0;
  std::string id, error;
  scene::FloorStats before, after;
  std::int64_t windows = 0, interpolated = 0;
  double seconds = 0;
};

void put(ByteWriter& w, const Outcome& o) {
  w.put(o.index);
  w.put(o.id);
  w.put(o.error);
  w.put(o.before);
  w.put(o.after);
  w.put(o.windows);
  w.put(o.interpolated);
  w.put(o.seconds);
}

Outcome get(ByteReader& r) {
  Outcome o;
  o.index = r.get<std::int64_t>();
  r.get(o.id);
  r.get(o.error);
  o.before = r.get<scene::FloorStats>();
  o.after = r.get<scene::FloorStats>();
  o.windows = r.get<std::int64_t>();
  o.interpolated = r.get<std::int64_t>();
  o.seconds = r.get<double>();
  return o;
}

}  // namespace

void add_refine_floor_command(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand(
      "refine-floor", "Refine scan floors (windowed piecewise-rigid ICP) and print Table 1");
  struct Opts {
    std::vector<std::string> inputs;
    std::string outdir, config, plot;
    std::vector<std::string> overrides;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("SCENE_DIR_OR_PLY", o->inputs,
                  "ScanNet scene folders, their *_vh_clean_2.labels.ply, or PLY meshes with a "
                  "'label' vertex property")
      ->required();
  cmd->add_option("-o,--output", o->outdir,
                  "Write each refined scene there (ScanNet layout) with <id>.floor_report.json");
  cmd->add_option("--plot", o->plot,
                  "Write <id>.floor.png there: a top view of the floor height before and after, "
                  "with the windows (docs/pictures.md)");
  cmd->add_option("--config", o->config, "Take [floor] and [scenes] keys from this TOML file");
  cmd->add_option("--set", o->overrides,
                  "Override a key, e.g. floor.window_size=1.5 or scenes.center_on_floor=false");
  cmd->footer("Statistics are of the z of floor vertices (labels 2, 20); see docs/scenes.md.");
  cmd->callback([&ctx, o] {
    ctx.action = [&ctx, o] {
      const auto cfg = o->config.empty()
                           ? config::parse_config("", "refine-floor", o->overrides)
                           : config::load_config_collective(ctx.comm, o->config, o->overrides);
      // Invalid options stop the command (ConfigError, exit status 2) before any scene is read.
      const auto fopt = dataset::floor_options(cfg);
      scene::validate(fopt);
      scene::validate(dataset::scannet_options(cfg));
      if (!o->plot.empty()) {
        std::error_code ec;
        fs::create_directories(o->plot, ec);
        if (ec || !fs::is_directory(o->plot))
          throw ConfigError("--plot " + o->plot + ": cannot create the folder" +
                            (ec ? ": " + ec.message() : ""));
      }
      ByteWriter mine;
      for (std::size_t i = static_cast<std::size_t>(ctx.comm.rank()); i < o->inputs.size();
           i += static_cast<std::size_t>(ctx.comm.size())) {
        Outcome out;
        out.index = static_cast<std::int64_t>(i);
        out.id = o->inputs[i];
        try {
          auto s = load_input(o->inputs[i], cfg);
          out.id = s.id;
          log::SceneScope scope(s.id);
          geometry::TriMesh unrefined;
          if (!o->plot.empty()) unrefined = s.mesh;
          const auto r = scene::refine_floor(s, fopt);
          out.before = r.before;
          out.after = r.after;
          out.windows = static_cast<std::int64_t>(r.windows.size());
          out.interpolated = static_cast<std::int64_t>(r.interpolated_windows);
          out.seconds = r.seconds;
          if (!r.applied) throw Error(r.skip_reason);
          if (!o->plot.empty()) {
            viz::FloorMapOptions po;
            po.title = s.id;
            viz::write_png(fs::path(o->plot) / (s.id + ".floor.png"),
                           viz::floor_map(unrefined, s.mesh, s.labels, r, po));
          }
          if (!o->outdir.empty()) {
            s.floor_truth.reset();  // describes the unrefined scan
            scene::write_scannet_scene(s, o->outdir);
            io::write_file_atomic(fs::path(o->outdir) / s.id / (s.id + ".floor_report.json"),
                                  scene::floor_report_json(s.id, fopt, r));
          }
        } catch (const std::exception& e) {
          out.error = e.what();
          log::warn(o->inputs[i], ": not refined: ", e.what());
        }
        put(mine, out);
      }
      const auto all = ctx.comm.gatherv_bytes(mine.bytes());
      if (!ctx.comm.is_root()) return 0;
      std::vector<Outcome> outcomes;
      for (const auto& block : all) {
        ByteReader r(block);
        while (!r.done()) outcomes.push_back(get(r));
      }
      std::sort(outcomes.begin(), outcomes.end(),
                [](const Outcome& a, const Outcome& b) { return a.index < b.index; });
      std::vector<scene::FloorStats> before, after;
      std::printf("%-24s %9s %10s %10s %10s %10s %9s %8s\n", "scene", "floor_v", "|z| before",
                  "std before", "|z| after", "std after", "windows", "ms");
      int failed = 0;
      for (const auto& c : outcomes) {
        if (!c.error.empty()) {
          std::printf("%-24s not refined: %s\n", c.id.c_str(), c.error.c_str());
          ++failed;
          continue;
        }
        before.push_back(c.before);
        after.push_back(c.after);
        std::printf("%-24s %9zu %10.5f %10.5f %10.5f %10.5f %5lld/%-3lld %8.1f\n", c.id.c_str(),
                    c.after.n, c.before.mean_abs_z, c.before.std_z, c.after.mean_abs_z,
                    c.after.std_z, static_cast<long long>(c.interpolated),
                    static_cast<long long>(c.windows), 1e3 * c.seconds);
      }
      std::printf(
          "\n%s",
          scene::format_floor_table(scene::floor_table(before), scene::floor_table(after)).c_str());
      std::fflush(stdout);
      return failed == 0 ? 0 : 1;
    };
  });
}

}  // namespace mogras::app
