// libFuzzer target: the JSON readers. Every input goes to all of them:
//   - BABEL annotations (motion/babel.hpp, parse_babel_walks_text, in memory);
//   - the floor ground truth of procedural scenes (scene/floor_warp.hpp, FloorWarp::from_json);
//   - the ScanNet side files (scene/scannet.hpp, read_scannet_scene, which only takes a scene
//     folder): a folder in the scratch directory holds a fixed 4-vertex labels mesh and the
//     JSON files. An input without NUL bytes is read once as the segments file (with a valid
//     aggregation) and once as the aggregation (with valid segments); an input with NUL bytes
//     is split into segs.json NUL aggregation.json [NUL floor_truth.json [NUL axisAlignment
//     .txt]] and read as one scene (the .txt with apply_axis_alignment on; an empty part is an
//     absent file).
// Accepted output must satisfy the readers' rules (segment lengths, piece numbers, instance
// indices, finite values), and a floor warp must survive to_json + from_json.
// docs/robustness.md, "Fuzzing".
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "mogras/io/ply.hpp"
#include "mogras/motion/babel.hpp"
#include "mogras/scene/floor_warp.hpp"
#include "mogras/scene/labels.hpp"
#include "mogras/scene/scannet.hpp"

namespace {

using mogras::fuzz::accepts;
using namespace mogras;
namespace fs = std::filesystem;

void fuzz_babel(const std::string& text) {
  const motion::BabelOptions o;
  motion::BabelWalks w;
  if (!accepts([&] { w = motion::parse_babel_walks_text(text, "fuzz.json", o); })) return;
  for (const auto& f : w.failures) FUZZ_CHECK(f.file == "fuzz.json");
  for (std::size_t i = 0; i < w.segments.size(); ++i) {
    const auto& s = w.segments[i];
    FUZZ_CHECK(std::isfinite(s.start_t) && std::isfinite(s.end_t));
    FUZZ_CHECK(0 <= s.start_t && s.start_t < s.end_t);
    FUZZ_CHECK(s.end_t - s.start_t <= o.max_duration + 1e-9);
    FUZZ_CHECK(s.end_t - s.start_t >= o.min_duration - 1e-9);
    const bool first = i == 0 || w.segments[i - 1].sequence != s.sequence;
    FUZZ_CHECK(s.piece == (first ? 0 : w.segments[i - 1].piece + 1));
    if (!first) FUZZ_CHECK(w.segments[i - 1].end_t <= s.start_t);
  }
}

bool same_warp(const scene::FloorWarp& a, const scene::FloorWarp& b) {
  if (a.offset != b.offset || a.slope_x != b.slope_x || a.slope_y != b.slope_y ||
      a.noise_sigma != b.noise_sigma || a.waves.size() != b.waves.size() ||
      a.steps.size() != b.steps.size())
    return false;
  for (std::size_t i = 0; i < a.waves.size(); ++i) {
    const auto &x = a.waves[i], &y = b.waves[i];
    if (x.amplitude != y.amplitude || x.kx != y.kx || x.ky != y.ky || x.phase != y.phase)
      return false;
  }
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    const auto &x = a.steps[i], &y = b.steps[i];
    if (x.nx != y.nx || x.ny != y.ny || x.d != y.d || x.height != y.height || x.width != y.width)
      return false;
  }
  return true;
}

void fuzz_floor_warp(const std::string& text) {
  scene::FloorWarp w;
  if (!accepts([&] { w = scene::FloorWarp::from_json(text, "fuzz.json"); })) return;
  FUZZ_CHECK(w.is_finite() && w.noise_sigma >= 0);
  for (const auto& s : w.steps) FUZZ_CHECK(s.width >= 0);
  scene::FloorWarp again;
  FUZZ_CHECK(accepts([&] { again = scene::FloorWarp::from_json(w.to_json(), "again.json"); }));
  FUZZ_CHECK(same_warp(again, w));
}

// ---- ScanNet ------------------------------------------------------------------------------

constexpr const char* kId = "scene0000_00";
constexpr const char* kSegs = R"({"segIndices": [0, 0, 1, 1]})";
constexpr const char* kAggregation =
    R"({"segGroups": [{"id": 0, "objectId": 0, "segments": [1], "label": "chair"}]})";

// The scene folder with its labels mesh: two triangles, two floor vertices (NYU40 2), a
// chair (5) and a table (7).
const fs::path& scene_folder() {
  static const fs::path dir = [] {
    const fs::path d = mogras::fuzz::scratch_dir() / kId;
    fs::create_directories(d);
    geometry::TriMesh m;
    m.vertices = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(1, 1, 0.5f), Vec3f(0, 1, 0.5f)};
    m.faces = {{0, 1, 2}, {0, 2, 3}};
    const std::vector<double> labels = {2, 2, 5, 7};
    const io::PlyVertexProperty label{"label", io::PlyType::uint16, labels};
    io::write_ply(d / (std::string(kId) + "_vh_clean_2.labels.ply"), m,
                  std::span<const io::PlyVertexProperty>(&label, 1));
    return d;
  }();
  return dir;
}

// Writes (or, for a null part, removes) one side file of the scene.
void side_file(const std::string& suffix, const std::string_view* text) {
  const fs::path p = scene_folder() / (std::string(kId) + suffix);
  if (text) {
    mogras::fuzz::write_file(p, *text);
  } else {
    std::error_code ec;
    fs::remove(p, ec);
  }
}

void read_scene(std::string_view segs, std::string_view aggregation,
                const std::string_view* floor_truth, const std::string_view* txt) {
  side_file("_vh_clean_2.0.010000.segs.json", &segs);
  side_file(".aggregation.json", &aggregation);
  side_file(".floor_truth.json", floor_truth);
  side_file(".txt", txt);
  scene::ScanNetOptions opt;
  opt.apply_axis_alignment = txt != nullptr;
  scene::Scene s;
  if (!accepts([&] { s = scene::read_scannet_scene(scene_folder(), opt); })) return;
  const std::size_t V = s.num_vertices();
  FUZZ_CHECK(V == 4 && s.labels.size() == V);
  for (const auto& v : s.mesh.vertices) FUZZ_CHECK(v.allFinite());
  for (auto l : s.labels) FUZZ_CHECK(l < scene::nyu40::num_classes);
  FUZZ_CHECK(s.instance.empty() || s.instance.size() == V);
  for (auto i : s.instance)
    FUZZ_CHECK(i >= -1 && i < static_cast<std::int32_t>(s.instances.size()));
  for (const auto& in : s.instances) FUZZ_CHECK(in.nyu40 < scene::nyu40::num_classes);
  if (s.floor_truth) FUZZ_CHECK(s.floor_truth->is_finite());
}

void fuzz_scannet(std::string_view input) {
  const auto parts = mogras::fuzz::split_nul(input);
  if (parts.size() == 1) {
    read_scene(input, kAggregation, nullptr, nullptr);
    read_scene(kSegs, input, nullptr, nullptr);
    return;
  }
  // An empty third or fourth part: that file is absent.
  const auto optional = [&](std::size_t i) {
    return parts.size() > i && !parts[i].empty() ? &parts[i] : nullptr;
  };
  read_scene(parts[0], parts[1], optional(2), optional(3));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz_babel(text);
  fuzz_floor_warp(text);
  fuzz_scannet(text);
  return 0;
}
