#pragma once
// Internal to dataset/ (evaluation.cpp, baseline.cpp): the small tables of a mogras dataset
// that the benchmark reads whole on every rank, checked for consistency.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/config/run_config.hpp"
#include "mogras/dataset/run_resources.hpp"
#include "mogras/dataset/scene_rebuild.hpp"
#include "mogras/dataset/sequence_table.hpp"

namespace mogras::dataset {

struct Tables {
  config::RunConfig cfg;
  std::int64_t body_vertices = 0;
  SceneTable scenes;
  std::vector<std::string> object_id;
  SequenceTable seq;
  std::int64_t grasps = 0;
};

/// Throws NotOutputError (not a mogras output) or EvaluationError (tables missing, of unequal
/// length, or a kept sample referring to rows that do not exist).
Tables read_tables(const std::filesystem::path& path);

/// The kept samples of `split` ("train", "val", "test", "all"), in row order.
std::vector<std::size_t> split_samples(const Tables& t, const std::string& split);

/// The run's body model and object library as rebuilt now must have the file's vertex count
/// and object count (every row refers to them by index); EvaluationError naming `file`.
void check_rebuilt_body(const Tables& t, const body::BodyModel& model, const std::string& file);
void check_rebuilt_object_count(const Tables& t, const RunResources& res, const std::string& file);

}  // namespace mogras::dataset
