// Issue 6 acceptance harness (not a ctest): grasp synthesis on the built-in procedural rooms
// with the built-in objects and the real object meshes, reporting the acceptance table.
//
//   grasp_acceptance [--grasps N] [--threads T] [--seed S] [--objects DIR] [--edge-placement]
//                    [--verbose] [--set key=value ...]
//
// Scenes: procedural rooms (scene/procedural.hpp) with the floor warp switched off (flat
// floor at z = 0, as after the pipeline's floor refinement), collision fields on a 2 cm grid
// (scene::build_collision_fields) and receptacles (scene::extract_receptacles, heights
// 0.35 - 1.3 m). Body spots: on each receptacle's four bounding-box edges at 1/4, 1/2 and 3/4
// of the edge, the root 30 cm outside the edge; kept when a standing body there has under
// 0.5 % of its vertices in occupied voxels and nothing under its feet. Objects (cycled over
// the spots): the built-in shapes (object/procedural_objects.hpp) and the meshes in DIR
// (default /work/shared/data/real/objects/, object::load_object; the bunny is Y-up, the
// mustard bottle Z-up). Placement: object::place_object within 55 cm of the root (random yaw,
// clutter and occupancy checks on; Rng keyed by seed, room, receptacle, edge, spot), the body
// then turned to face the object with it 18 cm to the right (in front of the right hand).
// --edge-placement: the harness's own rule instead (object on the edge point moved inward by
// its half width + 6 cm, yaw 0, clutter checked in the occupancy grid; body 18 cm to the
// object's left, facing the receptacle).
// Start pose: the rest pose rotated to Z-up (Rx(+90 deg)) with the yaw, arms lowered 1.2 rad,
// soles on the floor. Grasps run in parallel over OpenMP (synthesize_grasp with one thread
// each); the time per grasp per core is the thread CPU time of synthesize_grasp (the wall time
// per thread is printed too). --set overrides SynthesisOptions fields for tuning (keys below).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mogras/body/joint_limits.hpp"
#include "mogras/body/skin.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/eval/grasp_metrics.hpp"
#include "mogras/geometry/rotation.hpp"
#include "mogras/grasp/grasp_body.hpp"
#include "mogras/grasp/grasp_synthesis.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/object/object.hpp"
#include "mogras/object/object_library.hpp"
#include "mogras/object/placement.hpp"
#include "mogras/object/procedural_objects.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/procedural.hpp"
#include "mogras/scene/receptacles.hpp"

using namespace mogras;

