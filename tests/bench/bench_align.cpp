// Walk-to-scene alignment (motion/alignment.hpp) in typical procedural rooms (default
// ProceduralOptions, floor refined, 2 cm collision fields) with the built-in body and a
// 120-frame procedural walk (motion/gait.hpp, 0.7 m/s):
// - BM_Candidates: every candidate of every (receptacle, clip) pair evaluated (pool never
//   full), one thread: candidates per second per core, with the rejection mix.
// - BM_AlignClip: align_clip with the default options (pool of 12, 3 kept), one thread: time
//   to align the clip to one receptacle and the time per accepted alignment.
// - BM_FullCheck: the complete check (every vertex of every frame, with diagnostics) of one
//   accepted candidate, with and without part culling.
// - BM_PrepareClip, BM_FreeSpaceMap: the per-clip and per-scene precomputation (the map with
//   the default rules and, /1, with the rules before issue 13).
#include <benchmark/benchmark.h>

#include <time.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "mogras/body/skin.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/gait.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/floor_refine.hpp"
#include "mogras/scene/procedural.hpp"
#include "mogras/scene/receptacles.hpp"

#include "builtin_body.hpp"

using namespace mogras;
using namespace mogras::motion;

namespace {

constexpr int kRooms = 4;

// CPU time of the calling thread (the machine is shared: wall time is not per core).
double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

const test_support::BuiltinBody& the_body() {
  return test_support::builtin_body();
}

// 120 frames (3.97 s at 30 fps) of the procedural gait at 0.7 m/s (a 2.8 m walk).
Clip walk_clip() {
  GaitOptions g;
  g.duration = 119.0 / 30.0;
  g.speed = 0.7;
  g.step_length = 0.55;
  Clip c = make_walk(the_body().model, g);
  c.id = "bench/walk120";
  return c;
}

const PreparedClip& the_clip() {
  static const PreparedClip pc = prepare_clip(the_body().model, the_body().groups, walk_clip(), 0);
  return pc;
}

struct Room {
  scene::Scene scene;
  scene::CollisionFields fields;
  std::vector<scene::Receptacle> receptacles;
  AlignmentScene align;
};
const std::vector<Room>& rooms() {
  static const std::vector<Room> r = [] {
    std::vector<Room> out(kRooms);
    for (int k = 0; k < kRooms; ++k) {
      Room& x = out[std::size_t(k)];
      x.scene = scene::build_scene(scene::make_room_spec(scene::ProceduralOptions{}, 1, k));
      scene::refine_floor(x.scene, scene::FloorRefineOptions{});
      x.fields = scene::build_collision_fields(x.scene, {});
      x.receptacles = scene::extract_receptacles(x.scene, {});
      x.align = prepare_scene(x.scene, x.fields, x.receptacles, {});
      std::printf("room %s: %zu vertices, %zu receptacles, free-space map %.0f ms\n",
                  x.scene.id.c_str(), x.scene.num_vertices(), x.receptacles.size(),
                  1e3 * x.align.free_space.build_seconds);
    }
    return out;
  }();
  return r;
}

void BM_Candidates(benchmark::State& state) {
  const PreparedClip& clip = the_clip();
  AlignmentOptions opt;
  opt.threads = 1;
  opt.pool_size = 1 << 30;  // never full: every candidate is evaluated
  opt.max_alignments = 1;
  opt.refine = false;
  opt.keep_moved_clip = false;
  AlignmentStats total;
  for (auto _ : state) {
    AlignmentStats st;
    for (const Room& room : rooms())
      for (int r = 0; r < int(room.receptacles.size()); ++r)
        st.add(align_clip(room.align, r, clip, opt).stats);
    total.add(st);
    benchmark::DoNotOptimize(st.accepted);
  }
  state.counters["candidates_per_s"] =
      benchmark::Counter(double(total.evaluated), benchmark::Counter::kIsRate);
  state.counters["acceptance"] = total.acceptance_rate();
  const double n = double(std::max<std::int64_t>(1, total.evaluated));
  for (int k = 0; k < kNumRejections; ++k)
    state.counters[std::string(rejection_name(Rejection(k)))] = double(total.rejected[k]) / n;
}
BENCHMARK(BM_Candidates)->Unit(benchmark::kMillisecond);

void BM_AlignClip(benchmark::State& state) {
  const PreparedClip& clip = the_clip();
  AlignmentOptions opt;
  opt.threads = 1;
  AlignmentStats total;
  std::int64_t pairs = 0, with_result = 0;
  double cpu = 0;
  for (auto _ : state) {
    for (const Room& room : rooms())
      for (int r = 0; r < int(room.receptacles.size()); ++r) {
        const double t0 = cpu_seconds();
        const PairAlignment pa = align_clip(room.align, r, clip, opt);
        cpu += cpu_seconds() - t0;
        total.add(pa.stats);
        ++pairs;
        with_result += pa.alignments.empty() ? 0 : 1;
      }
  }
  state.counters["ms_per_pair"] = 1e3 * cpu / double(std::max<std::int64_t>(1, pairs));
  state.counters["ms_per_kept"] = 1e3 * cpu / double(std::max<std::int64_t>(1, total.kept));
  state.counters["ms_per_accepted"] = 1e3 * cpu / double(std::max<std::int64_t>(1, total.accepted));
  state.counters["pairs_with_result"] =
      double(with_result) / double(std::max<std::int64_t>(1, pairs));
  state.counters["candidates_per_s"] = double(total.evaluated) / std::max(cpu, 1e-12);
  state.counters["acceptance"] = total.acceptance_rate();
}
BENCHMARK(BM_AlignClip)->Unit(benchmark::kMillisecond);

void BM_FullCheck(benchmark::State& state) {
  const PreparedClip& clip = the_clip();
  AlignmentOptions opt;
  opt.threads = 1;
  opt.max_alignments = 1;
  const Room* room = nullptr;
  Alignment al;
  for (const Room& x : rooms()) {
    for (int r = 0; r < int(x.receptacles.size()) && !room; ++r) {
      const PairAlignment pa = align_clip(x.align, r, clip, opt);
      if (!pa.alignments.empty()) {
        room = &x;
        al = pa.alignments[0];
      }
    }
    if (room) break;
  }
  if (!room) {
    state.SkipWithError("no alignment found");
    return;
  }
  const Vec2d end = al.end_pelvis.head<2>();
  opt.part_culling = state.range(0) != 0;
  for (auto _ : state) {
    const CandidateCheck c =
        check_candidate(room->align, al.receptacle, clip, al.yaw, end, opt, true);
    benchmark::DoNotOptimize(c.valid);
  }
  state.counters["vertices_per_s"] = benchmark::Counter(
      double(clip.num_frames) * clip.num_vertices, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_FullCheck)->ArgName("culling")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_PrepareClip(benchmark::State& state) {
  const Clip clip = walk_clip();
  AlignmentOptions opt;
  opt.threads = int(state.range(0));
  for (auto _ : state) {
    const PreparedClip pc = prepare_clip(the_body().model, the_body().groups, clip, 0, opt);
    benchmark::DoNotOptimize(pc.z_offset);
  }
}
BENCHMARK(BM_PrepareClip)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Arg 0: the default rules; 1: the rules before issue 13 (labelled floor, voxel obstacles, no
// unscanned rim).
void BM_FreeSpaceMap(benchmark::State& state) {
  const Room& room = rooms()[0];
  FreeSpaceOptions o;
  if (state.range(0) == 1) {
    o.unlabelled_floor = false;
    o.mesh_obstacles = false;
    o.unscanned_floor_radius = 0;
  }
  for (auto _ : state) {
    const FreeSpaceMap m = build_free_space_map(room.scene, room.fields, o);
    benchmark::DoNotOptimize(m.num_free);
  }
}
BENCHMARK(BM_FreeSpaceMap)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
