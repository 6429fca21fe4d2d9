// Walking clips: procedural walk generation per clip (footprint plan, pelvis height, two-bone
// leg IK and axis-angle conversion for every frame) on the built-in body, for clip durations
// of 1, 2 and 4 s at 30 fps, straight and turning. The body is built once (not timed).
#include <benchmark/benchmark.h>

#include "mogras/body/skin.hpp"
#include "mogras/motion/gait.hpp"

#include "builtin_body.hpp"

using namespace mogras;

namespace {

const body::BodyModel& model() {
  return test_support::builtin_body().model;
}

void BM_make_walk(benchmark::State& state) {
  motion::GaitOptions o;
  o.duration = static_cast<double>(state.range(0));
  o.turn_rate = state.range(1) ? 0.4 : 0.0;
  const body::BodyModel& m = model();
  int frames = 0;
  for (auto _ : state) {
    const motion::Clip c = motion::make_walk(m, o);
    frames = c.num_frames();
    benchmark::DoNotOptimize(c.frames.data());
  }
  state.counters["frames"] = frames;
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(frames), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_make_walk)
    ->ArgsProduct({{1, 2, 4}, {0, 1}})
    ->ArgNames({"seconds", "turning"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