namespace {

struct Room {
  scene::Scene scene;
  scene::CollisionFields fields;
};

struct Placement {
  int room = 0;
  int object = 0;
  Vec3d position = Vec3d::Zero();  // object frame origin (base centre) in the world
  Mat3d rotation = Mat3d::Identity();
  body::FullPose start;
  double receptacle_height = 0.0;
};

body::FullPose standing_start(const grasp::GraspBody& gb, const Vec3d& root_xy, double yaw) {
  body::FullPose p;
  p.rotations.assign(body::kNumJoints, Vec3d::Zero());
  // Facing -Y at yaw 0 (Rx(+90 deg) maps the canonical facing +Z to -Y).
  const Mat3d R = Eigen::AngleAxisd(yaw, Vec3d::UnitZ()).toRotationMatrix() *
                  Eigen::AngleAxisd(M_PI / 2, Vec3d::UnitX()).toRotationMatrix();
  p.rotations[body::kPelvis] = geometry::axis_angle(R);
  p.rotations[body::kLeftShoulder] = Vec3d(0, 0, -1.2);
  p.rotations[body::kRightShoulder] = Vec3d(0, 0, 1.2);
  p = body::clamp_to_limits(p);
  const Vec3d j0 = gb.shaped.joints[body::kPelvis];
  p.transl = Vec3d(root_xy.x(), root_xy.y(), 0.0) - Vec3d(j0.x(), j0.y(), 0.0);
  body::Kinematics kin;
  body::forward_kinematics(*gb.model, gb.shaped, p, kin);
  body::VertexList soles = gb.groups.soles[0];
  soles.insert(soles.end(), gb.groups.soles[1].begin(), gb.groups.soles[1].end());
  body::RowMatX3d v;
  body::pose_vertices(*gb.model, gb.shaped, kin, soles, v);
  p.transl.z() -= v.col(2).minCoeff();
  return p;
}

double occupied_fraction(const grasp::GraspBody& gb, const body::FullPose& p,
                         const geometry::VoxelGrid& grid) {
  body::Kinematics kin;
  body::forward_kinematics(*gb.model, gb.shaped, p, kin);
  body::RowMatX3d v;
  body::pose_vertices(*gb.model, gb.shaped, kin, v);
  std::size_t inside = 0;
  for (Eigen::Index i = 0; i < v.rows(); ++i)
    if (grid.occupied(Vec3f(v.row(i).transpose().cast<float>()))) ++inside;
  return double(inside) / double(v.rows());
}

bool box_free(const geometry::VoxelGrid& grid, const Vec3d& lo, const Vec3d& hi) {
  const double h = grid.voxel_size() * 0.5;
  for (double z = lo.z(); z <= hi.z(); z += h)
    for (double y = lo.y(); y <= hi.y(); y += h)
      for (double x = lo.x(); x <= hi.x(); x += h)
        if (grid.occupied(Vec3f(float(x), float(y), float(z)))) return false;
  return true;
}

// The options the acceptance figures are measured with (docs/grasp-synthesis.md).
// The options the acceptance figures are measured with: SynthesisOptions' defaults (tuned
// on this harness, docs/performance.md).
grasp::SynthesisOptions acceptance_options() {
  return grasp::SynthesisOptions{};
}

double thread_cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Stats {
  double sum = 0, max = 0;
  std::size_t n = 0;
  void add(double v) {
    sum += v;
    max = std::max(max, v);
    ++n;
  }
  double mean() const { return n ? sum / double(n) : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
  int target = 200, threads = omp_get_max_threads();
  std::uint64_t seed = 6;
  bool verbose = false;
  std::vector<std::string> sets;
  bool library_placement = true;
  std::filesystem::path object_dir = "/work/shared/data/real/objects";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--grasps")
      target = std::atoi(next());
    else if (a == "--threads")
      threads = std::atoi(next());
    else if (a == "--seed")
      seed = std::strtoull(next(), nullptr, 10);
    else if (a == "--objects")
      object_dir = next();
    else if (a == "--verbose")
      verbose = true;
    else if (a == "--edge-placement")
      library_placement = false;
    else if (a == "--set")
      sets.push_back(next());
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }

  Stopwatch setup;
  const body::BodyModel model = body::make_builtin_body();
  const grasp::GraspBody gb = grasp::make_grasp_body(model);

  // Objects.
  std::vector<object::Object> objects;
  for (const std::string& name : object::builtin_object_names())
    objects.push_back(object::make_builtin_object(name));
  std::size_t real_objects = 0;
  const std::vector<std::pair<std::string, bool>> real = {{"bunny_binary.ply", true},
                                                          {"ycb_mustard_bottle.obj", false}};
  for (const auto& [file, y_up] : real) {
    const auto path = object_dir / file;
    if (!std::filesystem::exists(path)) continue;
    object::LibraryOptions lo;
    lo.up_axis = y_up ? "+y" : "+z";
    objects.push_back(object::load_object(path, lo));
    ++real_objects;
  }

  // Rooms and placements.
  scene::ProceduralOptions po;
  po.offset = {0.0, 0.0};
  po.max_tilt_deg = 0.0;
  po.min_waves = po.max_waves = 0;
  po.step_probability = 0.0;
  po.noise_sigma = {0.0, 0.0};
  scene::ReceptacleOptions ro;
  ro.min_height = 0.35;
  ro.max_height = 1.3;
  object::PlacementOptions placement_options;
  placement_options.reach_radius = 0.55;
  // Objects under a shelf board lie in column-filled (occupied) space: unreachable.
  placement_options.use_occupancy = true;
  std::vector<Room> rooms;
  std::vector<Placement> placements;
  for (int r = 0; int(placements.size()) < target && r < 200; ++r) {
    rooms.emplace_back();
    Room& room = rooms.back();
    room.scene = scene::build_scene(scene::make_room_spec(po, seed, r));
    room.fields = scene::build_collision_fields(room.scene);
    const auto recs = scene::extract_receptacles(room.scene, ro);
    const geometry::VoxelGrid& grid = room.fields.occupancy;
    const object::PlacementScene pscene(room.scene, &room.fields);
    int per_room = 0;
    for (const scene::Receptacle& rec : recs) {
      for (int edge = 0; edge < 4 && per_room < 30; ++edge) {
        for (double frac : {0.25, 0.5, 0.75}) {
          if (int(placements.size()) >= target || per_room >= 30) break;
          const object::Object& obj = objects[placements.size() % objects.size()];
          const Vec3d lo = rec.bounds.lo, hi = rec.bounds.hi;
          // Inward direction f and the edge point e.
          Vec3d f, e;
          if (edge == 0)
            f = Vec3d(0, 1, 0), e = Vec3d(lo.x() + frac * (hi.x() - lo.x()), lo.y(), 0);
          if (edge == 1)
            f = Vec3d(-1, 0, 0), e = Vec3d(hi.x(), lo.y() + frac * (hi.y() - lo.y()), 0);
          if (edge == 2)
            f = Vec3d(0, -1, 0), e = Vec3d(lo.x() + frac * (hi.x() - lo.x()), hi.y(), 0);
          if (edge == 3)
            f = Vec3d(1, 0, 0), e = Vec3d(lo.x(), lo.y() + frac * (hi.y() - lo.y()), 0);
          // Standing body facing the receptacle, 30 cm outside the edge.
          const Vec3d left = Vec3d::UnitZ().cross(f);
          Vec3d root = e - 0.30 * f + 0.18 * left;
          Vec3d facing = f;
          Placement p;
          p.room = int(rooms.size()) - 1;
          p.object = int(placements.size() % objects.size());
          p.receptacle_height = rec.height;
          if (library_placement) {
            // object::place_object within reach of the root; the body then faces the object
            // turned so that it lies in front of the right hand (18 cm to the right).
            root = e - 0.30 * f;
            Rng rng({seed, std::uint64_t(r), std::uint64_t(&rec - recs.data()), std::uint64_t(edge),
                     std::uint64_t(frac * 4)});
            const object::PlacementResult pr =
                object::place_object(pscene, rec, obj, root.head<2>(), rng, placement_options);
            if (!pr.placed) continue;
            p.position = pr.translation;
            p.rotation = pr.pose.block<3, 3>(0, 0);
            Vec3d d = pr.translation - root;
            d.z() = 0;
            if (d.norm() < 0.25) continue;
            const double theta = std::asin(std::min(0.9, 0.18 / d.norm()));
            facing = Eigen::AngleAxisd(theta, Vec3d::UnitZ()) * d.normalized();
          } else {
            const Vec3d size = obj.bounds.size();
            const double inset = 0.5 * std::max(size.x(), size.y()) + 0.06;
            const Vec3d pos = e + inset * f + Vec3d(0, 0, rec.height + 0.001);
            // Surface under the base, nothing in the object's box.
            if (!grid.occupied(Vec3f(pos.cast<float>() - Vec3f(0, 0, 0.01f)))) continue;
            const Vec3d half(0.5 * size.x(), 0.5 * size.y(), 0.0);
            if (!box_free(grid, pos - half + Vec3d(0, 0, 0.025),
                          pos + half + Vec3d(0, 0, size.z())))
              continue;
            p.position = pos;
          }
          const double yaw = std::atan2(facing.y(), facing.x()) - std::atan2(-1.0, 0.0);
          p.start = standing_start(gb, root, yaw);
          if (occupied_fraction(gb, p.start, grid) > 0.005) continue;
          if (!box_free(grid, root - Vec3d(0.25, 0.25, 0) + Vec3d(0, 0, 0.03),
                        root + Vec3d(0.25, 0.25, 0.1)))
            continue;
          placements.push_back(p);
          ++per_room;
        }
      }
    }
  }
  const double setup_seconds = setup.seconds();
  std::printf("setup: %zu rooms, %zu objects (%zu real), %zu placements, %.1f s\n", rooms.size(),
              objects.size(), real_objects, placements.size(), setup_seconds);
  std::fflush(stdout);

  // Grasps.
  grasp::SynthesisOptions so = acceptance_options();
  so.threads = 1;
  for (const std::string& kv : sets) {
    const auto eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    const double value = eq == std::string::npos ? 0.0 : std::atof(kv.c_str() + eq + 1);
    if (key == "hand_margin")
      so.grasp.hand_margin = value;
    else if (key == "scene_margin")
      so.grasp.scene_margin = value;
    else if (key == "body_scene")
      so.grasp.weights.body_scene = value;
    else if (key == "hand_object")
      so.grasp.weights.hand_object = value;
    else if (key == "contact")
      so.grasp.weights.contact = value;
    else if (key == "pinch_max_width")
      so.choice.pinch_max_width = value;
    else if (key == "tripod_max_width")
      so.choice.tripod_max_width = value;
    else if (key == "hand_scene_samples")
      so.hand_scene_samples = int(value);
    else if (key == "iterations")
      so.solve.lm.max_iterations = int(value);
    else if (key == "pregrasp_iterations")
      so.solve.pregrasp_lm.max_iterations = int(value);
    else if (key == "lean")
      so.lean = value != 0;
    else if (key == "crouch")
      so.crouch = value != 0;
    else if (key == "top_down")
      so.top_down = value != 0;
    else if (key == "offsets") {
      so.approach_offsets = {0.0};
      if (value > 0) so.approach_offsets = {0.0, -value * M_PI / 180, value * M_PI / 180};
    } else {
      std::fprintf(stderr, "unknown --set key %s\n", key.c_str());
      return 2;
    }
  }
  const int n = int(placements.size());
  // Exact mesh distances for the metrics and hard limits, as in the pipeline.
  std::vector<std::unique_ptr<const geometry::MeshPredicates>> exact(objects.size());
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].check.watertight)
      exact[i] =
          std::make_unique<const geometry::MeshPredicates>(objects[i].mesh, objects[i].source);
  std::vector<grasp::GraspResult> results(n);
  std::vector<double> cpu(n);
  Stopwatch wall;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int i = 0; i < n; ++i) {
    const Placement& p = placements[i];
    const object::Object& obj = objects[p.object];
    grasp::GraspObject go = grasp::make_grasp_object(obj.mesh, obj.sdf, p.rotation, p.position);
    go.exact = exact[p.object].get();
    const Room& room = rooms[p.room];
    const double c0 = thread_cpu_seconds();
    results[i] =
        grasp::synthesize_grasp(gb, p.start, go, {&room.fields.sdf, &room.fields.occupancy}, so);
    cpu[i] = thread_cpu_seconds() - c0;
  }
  const double wall_seconds = wall.seconds();

  // Table.
  Stats scene_pen, floor_pen, depth_mean, depth_max, tips, feet, seconds, cpu_seconds;
  std::size_t success = 0, with_palm = 0, tips3 = 0;
  std::map<std::string, int> chosen_kind, failure_reason;
  std::map<std::string, std::pair<int, int>> per_object;
  for (int i = 0; i < n; ++i) {
    const grasp::GraspResult& r = results[i];
    seconds.add(r.seconds);
    cpu_seconds.add(cpu[i]);
    auto& po_count = per_object[objects[placements[i].object].id];
    ++po_count.second;
    if (verbose || !r.success)
      std::printf("%3d %-18s h=%.2f %-8s %s  %s\n", i, objects[placements[i].object].id.c_str(),
                  placements[i].receptacle_height, r.success ? "ok" : "FAIL",
                  r.candidates[r.chosen].start.name().c_str(),
                  r.candidates[r.chosen].limits.reason.c_str());
    if (!r.success) {
      std::string reason = r.candidates[r.chosen].limits.reason;
      reason = reason.substr(0, reason.find_first_of("0123456789("));
      ++failure_reason[reason];
      continue;
    }
    ++success;
    ++po_count.first;
    const eval::GraspMetrics& m = r.metrics;
    scene_pen.add(100 * m.scene_penetration);
    floor_pen.add(100 * m.floor_penetration);
    depth_mean.add(1e3 * m.hand_mean_depth);
    depth_max.add(1e3 * m.hand_max_depth);
    tips.add(m.fingertips_in_contact);
    if (m.palm_contact) ++with_palm;
    if (m.fingertips_in_contact >= 3) ++tips3;
    feet.add(1e3 * m.feet_height);
    ++chosen_kind[r.candidates[r.chosen].start.name()];
  }
  const double rate = n ? 100.0 * double(success) / n : 0.0;
  std::printf("\n| metric (over successful grasps) | value | target |\n|---|---|---|\n");
  std::printf("| grasps | %d (%zu rooms, %zu objects incl. %zu real) | >= 200 |\n", n, rooms.size(),
              objects.size(), real_objects);
  std::printf("| success rate | %.1f %% (%zu / %d) | >= 90 %% |\n", rate, success, n);
  std::printf("| scene penetration (%% body vertices) | mean %.3f, max %.3f | < 1 %% |\n",
              scene_pen.mean(), scene_pen.max);
  std::printf("| floor penetration (%% foot vertices) | mean %.4f, max %.4f | < 0.01 %% |\n",
              floor_pen.mean(), floor_pen.max);
  std::printf(
      "| hand-object penetration (mm) | mean depth %.3f, max depth mean %.3f / max "
      "%.3f | < 2 mm |\n",
      depth_mean.mean(), depth_max.mean(), depth_max.max);
  std::printf(
      "| fingertips in contact (5 mm) | mean %.2f; >= 3: %zu / %zu; palm %zu / %zu | >= 3 "
      "+ palm |\n",
      tips.mean(), tips3, success, with_palm, success);
  std::printf("| feet distance to floor (mm) | mean %.2f, max %.2f | < 20 mm |\n", feet.mean(),
              feet.max);
  std::printf(
      "| time per grasp per core (s) | CPU mean %.2f, max %.2f; wall per thread mean "
      "%.2f (%.1f s on %d threads) | ~1 s |\n",
      cpu_seconds.mean(), cpu_seconds.max, seconds.mean(), wall_seconds, threads);
  std::size_t candidates = 0, accepted = 0, resolved = 0, adopted = 0, chosen_resolved = 0;
  for (const grasp::GraspResult& r : results) {
    for (const grasp::CandidateDiagnostics& c : r.candidates) {
      ++candidates;
      accepted += c.accepted;
      resolved += c.contact_resolved;
      adopted += c.contact_adopted;
    }
    chosen_resolved += r.candidates[r.chosen].contact_adopted;
  }
  std::printf("\ncandidates %zu, accepted %zu, hand re-solves %zu (kept %zu; %zu of the chosen)",
              candidates, accepted, resolved, adopted, chosen_resolved);
  std::printf("\nchosen starts:");
  for (const auto& [k, c] : chosen_kind) std::printf(" %s=%d", k.c_str(), c);
  std::printf("\nfailures:");
  for (const auto& [k, c] : failure_reason) std::printf(" [%s]=%d", k.c_str(), c);
  std::printf("\nper object (ok/total):");
  for (const auto& [k, c] : per_object) std::printf(" %s=%d/%d", k.c_str(), c.first, c.second);
  std::printf("\n");
  return 0;
}
