// Collision-field kernels: voxelisation of a scene-like mesh, column fill, distance transform,
// occupancy lookups and SDF sampling, on an 8 x 8 x 3 m room at 2 cm.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <vector>

#include "mogras/core/rng.hpp"
#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/distance_transform.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/geometry/rasterize.hpp"
#include "mogras/geometry/voxel_grid.hpp"

using namespace mogras;
using namespace mogras::geometry;

namespace {

constexpr double kVoxel = 0.02;
constexpr std::size_t kBodyVertices = 10475;  // SMPL-X

// Quad a, a + u, a + u + v, a + v subdivided into n x m cells of two triangles.
void add_quad(TriMesh& m, const Vec3d& a, const Vec3d& u, const Vec3d& v, double step) {
  const int nu = std::max(1, int(std::ceil(u.norm() / step)));
  const int nv = std::max(1, int(std::ceil(v.norm() / step)));
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i)
      m.vertices.push_back((a + u * (double(i) / nu) + v * (double(j) / nv)).cast<float>());
  const auto id = [&](int i, int j) { return base + std::uint32_t(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

// Box of size s centred at c (xy) on z = z0, rotated by yaw about +Z.
void add_box(TriMesh& m, const Vec3d& c, const Vec3d& s, double yaw, double step) {
  const Vec3d ex(std::cos(yaw) * s.x(), std::sin(yaw) * s.x(), 0);
  const Vec3d ey(-std::sin(yaw) * s.y(), std::cos(yaw) * s.y(), 0);
  const Vec3d ez(0, 0, s.z());
  const Vec3d o = c - 0.5 * ex - 0.5 * ey;
  add_quad(m, o, ey, ex, step);       // bottom
  add_quad(m, o + ez, ex, ey, step);  // top
  add_quad(m, o, ex, ez, step);       // sides
  add_quad(m, o + ey, ez, ex, step);
  add_quad(m, o, ez, ey, step);
  add_quad(m, o + ex, ey, ez, step);
}

// ~200k triangles: four 8 x 3 m walls and floor at 8 cm, and furniture-like boxes at 4 cm.
const TriMesh& scene_mesh() {
  static const TriMesh mesh = [] {
    TriMesh m;
    const double step = 0.08;
    add_quad(m, {0, 0, 0}, {8, 0, 0}, {0, 8, 0}, step);  // floor
    add_quad(m, {0, 0, 0}, {8, 0, 0}, {0, 0, 3}, step);
    add_quad(m, {0, 8, 0}, {0, 0, 3}, {8, 0, 0}, step);
    add_quad(m, {0, 0, 0}, {0, 0, 3}, {0, 8, 0}, step);
    add_quad(m, {8, 0, 0}, {0, 8, 0}, {0, 0, 3}, step);
    Rng rng({2024, 1});
    while (m.faces.size() < 200000) {
      const Vec3d size(rng.uniform(0.2, 1.5), rng.uniform(0.2, 1.0), rng.uniform(0.1, 1.2));
      const Vec3d c(rng.uniform(1, 7), rng.uniform(1, 7), rng.uniform(0, 1.2));
      add_box(m, c, size, rng.uniform(0, M_PI), 0.04);
    }
    return m;
  }();
  return mesh;
}

// The grid over the 8 x 8 x 3 m room: 400 x 400 x 150 voxels.
VoxelGrid room_grid() {
  return VoxelGrid(Vec3d(0, 0, 0), kVoxel, {400, 400, 150});
}

const VoxelGrid& room_occupancy() {
  static const VoxelGrid g = [] {
    VoxelGrid grid = room_grid();
    rasterize_triangles(scene_mesh(), grid);
    fill_columns_below(grid);
    return grid;
  }();
  return g;
}

std::vector<Vec3f> room_points(std::uint64_t seed) {
  Rng rng({seed});
  std::vector<Vec3f> p(kBodyVertices);
  for (auto& x : p)
    x = Vec3f(float(rng.uniform(0, 8)), float(rng.uniform(0, 8)), float(rng.uniform(0, 3)));
  return p;
}

// Body-sized cluster: a 0.6 x 0.4 x 1.8 m box somewhere in the room.
std::vector<Vec3f> body_points(std::uint64_t seed) {
  Rng rng({seed});
  std::vector<Vec3f> p(kBodyVertices);
  for (auto& x : p)
    x = Vec3f(float(rng.uniform(3, 3.6)), float(rng.uniform(4, 4.4)), float(rng.uniform(0, 1.8)));
  return p;
}

void set_threads(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
}

void BM_Rasterize(benchmark::State& state) {
  set_threads(state);
  const TriMesh& m = scene_mesh();
  VoxelGrid g = room_grid();
  std::size_t occupied = 0;
  for (auto _ : state) {
    g.clear();
    rasterize_triangles(m, g);
    benchmark::ClobberMemory();
  }
  occupied = g.count_occupied_voxels();
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(m.num_faces()));
  state.counters["triangles"] = double(m.num_faces());
  state.counters["occupied"] = double(occupied);
}
BENCHMARK(BM_Rasterize)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ColumnFill(benchmark::State& state) {
  set_threads(state);
  VoxelGrid base = room_grid();
  rasterize_triangles(scene_mesh(), base);
  VoxelGrid g = base;
  for (auto _ : state) {
    state.PauseTiming();
    g = base;
    state.ResumeTiming();
    fill_columns_below(g);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(g.num_voxels()));
}
BENCHMARK(BM_ColumnFill)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SquaredEDT(benchmark::State& state) {
  set_threads(state);
  const VoxelGrid& g = room_occupancy();
  std::vector<std::uint32_t> d(g.num_voxels());
  for (auto _ : state) {
    squared_distance_transform(g.data(), g.dims(), true, d);
    benchmark::DoNotOptimize(d.data());
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(g.num_voxels()));
}
BENCHMARK(BM_SquaredEDT)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SignedDistanceField(benchmark::State& state) {
  set_threads(state);
  const VoxelGrid& g = room_occupancy();
  for (auto _ : state) {
    DistanceField f = signed_distance_field(g);
    benchmark::DoNotOptimize(f.values().data());
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(g.num_voxels()));
}
BENCHMARK(BM_SignedDistanceField)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Lookups, one core. Arg: 0 = points spread over the room, 1 = a body-sized cluster.
void BM_Lookup(benchmark::State& state) {
  const VoxelGrid& g = room_occupancy();
  const auto pts = state.range(0) == 0 ? room_points(7) : body_points(7);
  std::size_t n = 0;
  for (auto _ : state) benchmark::DoNotOptimize(n += g.count_occupied(pts));
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pts.size()));
  state.counters["us_per_body"] = benchmark::Counter(
      double(state.iterations()) * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Lookup)->Arg(0)->Arg(1);

void BM_LookupMark(benchmark::State& state) {
  const VoxelGrid& g = room_occupancy();
  const auto pts = state.range(0) == 0 ? room_points(8) : body_points(8);
  std::vector<std::uint8_t> out(pts.size());
  for (auto _ : state) benchmark::DoNotOptimize(g.mark_occupied(pts, out));
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pts.size()));
}
BENCHMARK(BM_LookupMark)->Arg(0)->Arg(1);

