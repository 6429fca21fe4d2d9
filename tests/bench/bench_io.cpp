// Mesh loading: a synthetic binary little-endian PLY in the ScanNet vh_clean_2 layout
// (float x y z, uchar red green blue alpha; faces `list uchar int vertex_indices`), 1M
// vertices and ~2M triangles, plus the labels variant (extra `ushort label`). The file is
// written once per process to /tmp and removed at exit.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "mogras/geometry/mesh.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/io/ply.hpp"

namespace {

constexpr std::uint32_t kSide = 1000;  // kSide^2 = 1M vertices
constexpr std::size_t kVertices = std::size_t{kSide} * kSide;

struct BenchFiles {
  std::filesystem::path plain, labels;
  BenchFiles() {
    const std::string stem = "/tmp/mogras_bench_io_" + std::to_string(::getpid());
    plain = stem + ".ply";
    labels = stem + ".labels.ply";
    mogras::geometry::TriMesh m;
    m.vertices.reserve(kVertices);
    m.colors.reserve(kVertices);
    for (std::uint32_t j = 0; j < kSide; ++j)
      for (std::uint32_t i = 0; i < kSide; ++i) {
        m.vertices.emplace_back(0.01f * i, 0.01f * j, 0.001f * ((i * 7 + j * 13) % 17));
        m.colors.push_back({static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(j),
                            static_cast<std::uint8_t>(i + j), 255});
      }
    for (std::uint32_t j = 0; j + 1 < kSide; ++j)
      for (std::uint32_t i = 0; i + 1 < kSide; ++i) {
        const std::uint32_t a = j * kSide + i;
        m.faces.push_back({a, a + 1, a + kSide + 1});
        m.faces.push_back({a, a + kSide + 1, a + kSide});
      }
    mogras::io::write_ply(plain, m);
    std::vector<double> label(kVertices);
    for (std::size_t v = 0; v < kVertices; ++v) label[v] = static_cast<double>(v % 41);
    const mogras::io::PlyVertexProperty extra[] = {{"label", mogras::io::PlyType::uint16, label}};
    mogras::io::write_ply(labels, m, extra);
  }
  ~BenchFiles() {
    std::error_code ec;
    std::filesystem::remove(plain, ec);
    std::filesystem::remove(labels, ec);
  }
};

const BenchFiles& files() {
  static const BenchFiles f;
  return f;
}

class PlyFixture : public benchmark::Fixture {
 public:
  void SetUp(const benchmark::State&) override { (void)files(); }
};

// Runs `load` once per iteration, timed by hand so that the milliseconds per million
// vertices can be reported directly.
template <class F>
void run(benchmark::State& state, const std::filesystem::path& file, F&& load) {
  double seconds = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    load();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double iters = static_cast<double>(state.iterations());
  const double mverts = static_cast<double>(kVertices) / 1e6;
  state.counters["vertices_per_s"] =
      benchmark::Counter(iters * static_cast<double>(kVertices) / seconds);
  state.counters["ms_per_Mvertex"] = benchmark::Counter(1e3 * seconds / (iters * mverts));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(std::filesystem::file_size(file)));
}

}  // namespace

// read_mesh = read_ply_mesh: binary data decoded straight into the TriMesh (with colours).
BENCHMARK_DEFINE_F(PlyFixture, ReadMesh)(benchmark::State& state) {
  run(state, files().plain, [] {
    auto m = mogras::io::read_mesh(files().plain);
    benchmark::DoNotOptimize(m.vertices.data());
  });
}

// The ScanNet labels file: the mesh plus the ushort label column.
BENCHMARK_DEFINE_F(PlyFixture, ReadLabelsMesh)(benchmark::State& state) {
  run(state, files().labels, [] {
    const std::string label[] = {"label"};
    auto m = mogras::io::read_ply_mesh(files().labels, label);
    benchmark::DoNotOptimize(m.vertex_columns.data());
  });
}

// read_ply alone: every property as a double column, faces in CSR form.
BENCHMARK_DEFINE_F(PlyFixture, ReadPlyData)(benchmark::State& state) {
  run(state, files().plain, [] {
    auto d = mogras::io::read_ply(files().plain);
    benchmark::DoNotOptimize(d.elements.data());
  });
}

// The reference path: mesh_from_ply(read_ply(...)).
BENCHMARK_DEFINE_F(PlyFixture, ReadPlyDataThenMesh)(benchmark::State& state) {
  run(state, files().plain, [] {
    const auto d = mogras::io::read_ply(files().plain);
    auto m = mogras::io::mesh_from_ply(d, files().plain.string());
    benchmark::DoNotOptimize(m.vertices.data());
  });
}

BENCHMARK_REGISTER_F(PlyFixture, ReadMesh)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_REGISTER_F(PlyFixture, ReadLabelsMesh)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_REGISTER_F(PlyFixture, ReadPlyData)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_REGISTER_F(PlyFixture, ReadPlyDataThenMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
