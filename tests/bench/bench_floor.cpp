// Floor refinement: whole-scene time of refine_floor on a ~300k-vertex procedural room (9 x 8 m,
// fine floor) at 1 and 2 threads, and the ICP throughput (floor-vertex visits per second per
// core over all windows and iterations). Also a default-density room (~50k vertices).
#include <benchmark/benchmark.h>

#include <cstdio>

#include "mogras/scene/floor_refine.hpp"
#include "mogras/scene/procedural.hpp"

using namespace mogras;
using namespace mogras::scene;

namespace {

// A 9 x 8 m room with a 1.7 cm floor grid: about 300k vertices (printed by the benchmark).
const Scene& large_room() {
  static const Scene s = [] {
    ProceduralOptions po;
    po.room_x = {9.0, 9.0};
    po.room_y = {8.0, 8.0};
    po.floor_spacing = 0.017;
    return build_scene(make_room_spec(po, 1, 0));
  }();
  return s;
}

const Scene& default_room() {
  static const Scene s = build_scene(make_room_spec(ProceduralOptions{}, 1, 1));
  return s;
}

// A scan-like room (procedural.scan_like: 8 cm decimated floor, holes, clutter), as the
// numpy peer's comparison (tests/bench/floor_table1.py) uses them.
const Scene& scan_like_room() {
  static const Scene s = [] {
    ProceduralOptions po;
    po.scan_like = true;
    return build_scene(make_room_spec(po, 7, 5));
  }();
  return s;
}

void run(benchmark::State& state, const Scene& scene, const std::string& blend, int threads,
         double window_size = 0.5) {
  FloorRefineOptions o;
  o.window_size = window_size;
  o.window_stride = 0.7 * window_size;
  o.threads = threads;
  o.blend = *scene::floor_blend_from_string(blend);
  Scene s = scene;
  double total_s = 0, window_s = 0, visits = 0;
  std::size_t windows = 0, floor = 0;
  for (auto _ : state) {
    s.mesh.vertices = scene.mesh.vertices;  // not timed: manual time is the refinement's own
    const FloorRefineResult r = refine_floor(s, o);
    if (!r.applied) state.SkipWithError(r.skip_reason.c_str());
    state.SetIterationTime(r.seconds);
    total_s += r.seconds;
    window_s += r.seconds_windows;
    visits += double(r.point_iterations);
    windows = r.windows.size();
    floor = r.before.n;
  }
  state.counters["vertices"] = double(scene.num_vertices());
  state.counters["floor_vertices"] = double(floor);
  state.counters["windows"] = double(windows);
  // ICP throughput: floor-vertex visits (over all windows and iterations) per second of the
  // window phase, per core.
  state.counters["icp_visits_per_s_per_core"] = visits / window_s / double(threads);
  state.counters["window_phase_ms"] = 1e3 * window_s / double(state.iterations());
  state.counters["visits_per_refine"] = visits / double(state.iterations());
}

void BM_RefineFloor300k(benchmark::State& state) {
  run(state, large_room(), "vertical", int(state.range(0)));
}
BENCHMARK(BM_RefineFloor300k)->Arg(1)->Arg(2)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_RefineFloor300kRigid(benchmark::State& state) {
  run(state, large_room(), "rigid", int(state.range(0)));
}
BENCHMARK(BM_RefineFloor300kRigid)->Arg(1)->Arg(2)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_RefineFloorDefaultRoom(benchmark::State& state) {
  run(state, default_room(), "vertical", int(state.range(0)));
}
BENCHMARK(BM_RefineFloorDefaultRoom)
    ->Arg(1)
    ->Arg(2)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// Args: window size in cm (stride 0.7 of it), threads.
void BM_RefineFloorScanLike(benchmark::State& state) {
  run(state, scan_like_room(), "vertical", int(state.range(1)), 0.01 * double(state.range(0)));
}
BENCHMARK(BM_RefineFloorScanLike)
    ->Args({25, 1})
    ->Args({50, 1})
    ->Args({100, 1})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
