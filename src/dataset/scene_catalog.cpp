#include "mogras/dataset/scene_catalog.hpp"

#include "mogras/core/bytes.hpp"
#include "mogras/core/error.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/scene/centering.hpp"
#include "mogras/scene/procedural.hpp"
#include "mogras/scene/scannet.hpp"

namespace mogras::dataset {

SceneCatalog build_catalog(const config::RunConfig& cfg) {
  SceneCatalog cat;
  cat.source = cfg.scenes.source;
  if (cfg.scenes.source == "procedural") {
    const auto opt = procedural_options(cfg);
    for (std::int64_t i = 0; i < cfg.scenes.count; ++i) {
      const auto spec =
          scene::make_room_spec(opt, static_cast<std::uint64_t>(cfg.run.seed), static_cast<int>(i));
      cat.scenes.push_back({static_cast<std::size_t>(i), spec.id, "procedural",
                            static_cast<double>(scene::estimated_vertex_count(spec))});
    }
  } else {
    const auto dirs = scene::find_scannet_scenes(cfg.scenes.root, cfg.scenes.list);
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      double cost = 0;
      try {
        cost = static_cast<double>(scene::scannet_vertex_count(dirs[i]));
      } catch (const Error&) {
        cost = 0;  // unreadable header: the scene fails (and is recorded) when loaded
      }
      cat.scenes.push_back({i, dirs[i].filename().string(), dirs[i].string(), cost});
    }
  }
  if (cfg.scenes.max_scenes > 0 &&
      cat.scenes.size() > static_cast<std::size_t>(cfg.scenes.max_scenes))
    cat.scenes.resize(static_cast<std::size_t>(cfg.scenes.max_scenes));
  return cat;
}

SceneCatalog build_catalog_collective(const config::RunConfig& cfg, const parallel::Comm& comm) {
  std::string error;
  ByteWriter w;
  if (comm.is_root()) {
    try {
      const auto cat = build_catalog(cfg);
      w.put(cat.source);
      w.put<std::uint64_t>(cat.scenes.size());
      for (const auto& s : cat.scenes) {
        w.put<std::uint64_t>(s.index);
        w.put(s.id);
        w.put(s.location);
        w.put(s.cost);
      }
    } catch (const Error& e) {
      error = e.what();
    }
  }
  comm.broadcast(error);
  // The same error on every rank: reported once, and the run ends cleanly (no abort).
  if (!error.empty()) throw ConfigError("cannot list the scenes: " + error);
  comm.broadcast_bytes(w.bytes());
  ByteReader rd(w.bytes());
  SceneCatalog cat;
  rd.get(cat.source);
  const auto n = rd.get<std::uint64_t>();
  cat.scenes.resize(n);
  for (auto& s : cat.scenes) {
    s.index = rd.get<std::uint64_t>();
    rd.get(s.id);
    rd.get(s.location);
    s.cost = rd.get<double>();
  }
  return cat;
}

scene::Scene load_scene(const SceneRef& ref, const config::RunConfig& cfg) {
  if (ref.location == "procedural") {
    auto s = scene::build_scene(scene::make_room_spec(procedural_options(cfg),
                                                      static_cast<std::uint64_t>(cfg.run.seed),
                                                      static_cast<int>(ref.index)));
    // The same convention as for scans read from disk (and as synth-scenes + scannet gives).
    if (cfg.scenes.center_on_floor) scene::center_on_floor(s);
    return s;
  }
  return scene::read_scannet_scene(ref.location, scannet_options(cfg));
}

}  // namespace mogras::dataset
