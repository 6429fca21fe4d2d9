// The grasp benchmark's per-sample cost on the built-in body (10,475 vertices): every metric of
// eval::score_sample together (scene penetration on the dataset's, 8 shifted, the half-size
// grid and exactly; floor; hand-object; contacts and their scores), the scene penetration
// alone, and posing + scoring. The scene: a table whose top is 1 cm below the right hand's
// lowest vertex (so the hand sits on a surface, where the exact tests run), a wall behind the
// body and a 4 x 4 x 2.5 m lattice of 2 cm voxels; a 4 cm sphere in the hand. The floor figures
// and labels use a local floor surface as a run's (a 4 x 4 m height map of 4 cm cells, a few mm
// of tilt and waviness as in a refined scan), not the plane z = 0.
//   build/bench_evaluate --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <memory>
#include <random>

#include "box_scene.hpp"
#include "builtin_body.hpp"
#include "mogras/body/joint_limits.hpp"
#include "mogras/eval/benchmark.hpp"
#include "mogras/eval/frame_contacts.hpp"
#include "mogras/eval/object_distances.hpp"
#include "mogras/eval/scene_penetration.hpp"
#include "mogras/geometry/height_map.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/grasp/grasp_body.hpp"
#include "mogras/grasp/grasp_synthesis.hpp"
#include "mogras/object/procedural_objects.hpp"

using namespace mogras;