void BM_LookupScalarRef(benchmark::State& state) {
  const VoxelGrid& g = room_occupancy();
  const auto pts = state.range(0) == 0 ? room_points(9) : body_points(9);
  for (auto _ : state) benchmark::DoNotOptimize(count_occupied_ref(g, pts));
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pts.size()));
}
BENCHMARK(BM_LookupScalarRef)->Arg(0)->Arg(1);

// The bit-packed alternative (1 bit per voxel), for the storage choice documented in
// voxel_grid.hpp; same arithmetic as VoxelGrid's kernel.
void BM_LookupBitsAlternative(benchmark::State& state) {
  const VoxelGrid& g = room_occupancy();
  std::vector<std::uint64_t> bits((g.num_voxels() + 63) / 64, 0);
  for (std::size_t q = 0; q < g.num_voxels(); ++q)
    if (g.data()[q]) bits[q >> 6] |= std::uint64_t(1) << (q & 63);
  const auto pts = state.range(0) == 0 ? room_points(10) : body_points(10);
  const float inv = float(1.0 / kVoxel), fx = float(g.nx()), fy = float(g.ny()), fz = float(g.nz());
  const std::size_t sx = std::size_t(g.nx()), sxy = sx * std::size_t(g.ny());
  for (auto _ : state) {
    std::size_t c = 0;
    for (const Vec3f& p : pts) {
      const float u = p.x() * inv, v = p.y() * inv, w = p.z() * inv;
      const bool in = (u >= 0.f) & (u < fx) & (v >= 0.f) & (v < fy) & (w >= 0.f) & (w < fz);
      const std::size_t q =
          in ? std::size_t(int(u)) + sx * std::size_t(int(v)) + sxy * std::size_t(int(w)) : 0;
      c += in & ((bits[q >> 6] >> (q & 63)) & 1);
    }
    benchmark::DoNotOptimize(c);
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pts.size()));
}
BENCHMARK(BM_LookupBitsAlternative)->Arg(0)->Arg(1);

void BM_SdfSample(benchmark::State& state) {
  static const DistanceField f = signed_distance_field(room_occupancy());
  const auto pts = body_points(11);
  std::vector<float> values(pts.size());
  std::vector<Vec3f> grads(pts.size());
  for (auto _ : state) {
    f.sample(pts, values, grads);
    benchmark::DoNotOptimize(values.data());
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pts.size()));
}
BENCHMARK(BM_SdfSample);

}  // namespace

BENCHMARK_MAIN();
