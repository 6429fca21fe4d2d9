// Objects: SDF build at 2 mm per object (built-in mug, can, sphere; the real bunny when
// ../shared is present), SDF queries (value + gradient, scalar double and batched float) and
// placement of a mug on a cluttered table (one place_object call, scene structures prebuilt).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>

#include "box_scene.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/object/object_library.hpp"
#include "mogras/object/placement.hpp"
#include "mogras/object/procedural_objects.hpp"

using namespace mogras;

namespace {

const geometry::TriMesh& mesh_of(const std::string& name) {
  static std::map<std::string, geometry::TriMesh> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  geometry::TriMesh m;
  if (name == "bunny") {
    const auto p = std::filesystem::path(MOGRAS_SHARED_DIR) / "data/real/objects/bunny_binary.ply";
    if (std::filesystem::exists(p)) {
      m = io::read_mesh(p);
      object::fill_holes(m);
    }
  } else {
    m = object::make_builtin_mesh(name);
  }
  return cache.emplace(name, std::move(m)).first->second;
}

void BM_SdfBuild(benchmark::State& state, const std::string& name) {
  const auto& m = mesh_of(name);
  if (m.faces.empty()) {
    state.SkipWithError("bunny_binary.ply not present");
    return;
  }
  object::ObjectOptions opt;  // 2 mm, 3 cm padding
  std::size_t voxels = 0;
  for (auto _ : state) {
    object::SdfStats st;
    auto f = object::signed_distance_field(m, opt, &st);
    benchmark::DoNotOptimize(f.values().data());
    voxels = st.voxels;
  }
  state.counters["faces"] = double(m.num_faces());
  state.counters["voxels"] = double(voxels);
}
BENCHMARK_CAPTURE(BM_SdfBuild, mug, std::string("mug"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SdfBuild, can, std::string("can"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SdfBuild, sphere, std::string("sphere"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SdfBuild, bunny, std::string("bunny"))->Unit(benchmark::kMillisecond);

const object::Object& mug() {
  static const object::Object o = object::make_builtin_object("mug");
  return o;
}

std::vector<Vec3f> near_points(std::size_t n) {
  const auto& o = mug();
  Rng rng({5});
  std::vector<Vec3f> p(n);
  for (auto& q : p)
    q = Vec3d(rng.uniform(o.bounds.lo.x() - 0.01, o.bounds.hi.x() + 0.01),
              rng.uniform(o.bounds.lo.y() - 0.01, o.bounds.hi.y() + 0.01),
              rng.uniform(-0.01, o.bounds.hi.z() + 0.01))
            .cast<float>();
  return p;
}

void BM_SdfQueryDouble(benchmark::State& state) {
  const auto pts = near_points(4096);
  const auto& f = mug().sdf;
  for (auto _ : state) {
    double acc = 0;
    for (const auto& p : pts) {
      Vec3d g;
      acc += f.value_and_gradient(p.cast<double>(), g) + g.x();
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(pts.size()));
}
BENCHMARK(BM_SdfQueryDouble);

void BM_SdfQueryBatchFloat(benchmark::State& state) {
  const auto pts = near_points(4096);
  const auto& f = mug().sdf;
  std::vector<float> v(pts.size());
  std::vector<Vec3f> g(pts.size());
  for (auto _ : state) {
    f.sample(pts, v, g);
    benchmark::DoNotOptimize(v.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(pts.size()));
}
BENCHMARK(BM_SdfQueryBatchFloat);

using test::add_box;

void BM_PlaceMugClutteredTable(benchmark::State& state) {
  scene::Scene s;
  s.id = "bench";
  add_box(s, Vec3d(-2, -2, -0.02), Vec3d(2, 2, 0), scene::nyu40::floor);
  add_box(s, Vec3d(-0.6, -0.4, 0.72), Vec3d(0.6, 0.4, 0.75), scene::nyu40::table);
  add_box(s, Vec3d(0.1, -0.1, 0.75), Vec3d(0.3, 0.1, 0.85), scene::nyu40::otherprop);
  add_box(s, Vec3d(-0.4, 0.1, 0.75), Vec3d(-0.25, 0.3, 0.9), scene::nyu40::otherprop);
  add_box(s, Vec3d(-0.2, -0.35, 0.75), Vec3d(0.0, -0.2, 0.8), scene::nyu40::otherprop);
  const auto fields = scene::build_collision_fields(s);
  scene::ReceptacleOptions ro;
  const auto recs = scene::extract_receptacles(s, ro);
  object::PlacementScene ps(s, &fields);
  const auto& o = mug();
  std::uint64_t seed = 0;
  int tried = 0;
  for (auto _ : state) {
    Rng rng({seed++});
    const auto r = object::place_object(ps, recs.at(0), o, Vec2d(0.1, -0.7), rng);
    tried += r.tried;
    benchmark::DoNotOptimize(r.pose.data());
  }
  state.counters["tried"] = benchmark::Counter(double(tried), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_PlaceMugClutteredTable)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