namespace {

geometry::TriMesh boxes(const std::vector<std::array<Vec3d, 2>>& list) {
  geometry::TriMesh m;
  for (const auto& [lo, hi] : list) test::add_box(m, lo, hi);
  return m;
}

struct Setup {
  body::BodyPose pose;
  body::RowMatX3d vertices;
  geometry::TriMesh obstacles;
  eval::Lattice lattice;
  geometry::DistanceField sdf;
  eval::PlacedObject object;
  eval::SampleTruth truth;
  std::unique_ptr<eval::ScenePenetrationField> field;
  geometry::HeightMap floor_surface;
  // The built-in apple held in the right hand (its palm side touching it), with its mesh for
  // the exact distances, and its labels by the exact distance as the truth.
  object::Object apple;
  eval::PlacedObject held;
  std::unique_ptr<eval::ObjectDistances> apple_mesh;
  eval::SampleTruth held_truth;
  // 16 distinct grasps of the same kind (the body turned by up to 3 degrees and moved by up to
  // 2 cm across and 3 mm up or down, the sphere up to 1 cm from its place in the hand, the
  // apple moved by up to 1.5 mm and turned), scored in turn: one grasp scored over and over
  // lets the branch predictors learn its every branch, which no dataset allows (the demo's
  // grasps took about 100 us more than the same grasps repeated).
  struct Variant {
    body::RowMatX3d vertices;
    eval::PlacedObject object, held;
    eval::SampleTruth truth, held_truth;
  };
  std::vector<Variant> variants;
};

const Setup& setup() {
  static const Setup* s = [] {
    auto* x = new Setup;
    const auto& b = test_support::builtin_body();
    x->vertices = body::pose_vertices(b.model, x->pose);
    const double floor = x->vertices.col(2).minCoeff();
    x->pose.transl.z() -= floor;  // feet on z = 0
    x->vertices = body::pose_vertices(b.model, x->pose);
    const auto& hand = b.groups.hand[1];
    Vec3d mean = Vec3d::Zero();
    double low = 1e9;
    for (auto i : hand) {
      mean += x->vertices.row(i).transpose();
      low = std::min(low, x->vertices(i, 2));
    }
    mean /= double(hand.size());
    const double top = low - 0.01;
    x->obstacles = boxes({{Vec3d(mean.x() - 0.3, mean.y() - 0.4, top - 0.04),
                           Vec3d(mean.x() + 0.3, mean.y() + 0.4, top)},
                          {Vec3d(mean.x() - 0.3, mean.y() - 0.4, 0.0),
                           Vec3d(mean.x() - 0.25, mean.y() - 0.35, top - 0.04)},
                          {Vec3d(-2.0, -0.4, 0.0), Vec3d(2.0, -0.35, 2.4)}});
    x->lattice.origin = Vec3d(-2.0, -2.0, -0.1);
    x->lattice.voxel_size = 0.02;
    x->lattice.dims = {200, 200, 125};
    // A 4 cm sphere at the hand, sampled at 2 mm.
    const double r = 0.04, h = 0.002;
    const int n = 60;
    std::vector<float> v(std::size_t(n) * n * n);
    const Vec3d lo = Vec3d::Constant(-0.06);
    std::size_t k = 0;
    for (int zi = 0; zi < n; ++zi)
      for (int yi = 0; yi < n; ++yi)
        for (int xi = 0; xi < n; ++xi)
          v[k++] = float((lo + h * Vec3d(xi + 0.5, yi + 0.5, zi + 0.5)).norm() - r);
    x->sdf = geometry::DistanceField(lo, h, {n, n, n}, v);
    x->object.sdf = &x->sdf;
    x->object.translation = mean;
    {
      const int nc = 100;
      std::vector<float> hs(std::size_t(nc) * nc);
      for (int j = 0; j < nc; ++j)
        for (int i = 0; i < nc; ++i) {
          const double px = -2.0 + 0.04 * (i + 0.5), py = -2.0 + 0.04 * (j + 0.5);
          hs[std::size_t(i) + std::size_t(nc) * std::size_t(j)] =
              float(0.002 * px - 0.001 * py + 0.003 * std::sin(3.0 * px) * std::cos(2.0 * py));
        }
      x->floor_surface = geometry::HeightMap(Vec2d(-2.0, -2.0), 0.04, nc, nc, std::move(hs));
    }
    const auto fc = eval::frame_contacts(x->vertices, b.groups, &x->object, {}, &x->floor_surface);
    x->truth.object = fc.object;
    x->truth.floor = fc.floor;
    x->apple = object::make_builtin_object("apple");
    x->held.sdf = &x->apple.sdf;
    {
      // Move the apple out from the palm along the palm normal (the mean of the palm
      // vertices minus the hand's centre) until its surface is 2 mm from the nearest palm
      // vertex.
      Vec3d palm = Vec3d::Zero();
      for (auto i : b.groups.palm[1]) palm += x->vertices.row(i).transpose();
      palm /= double(b.groups.palm[1].size());
      const Vec3d dir = (palm - mean).normalized();
      for (double t = 0.0; t < 0.2; t += 0.0005) {
        x->held.translation = palm + t * dir;
        double nearest = 1e9;
        for (auto i : b.groups.palm[1])
          nearest = std::min(
              nearest, x->apple.sdf.value(x->vertices.row(i).transpose() - x->held.translation));
        if (nearest >= 0.002) break;
      }
    }
    x->apple_mesh = std::make_unique<eval::ObjectDistances>(x->apple.sdf, x->apple.mesh, "apple");
    const auto hc = eval::frame_contacts(x->vertices, b.groups, &x->held, {}, &x->floor_surface);
    x->held_truth.object = hc.object;
    x->held_truth.floor = hc.floor;
    std::mt19937 rng(2026);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Vec3d centre = Vec3d::Zero();
    for (Eigen::Index i = 0; i < x->vertices.rows(); ++i) centre += x->vertices.row(i).transpose();
    centre /= double(x->vertices.rows());
    centre.z() = 0.0;
    for (int n_variant = 0; n_variant < 16; ++n_variant) {
      Setup::Variant var;
      const Mat3d R = Eigen::AngleAxisd(0.05 * u(rng), Vec3d::UnitZ()).toRotationMatrix();
      const Vec3d t(0.02 * u(rng), 0.02 * u(rng), 0.003 * u(rng));
      const auto move = [&](const Vec3d& p) -> Vec3d { return R * (p - centre) + centre + t; };
      var.vertices = x->vertices;
      for (Eigen::Index i = 0; i < var.vertices.rows(); ++i)
        var.vertices.row(i) = move(x->vertices.row(i).transpose()).transpose();
      var.object = x->object;
      var.object.translation = move(x->object.translation) + 0.01 * Vec3d(u(rng), u(rng), u(rng));
      var.held = x->held;
      var.held.rotation =
          R * Eigen::AngleAxisd(0.3 * u(rng), Vec3d(u(rng), u(rng), 1.0).normalized())
                  .toRotationMatrix();
      var.held.translation = move(x->held.translation) + 0.0015 * Vec3d(u(rng), u(rng), u(rng));
      const auto fo =
          eval::frame_contacts(var.vertices, b.groups, &var.object, {}, &x->floor_surface);
      var.truth.object = fo.object;
      var.truth.floor = fo.floor;
      const auto fh =
          eval::frame_contacts(var.vertices, b.groups, &var.held, {}, &x->floor_surface);
      var.held_truth.object = fh.object;
      var.held_truth.floor = fh.floor;
      x->variants.push_back(std::move(var));
    }
    Box3d region;
    for (Eigen::Index i = 0; i < x->vertices.rows(); ++i)
      region.extend(x->vertices.row(i).transpose());
    for (const auto& var : x->variants)
      for (Eigen::Index i = 0; i < var.vertices.rows(); ++i)
        region.extend(var.vertices.row(i).transpose());
    x->field = std::make_unique<eval::ScenePenetrationField>(x->obstacles, x->lattice, region);
    return x;
  }();
  return *s;
}

// As `mogras evaluate` meets a grasp: the object's grid and tree, the scene field and the floor
// map out of the caches (64 MiB written over them, untimed), the body's vertices in (read
// again, as posing them just wrote them).
void evict_caches(benchmark::State& state, const body::RowMatX3d& vertices) {
  state.PauseTiming();
  static std::vector<unsigned char> junk(std::size_t(64) << 20);
  static unsigned char fill = 0;
  std::fill(junk.begin(), junk.end(), ++fill);
  benchmark::DoNotOptimize(junk.data());
  double sum = 0;
  for (Eigen::Index i = 0; i < vertices.size(); ++i) sum += vertices.data()[i];
  benchmark::DoNotOptimize(sum);
  state.ResumeTiming();
}

void BM_ScoreSample(benchmark::State& state) {
  const Setup& s = setup();
  const auto& b = test_support::builtin_body();
  const eval::BenchmarkOptions opt;
  eval::SampleScore r;
  std::size_t k = 0;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      r = eval::score_sample(s.vertices, b.groups, s.object, s.field.get(), &s.floor_surface,
                             s.truth, opt);
    } else {
      const auto& v = s.variants[k++ % s.variants.size()];
      if (state.range(0) == 2) evict_caches(state, v.vertices);
      r = eval::score_sample(v.vertices, b.groups, v.object, s.field.get(), &s.floor_surface,
                             v.truth, opt);
    }
    benchmark::DoNotOptimize(r.scene.exact_inside);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["grasps_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["offset_worst_pct"] = 100 * r.scene.offset_worst;
  state.counters["exact_pct"] = 100 * r.scene.exact_fraction;
  state.counters["object_contacts"] = double(r.object_contact.predicted);
}
// Arg 0: one grasp over and over (flatters: the branch predictors learn it); 1: 16 in turn;
// 2: 16 in turn with the caches evicted before each (evict_caches).
BENCHMARK(BM_ScoreSample)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

void BM_ScoreSampleHeldObject(benchmark::State& state) {
  // As the demo's own grasps: an object in the hand, exact distances by Embree where the grid
  // cannot decide a label.
  const Setup& s = setup();
  const auto& b = test_support::builtin_body();
  const eval::BenchmarkOptions opt;
  eval::SampleScore r;
  std::size_t k = 0;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      r = eval::score_sample(s.vertices, b.groups, s.held, s.field.get(), &s.floor_surface,
                             s.held_truth, opt, s.apple_mesh.get());
    } else {
      const auto& v = s.variants[k++ % s.variants.size()];
      if (state.range(0) == 2) evict_caches(state, v.vertices);
      r = eval::score_sample(v.vertices, b.groups, v.held, s.field.get(), &s.floor_surface,
                             v.held_truth, opt, s.apple_mesh.get());
    }
    // Not DoNotOptimize(r.hand_sdf_mean): on a double it garbled the value (GCC 12, benchmark 1.7).
    benchmark::DoNotOptimize(r.object_contact.predicted);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["grasps_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["object_contacts"] = double(r.object_contact.predicted);
  state.counters["fingertips"] = r.fingertips;
  state.counters["hand_sdf_mm"] = 1e3 * r.hand_sdf_mean;
}
BENCHMARK(BM_ScoreSampleHeldObject)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// Grasps made by the dataset's own synthesis, as the demo's are: the built-in body standing
// (the grasp tests' start: arms lowered, soles on z = 0), each built-in object in turn 25 cm
// to the right and 35 cm in front at 1 m, grasp::synthesize_grasp without a scene (as
// `mogras baseline` calls it), so the hand closes around the object. Scored in a room of its
// own (a table top below the objects, a wall behind) with the bench's floor surface, the truth
// by the exact distance (frame_contacts), every object's ObjectDistances. About 8 s to set up.
struct Synthesized {
  std::deque<object::Object> objects;
  std::deque<eval::ObjectDistances> distances;
  std::vector<body::RowMatX3d> vertices;
  std::vector<eval::PlacedObject> placed;
  std::vector<const eval::ObjectDistances*> queries;
  std::vector<eval::SampleTruth> truth;
  std::unique_ptr<eval::ScenePenetrationField> field;
  int successes = 0;
};

const Synthesized& synthesized() {
  static const Synthesized* s = [] {
    auto* x = new Synthesized;
    const Setup& base = setup();
    const auto& b = test_support::builtin_body();
    const grasp::GraspBody gb = grasp::make_grasp_body(b.model);
    body::FullPose start;
    start.rotations.assign(body::kNumJoints, Vec3d::Zero());
    start.rotations[body::kPelvis] = Vec3d(M_PI / 2, 0, 0);
    start.rotations[body::kLeftShoulder] = Vec3d(0, 0, -1.2);
    start.rotations[body::kRightShoulder] = Vec3d(0, 0, 1.2);
    start = body::clamp_to_limits(start);
    start.transl.z() = -body::pose_vertices(b.model, body::body_pose(start)).col(2).minCoeff();
    const Vec3d at(-0.25, -0.35, 1.0);
    const grasp::SynthesisOptions so;
    const grasp::SceneFieldsView blind;
    for (const std::string& name : object::builtin_object_names()) {
      x->objects.push_back(object::make_builtin_object(name));
      const object::Object& o = x->objects.back();
      x->distances.emplace_back(o.sdf, o.mesh, name);
      const geometry::MeshPredicates exact(o.mesh, name);
      for (const double yaw : {x->objects.size() % 2 ? 0.4 : 1.9}) {
        eval::PlacedObject p;
        p.sdf = &o.sdf;
        p.rotation = Eigen::AngleAxisd(yaw, Vec3d::UnitZ()).toRotationMatrix();
        p.translation = at - p.rotation * (0.5 * (o.bounds.lo + o.bounds.hi));
        grasp::GraspObject go = grasp::make_grasp_object(o.mesh, o.sdf, p.rotation, p.translation);
        go.exact = &exact;
        const grasp::GraspResult g = grasp::synthesize_grasp(gb, start, go, blind, so);
        x->successes += g.success ? 1 : 0;
        x->vertices.push_back(body::pose_vertices(b.model, body::body_pose(g.pose)));
        p.exact = &exact;
        p.exact_band = 0.025;
        const auto fc =
            eval::frame_contacts(x->vertices.back(), b.groups, &p, {}, &base.floor_surface);
        x->truth.push_back({fc.object, fc.floor});
        p.exact = nullptr;  // scored with the Embree distances
        x->placed.push_back(p);
        x->queries.push_back(&x->distances.back());
      }
    }
    // A table top 15 cm below the objects' centre, clear of the body (which stands at y ~ 0),
    // and a wall behind it.
    const double top = at.z() - 0.15;
    const geometry::TriMesh room = boxes(
        {{Vec3d(at.x() - 0.2, at.y() - 0.35, top - 0.04), Vec3d(at.x() + 0.2, at.y() + 0.1, top)},
         {Vec3d(-2.0, at.y() - 0.6, 0.0), Vec3d(2.0, at.y() - 0.55, 2.4)}});
    Box3d region;
    for (const auto& v : x->vertices)
      for (Eigen::Index i = 0; i < v.rows(); ++i) region.extend(v.row(i).transpose());
    x->field = std::make_unique<eval::ScenePenetrationField>(room, base.lattice, region);
    return x;
  }();
  return *s;
}

// Arg 0: the grasps in turn; 1: with the caches evicted before each (as evaluate meets them).
void BM_ScoreSynthesizedGrasp(benchmark::State& state) {
  const Synthesized& s = synthesized();
  const Setup& base = setup();
  const auto& b = test_support::builtin_body();
  const eval::BenchmarkOptions opt;
  eval::SampleScore r;
  std::size_t k = 0, near = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % s.vertices.size();
    if (state.range(0) == 1) evict_caches(state, s.vertices[i]);
    r = eval::score_sample(s.vertices[i], b.groups, s.placed[i], s.field.get(), &base.floor_surface,
                           s.truth[i], opt, s.queries[i]);
    near += r.object_contact.predicted;
    benchmark::DoNotOptimize(r.object_contact.predicted);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["grasps_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["object_contacts"] = double(near) / double(std::max<std::size_t>(1, k));
  state.counters["successes"] = s.successes;
  state.counters["hand_sdf_mm"] = 1e3 * r.hand_sdf_mean;
  state.counters["f1"] = r.object_contact.f1;
}
BENCHMARK(BM_ScoreSynthesizedGrasp)->DenseRange(0, 1)->Unit(benchmark::kMicrosecond);

void BM_ScenePenetration(benchmark::State& state) {
  const Setup& s = setup();
  std::vector<Vec3f> pts(std::size_t(s.vertices.rows()));
  for (std::size_t i = 0; i < pts.size(); ++i)
    pts[i] = s.vertices.row(Eigen::Index(i)).transpose().cast<float>();
  // state.range(0): 1 with the body's spatial order (runs decided by their box), 0 without.
  const auto& order = test_support::builtin_body().groups.spatial;
  const std::span<const std::uint32_t> o =
      state.range(0) ? std::span<const std::uint32_t>(order) : std::span<const std::uint32_t>();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        s.field->measure(pts, o, body::VertexGroups::kSpatialChunk).offset_worst);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ScenePenetration)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_PoseAndScore(benchmark::State& state) {
  const Setup& s = setup();
  const auto& b = test_support::builtin_body();
  const eval::BenchmarkOptions opt;
  for (auto _ : state) {
    const auto v = body::pose_vertices(b.model, s.pose);
    benchmark::DoNotOptimize(
        eval::score_sample(v, b.groups, s.object, s.field.get(), &s.floor_surface, s.truth, opt)
            .failed);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseAndScore)->Unit(benchmark::kMicrosecond);

void BM_BuildField(benchmark::State& state) {
  const Setup& s = setup();
  Box3d region;
  for (Eigen::Index i = 0; i < s.vertices.rows(); ++i) region.extend(s.vertices.row(i).transpose());
  for (auto _ : state) {
    eval::ScenePenetrationField f(s.obstacles, s.lattice, region);
    benchmark::DoNotOptimize(f.half_voxels());
  }
}
BENCHMARK(BM_BuildField)->Unit(benchmark::kMillisecond);

// The distance queries of one built-in object (Embree scene, face normals, support table),
// built once per object in `mogras evaluate`.
void BM_ObjectDistances(benchmark::State& state) {
  static const char* names[] = {"apple", "box", "mug"};
  const object::Object obj = object::make_builtin_object(names[state.range(0)]);
  for (auto _ : state) {
    const eval::ObjectDistances d(obj.sdf, obj.mesh, "object");
    benchmark::DoNotOptimize(&d);
  }
  state.counters["vertices"] = static_cast<double>(obj.mesh.num_vertices());
  state.counters["faces"] = static_cast<double>(obj.mesh.num_faces());
}
BENCHMARK(BM_ObjectDistances)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
