// The rendered preview's cost (docs/performance.md, "Pictures"): a 640 x 480 image of a
// procedural room (default options, room 0 of seed 1; viz::scene_meshes: semantic colours, no
// ceiling) with the built-in body standing in its middle, the walls in front cut away, shadows, one
// ray per pixel, at the threads OMP_NUM_THREADS gives (1 for the per-core figure). The Embree scene
// is built inside each render.
//   OMP_NUM_THREADS=1 build/tests/bench/bench_viz
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "builtin_body.hpp"
#include "mogras/body/lbs.hpp"
#include "mogras/scene/procedural.hpp"
#include "mogras/viz/png.hpp"
#include "mogras/viz/render.hpp"
#include "mogras/viz/scene_render.hpp"

using namespace mogras;

namespace {

struct Setup {
  scene::Scene room;
  viz::SceneMeshes parts;
  geometry::TriMesh body;
  Box3d focus;
};

const Setup& setup() {
  static const Setup* s = [] {
    auto* x = new Setup;
    x->room = scene::build_scene(scene::make_room_spec(scene::ProceduralOptions{}, 1, 0));
    const auto& b = test_support::builtin_body();
    body::BodyPose pose;
    pose.global_orient = Vec3d(0.5 * 3.14159265358979, 0, 0);  // the model's +Y up to +Z
    const body::RowMatX3d v = body::pose_vertices(b.model, pose);
    const double floor = v.col(2).minCoeff();
    Box3d room;
    for (const auto& p : x->room.mesh.vertices) room.extend(p.cast<double>());
    const Vec3d mid = 0.5 * (room.lo + room.hi);
    for (Eigen::Index i = 0; i < v.rows(); ++i) {
      const Vec3d p(v(i, 0) + mid.x(), v(i, 1) + mid.y(), v(i, 2) - floor);
      x->body.vertices.push_back(p.cast<float>());
      x->focus.extend(p);
    }
    x->body.faces = b.model.faces;
    x->parts = viz::scene_meshes(x->room);
    return x;
  }();
  return *s;
}

void BM_RenderPreview(benchmark::State& state) {
  const Setup& s = setup();
  std::vector<viz::RenderMesh> meshes = s.parts.meshes;
  viz::RenderMesh body;
  body.mesh = &s.body;
  body.colour = {222, 184, 150};
  meshes.push_back(body);
  const viz::Camera cam = viz::three_views(s.focus, Vec2d(0, 1), 640, 480)[0];
  viz::RenderOptions opt;
  opt.focus_centre = cam.target;
  opt.focus_radius = 0.5 * s.focus.size().norm();
  for (auto _ : state) {
    const viz::Image img = viz::render(meshes, cam, opt);
    benchmark::DoNotOptimize(img.bytes().data());
  }
  // MOGRAS_BENCH_IMAGE=FILE.png keeps the picture, to look at.
  if (const char* out = std::getenv("MOGRAS_BENCH_IMAGE"))
    viz::write_png(out, viz::render(meshes, cam, opt));
  state.counters["scene_faces"] = double(s.room.mesh.faces.size());
  state.counters["images_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderPreview)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
