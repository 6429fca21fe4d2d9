// BVH clips: parsing and forward kinematics of the real CMU walk (31 joints, 278 frames at
// 120 fps), and retargeting it onto the built-in body (first pass only, and the full
// load: both passes, floor levelling, resampling). Time per source frame.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "mogras/body/skin.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/io/bvh.hpp"
#include "mogras/motion/bvh_clip.hpp"

#include "builtin_body.hpp"

using namespace mogras;

namespace {

const std::string& cmu_text() {
  static const std::string text = [] {
    const auto p =
        std::filesystem::path(MOGRAS_SHARED_DIR) / "data/real/motions/cmu_walk_example.bvh";
    std::ifstream in(p, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
  }();
  return text;
}

const test_support::BuiltinBody& builtin() {
  return test_support::builtin_body();
}

bool have_file(benchmark::State& state) {
  if (!cmu_text().empty()) return true;
  state.SkipWithError("../shared/data/real/motions/cmu_walk_example.bvh not present");
  return false;
}

void BM_ParseCmu(benchmark::State& state) {
  if (!have_file(state)) return;
  int frames = 0;
  for (auto _ : state) {
    const io::Bvh b = io::parse_bvh(cmu_text(), "cmu.bvh");
    frames = b.num_frames;
    benchmark::DoNotOptimize(b.values.data());
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames) * state.iterations(),
                                                  benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseCmu)->Unit(benchmark::kMillisecond);

void BM_ForwardKinematicsCmu(benchmark::State& state) {
  if (!have_file(state)) return;
  const io::Bvh b = io::parse_bvh(cmu_text(), "cmu.bvh");
  io::BvhPose pose;
  int f = 0;
  for (auto _ : state) {
    io::bvh_forward_kinematics(b, b.frame(f), pose);
    benchmark::DoNotOptimize(pose.positions.data());
    f = (f + 1) % b.num_frames;
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ForwardKinematicsCmu)->Unit(benchmark::kMicrosecond);

// state.range(0): 1 = both passes (default options), 0 = first pass only (contact_weight 0
// is not exposed by BvhClipOptions: floor off instead, which skips the floor work too).
void BM_RetargetCmu(benchmark::State& state) {
  if (!have_file(state)) return;
  const auto& body = builtin();
  const io::Bvh b = io::parse_bvh(cmu_text(), "cmu.bvh");
  motion::BvhClipOptions o;
  o.floor = state.range(0) != 0;
  motion::RetargetReport r;
  for (auto _ : state) {
    const motion::Clip c = motion::bvh_to_clip(b, body.model, body.groups, o, &r);
    benchmark::DoNotOptimize(c.frames.data());
  }
  state.counters["s/frame"] =
      benchmark::Counter(static_cast<double>(r.frames) * state.iterations(),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["iterations/frame"] = r.mean_iterations;
}
BENCHMARK(BM_RetargetCmu)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
