#pragma once
// The run's list of scenes: every scene gets a catalogue index (its position in sorted id
// order), which fixes its place in the output whatever rank processes it and whenever
// (docs/architecture.md, "Determinism").
#include <string>
#include <vector>

#include "mogras/config/run_config.hpp"
#include "mogras/parallel/comm.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::dataset {

struct SceneRef {
  std::size_t index = 0;   ///< position in the catalogue (= row order of the output)
  std::string id;          ///< "proc0003_00" or "scene0000_00"
  std::string location;    ///< ScanNet scene folder, or "procedural"
  double cost = 0.0;       ///< estimated work (vertex count), for partitioning
  std::uint8_t split = 0;  ///< 0 train, 1 val, 2 test (set by the run, splits.hpp)
};

struct SceneCatalog {
  std::string source;  ///< "procedural" or "scannet"
  std::vector<SceneRef> scenes;
};

/// Lists the scenes of the configuration (no geometry is built or read beyond PLY headers).
/// Serial; throws InputError for a missing root/list.
SceneCatalog build_catalog(const config::RunConfig& cfg);
/// Rank 0 builds the catalogue and broadcasts it, so every rank sees the same list even on
/// file systems with per-node views. An error (missing root or list) is raised on every rank
/// as a ConfigError carrying the InputError's message.
SceneCatalog build_catalog_collective(const config::RunConfig& cfg, const parallel::Comm& comm);
/// Loads (or generates) one scene of the catalogue.
scene::Scene load_scene(const SceneRef& ref, const config::RunConfig& cfg);

}  // namespace mogras::dataset
