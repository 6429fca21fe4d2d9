// The approach infill (motion::infill) against a plain peer, on the built-in body: from the
// same boundary frame (motion::choose_boundary) to the same standing reach pose, with the same
// number of frames as the real plan, the peer eases the root translation linearly and every
// joint rotation by quaternion slerp, both with a smoothstep (3u^2 - 2u^3); no footstep plan,
// no IK (what a first version or a numpy script would do). The last frame is the grasp pose.
//
// Cases: three procedural walks (3 s: 1.2 m/s straight, 0.8 m/s turning left 0.4 rad/s,
// 1.4 m/s turning right 0.3 rad/s) x a grasp pelvis 0.3 .. 1.5 m ahead of the walk's last pelvis,
// -0.25 / 0 / +0.25 m sideways, the grasp heading 0, +-35, +-70 degrees off the walk's (the
// reach pose of tests/unit/motion/test_infill.cpp). A case counts when the real infill is
// feasible. Metrics per case over the infill window [boundary, grasp] as the sequence stage
// measures it (frames b - 1 and b of the walk, the infill, the grasp held one more frame), with
// eval::motion_quality and eval::velocity_jump; then the median and the worst over the cases.
// "Planted ankle travel": the ankle path length over steps in which the real plan holds that
// foot planted (the feet that should not move); the progress rate is the pelvis speed along the
// boundary's heading (negative: it moves back); for reference, the walk's own velocity jump
// (frames 1 .. b - 1: the stage's bound at both ends) and peak ankle speed (frames 0 .. b). Also:
// the real method's cases outside the sequence stage's QualityLimits and where its five largest
// interior velocity jumps are. Then Google Benchmark times one infill call per case and method
// (walk kinematics and boundary precomputed); the table's time rows are its wall and CPU times.
//
//   OMP_NUM_THREADS=1 build/tests/bench/infill_peer [--benchmark_filter=none]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/skeleton.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/dataset/sequence_stage.hpp"
#include "mogras/eval/motion_quality.hpp"
#include "mogras/geometry/rotation.hpp"
#include "mogras/motion/gait.hpp"
#include "mogras/motion/infill.hpp"

#include "builtin_body.hpp"
#include "reach_pose.hpp"

using namespace mogras;

namespace {

// ---- The peer ------------------------------------------------------------------------------

/// m frames after walk frame b: smoothstep-eased lerp of transl, slerp of every rotation.
std::vector<body::FullPose> peer_infill(const motion::Clip& walk, int b,
                                        const body::FullPose& grasp, int m) {
  const body::FullPose a = motion::frame_full_pose(walk.frames[static_cast<std::size_t>(b)]);
  const std::size_t nj = a.rotations.size();
  std::vector<Eigen::Quaterniond> qa(nj), qg(nj);
  for (std::size_t j = 0; j < nj; ++j) {
    qa[j] = Eigen::Quaterniond(geometry::rodrigues(a.rotations[j]));
    qg[j] = Eigen::Quaterniond(geometry::rodrigues(grasp.rotations[j]));
  }
  std::vector<body::FullPose> out(static_cast<std::size_t>(m));
  for (int i = 1; i < m; ++i) {
    const double u = static_cast<double>(i) / m, s = u * u * (3.0 - 2.0 * u);
    body::FullPose& p = out[static_cast<std::size_t>(i - 1)];
    p.transl = a.transl + s * (grasp.transl - a.transl);
    p.rotations.resize(nj);
    for (std::size_t j = 0; j < nj; ++j)
      p.rotations[j] = geometry::axis_angle(qa[j].slerp(s, qg[j]).toRotationMatrix());
  }
  out.back() = grasp;
  return out;
}

// ---- Cases ---------------------------------------------------------------------------------

const body::BodyModel& model() {
  return test_support::builtin_body().model;
}
const body::ShapedBody& shaped() {
  static const body::ShapedBody s = body::shape_body(model(), {});
  return s;
}

body::FullPose reach_pose(const Vec2d& xy, double heading) {
  return test_support::reach_pose(shaped(), xy, heading);
}

struct Walk {
  const char* name;
  motion::Clip clip;
  motion::WalkKinematics kin;
};

struct Case {
  int walk = 0;
  double ahead = 0, lateral = 0, heading_deg = 0;
  body::FullPose grasp;
  int boundary = -1;
  motion::InfillPlan plan;
};

struct Metrics {
  double skate_max = 0, skate_mean = 0, floor_pen = 0, floating_max = 0;
  double floating_frames = 0;
  double vj_boundary = 0, vj_arrival = 0, vj_interior = 0, vj_walk = 0;
  double progress_min = 0, planted_travel = 0, ankle_speed = 0, walk_ankle_speed = 0;
  int vj_frame = -1, vj_joint = -1;  ///< of vj_interior: infill frame (1 .. m - 1), joint
};

/// The metrics of infill `frames` after walk frame b; `planted` the real plan's feet.
Metrics evaluate(const Walk& w, int b, const std::vector<body::FullPose>& frames,
                 const std::vector<std::array<bool, 2>>& planted) {
  // Frames b - 1, b, the infill (b + 1 .. b + m, the last the grasp), the grasp held once.
  std::vector<body::FullPose> poses;
  for (int f = b - 1; f <= b; ++f)
    poses.push_back(motion::frame_full_pose(w.clip.frames[static_cast<std::size_t>(f)]));
  poses.insert(poses.end(), frames.begin(), frames.end());
  poses.push_back(frames.back());
  const int m = static_cast<int>(frames.size());
  std::vector<body::RowMatX3d> V(poses.size());
  std::vector<std::vector<Vec3d>> J(poses.size());
  body::Kinematics k;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    body::forward_kinematics(model(), shaped(), poses[i], k);
    body::pose_vertices(model(), shaped(), k, V[i]);
    J[i] = k.positions;
  }
  const auto& groups = test_support::builtin_body().groups;
  eval::MotionQualityOptions qo;
  qo.fps = w.clip.fps;
  const eval::MotionQuality q = eval::motion_quality(V, J, groups, qo, 1, m + 1);
  Metrics r;
  r.skate_max = q.max_skating;
  r.skate_mean = q.mean_skating;
  r.floor_pen = q.floor_penetration;
  r.floating_max = q.max_floating;
  r.floating_frames = q.floating_frames;
  r.vj_boundary = eval::velocity_jump(J, 1, qo.fps);
  r.vj_arrival = eval::velocity_jump(J, m + 1, qo.fps);
  for (int f = 2; f <= m; ++f)  // infill frames 1 .. m - 1 (eval::velocity_jump, per joint)
    for (std::size_t j = 0; j < J[0].size(); ++j) {
      const auto u = static_cast<std::size_t>(f);
      const double a = (J[u + 1][j] - 2.0 * J[u][j] + J[u - 1][j]).norm() * qo.fps;
      if (a <= r.vj_interior) continue;
      r.vj_interior = a;
      r.vj_frame = f - 1;
      r.vj_joint = static_cast<int>(j);
    }
  constexpr int kAnkle[2] = {body::kLeftAnkle, body::kRightAnkle};
  for (int f = 1; f <= b; ++f) {
    const auto u = static_cast<std::size_t>(f);
    if (f < b) r.vj_walk = std::max(r.vj_walk, eval::velocity_jump(w.kin.joints, f, qo.fps));
    for (const int a : kAnkle) {
      const auto ua = static_cast<std::size_t>(a);
      const double v = (w.kin.joints[u][ua] - w.kin.joints[u - 1][ua]).norm() * qo.fps;
      r.walk_ankle_speed = std::max(r.walk_ankle_speed, v);
    }
  }
  const Vec2d d = motion::pose_heading(poses[1]);
  r.progress_min = INFINITY;
  for (int i = 2; i <= m + 1; ++i) {
    const auto u = static_cast<std::size_t>(i);
    r.progress_min = std::min(r.progress_min, (J[u][0] - J[u - 1][0]).head<2>().dot(d) * qo.fps);
    for (int s = 0; s < 2; ++s) {
      const auto ua = static_cast<std::size_t>(kAnkle[s]);
      r.ankle_speed = std::max(r.ankle_speed, (J[u][ua] - J[u - 1][ua]).norm() * qo.fps);
      const bool before = i == 2 || planted[u - 3][static_cast<std::size_t>(s)];
      if (before && planted[u - 2][static_cast<std::size_t>(s)])
        r.planted_travel += (J[u][static_cast<std::size_t>(kAnkle[s])] -
                             J[u - 1][static_cast<std::size_t>(kAnkle[s])])
                                .norm();
    }
  }
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// benchmark name -> wall and CPU time per infill (us)
std::map<std::string, std::pair<double, double>> g_us;

class Collector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration && !r.error_occurred)
        g_us[r.benchmark_name()] = {r.GetAdjustedRealTime(), r.GetAdjustedCPUTime()};
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const motion::InfillOptions io;
  const struct {
    const char* name;
    double speed, turn_rate;
  } walk_specs[] = {{"straight 1.2 m/s", 1.2, 0.0},
                    {"left 0.8 m/s 0.4 rad/s", 0.8, 0.4},
                    {"right 1.4 m/s -0.3 rad/s", 1.4, -0.3}};
  std::vector<Walk> walks;
  for (const auto& s : walk_specs) {
    motion::GaitOptions g;
    g.duration = 3.0;
    g.speed = s.speed;
    g.turn_rate = s.turn_rate;
    Walk w{s.name, motion::make_walk(model(), g), {}};
    w.kin = motion::walk_kinematics(model(), shaped(), w.clip, io);
    walks.push_back(std::move(w));
  }
  std::vector<Case> cases;
  int tried = 0;
  for (int wi = 0; wi < static_cast<int>(walks.size()); ++wi)
    for (double ahead : {0.3, 0.7, 1.1, 1.5})
      for (double lateral : {-0.25, 0.0, 0.25})
        for (double off : {0.0, 35.0, -35.0, 70.0, -70.0}) {
          ++tried;
          const Walk& w = walks[static_cast<std::size_t>(wi)];
          Case c{wi, ahead, lateral, off, {}, -1, {}};
          const Vec3d& last = w.kin.joints.back()[0];
          const Vec2d d = motion::forward_direction(w.clip.frames.back());
          const Vec2d xy = last.head<2>() + ahead * d + lateral * Vec2d(-d.y(), d.x());
          c.grasp = reach_pose(xy, std::atan2(d.y(), d.x()) + radians(off));
          const motion::BoundaryChoice bc =
              motion::choose_boundary(model(), shaped(), w.clip, w.kin, c.grasp, io);
          if (bc.frame < 0) {
            std::printf("skipped (no boundary): %s ahead %.1f lateral %+.2f heading %+.0f: %s\n",
                        w.name, ahead, lateral, off, bc.reason.c_str());
            continue;
          }
          c.boundary = bc.frame;
          c.plan = motion::infill(model(), shaped(), w.clip, w.kin, bc.frame, c.grasp, io);
          if (!c.plan.feasible) {
            std::printf("skipped (infeasible): %s ahead %.1f lateral %+.2f heading %+.0f: %s\n",
                        w.name, ahead, lateral, off, c.plan.reason.c_str());
            continue;
          }
          cases.push_back(std::move(c));
        }

  // Quality of both methods.
  std::vector<Metrics> real, peer;
  const dataset::QualityLimits lim;
  int flagged = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const Walk& w = walks[static_cast<std::size_t>(c.walk)];
    const int m = static_cast<int>(c.plan.frames.size());
    real.push_back(evaluate(w, c.boundary, c.plan.frames, c.plan.planted));
    peer.push_back(
        evaluate(w, c.boundary, peer_infill(w.clip, c.boundary, c.grasp, m), c.plan.planted));
    const Metrics& r = real.back();
    std::string why;
    if (r.skate_max > lim.max_skating) why += " skating";
    if (r.floor_pen > lim.max_floor_penetration) why += " floor";
    if (r.floating_frames > lim.max_floating_frames) why += " floating";
    if (r.vj_boundary > r.vj_walk || r.vj_arrival > r.vj_walk) why += " end-jump";
    if (std::max({r.vj_boundary, r.vj_arrival, r.vj_interior}) > lim.max_velocity_jump)
      why += " jump";
    if (r.progress_min < -1e-9) why += " backwards";
    if (r.planted_travel > 1e-4) why += " planted-travel";
    if (why.empty()) continue;
    ++flagged;
    std::printf(
        "real outside the stage limits (%s): %s ahead %.1f lateral %+.2f heading %+.0f | "
        "skate %.4f m/s, floor %.4f m, floating %d, jumps boundary %.3f arrival %.3f interior "
        "%.3f (walk %.3f) m/s, progress %.3f m/s, planted travel %.5f m\n",
        why.c_str() + 1, w.name, c.ahead, c.lateral, c.heading_deg, r.skate_max, r.floor_pen,
        static_cast<int>(r.floating_frames), r.vj_boundary, r.vj_arrival, r.vj_interior, r.vj_walk,
        r.progress_min, r.planted_travel);
  }

  // Where the real method's largest interior velocity jumps are (the five worst cases).
  std::vector<std::size_t> order(cases.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return real[a].vj_interior > real[b].vj_interior;
  });
  for (std::size_t k = 0; k < std::min<std::size_t>(5, order.size()); ++k) {
    const Case& c = cases[order[k]];
    const Metrics& r = real[order[k]];
    const auto& pl = c.plan.planted;
    const auto at = [&](int i) {  // planted feet (L, R) at infill frame i (0: the boundary)
      if (i <= 0) return std::string("LR");
      const auto& p = pl[static_cast<std::size_t>(i - 1)];
      return std::string(p[0] ? "L" : "-") + (p[1] ? "R" : "-");
    };
    std::printf(
        "real interior jump %.3f m/s (walk %.3f): %s ahead %.1f lateral %+.2f heading %+.0f,"
        " %d steps, infill frame %d of %zu, joint %s, planted %s %s %s\n",
        r.vj_interior, r.vj_walk, walks[static_cast<std::size_t>(c.walk)].name, c.ahead, c.lateral,
        c.heading_deg, c.plan.steps, r.vj_frame, c.plan.frames.size(),
        std::string(body::joint_name(r.vj_joint)).c_str(), at(r.vj_frame - 1).c_str(),
        at(r.vj_frame).c_str(), at(r.vj_frame + 1).c_str());
  }

  // Timing: one infill call per case and method.
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case* c = &cases[i];
    const Walk* w = &walks[static_cast<std::size_t>(c->walk)];
    const std::string id = "/case:" + std::to_string(i);
    benchmark::RegisterBenchmark(("infill_real" + id).c_str(),
                                 [c, w, &io](benchmark::State& st) {
                                   for (auto _ : st) {
                                     motion::InfillPlan p =
                                         motion::infill(model(), shaped(), w->clip, w->kin,
                                                        c->boundary, c->grasp, io);
                                     benchmark::DoNotOptimize(p.frames.data());
                                   }
                                 })
        ->Unit(benchmark::kMicrosecond)
        ->MinTime(0.05);
    benchmark::RegisterBenchmark(("infill_peer" + id).c_str(),
                                 [c, w](benchmark::State& st) {
                                   const int m = static_cast<int>(c->plan.frames.size());
                                   for (auto _ : st) {
                                     auto p = peer_infill(w->clip, c->boundary, c->grasp, m);
                                     benchmark::DoNotOptimize(p.data());
                                   }
                                 })
        ->Unit(benchmark::kMicrosecond)
        ->MinTime(0.05);
  }
  Collector collector;
  benchmark::RunSpecifiedBenchmarks(&collector);
  benchmark::Shutdown();

  // The table.
  std::vector<double> frames;
  for (const Case& c : cases) frames.push_back(static_cast<double>(c.plan.frames.size()));
  std::printf(
      "\n%zu cases of %d (%d walks x 4 distances x 3 lateral x 5 headings), infill "
      "frames median %.0f (%.0f .. %.0f); real outside the stage limits: %d\n\n",
      cases.size(), tried, static_cast<int>(walks.size()), median(frames),
      *std::min_element(frames.begin(), frames.end()),
      *std::max_element(frames.begin(), frames.end()), flagged);
  std::printf("| metric (per case) | real median | real worst | peer median | peer worst |\n");
  std::printf("|---|---|---|---|---|\n");
  const auto row = [&](const char* label, double Metrics::*field, double scale, const char* fmt,
                       bool higher_is_better = false) {
    std::vector<double> a, b;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      a.push_back(real[i].*field * scale);
      b.push_back(peer[i].*field * scale);
    }
    const auto worst = [&](const std::vector<double>& v) {
      return higher_is_better ? *std::min_element(v.begin(), v.end())
                              : *std::max_element(v.begin(), v.end());
    };
    std::printf("| %s | ", label);
    std::printf(fmt, median(a));
    std::printf(" | ");
    std::printf(fmt, worst(a));
    std::printf(" | ");
    std::printf(fmt, median(b));
    std::printf(" | ");
    std::printf(fmt, worst(b));
    std::printf(" |\n");
  };
  row("planted-sole skating, max (cm/s)", &Metrics::skate_max, 100.0, "%.2f");
  row("planted-sole skating, mean (cm/s)", &Metrics::skate_mean, 100.0, "%.2f");
  row("floor penetration (mm)", &Metrics::floor_pen, 1000.0, "%.1f");
  row("floating frames", &Metrics::floating_frames, 1.0, "%.0f");
  row("floating height, max (cm)", &Metrics::floating_max, 100.0, "%.1f");
  row("velocity jump at the boundary (m/s)", &Metrics::vj_boundary, 1.0, "%.3f");
  row("velocity jump at the arrival (m/s)", &Metrics::vj_arrival, 1.0, "%.3f");
  row("largest interior velocity jump (m/s)", &Metrics::vj_interior, 1.0, "%.3f");
  row("(the walk's own velocity jump, m/s)", &Metrics::vj_walk, 1.0, "%.3f");
  row("min pelvis progress rate (m/s; worst = min)", &Metrics::progress_min, 1.0, "%.3f", true);
  row("planted ankle travel (cm)", &Metrics::planted_travel, 100.0, "%.2f");
  row("peak ankle speed (m/s)", &Metrics::ankle_speed, 1.0, "%.2f");
  row("(the walk's own peak ankle speed, m/s)", &Metrics::walk_ankle_speed, 1.0, "%.2f");
  // Times (benchmark names carry a "/min_time:..." suffix): [method][wall, CPU] per case.
  std::vector<double> t[2][2];
  const auto find = [](const std::string& prefix) {
    const auto it = g_us.lower_bound(prefix);
    return it != g_us.end() && it->first.compare(0, prefix.size(), prefix) == 0 ? &it->second
                                                                                : nullptr;
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string id = "/case:" + std::to_string(i) + "/";
    const auto* a = find("infill_real" + id);
    const auto* b = find("infill_peer" + id);
    if (!a || !b) continue;
    t[0][0].push_back(a->first);
    t[0][1].push_back(a->second);
    t[1][0].push_back(b->first);
    t[1][1].push_back(b->second);
  }
  const char* kTimeLabel[2] = {"wall time per infill (us)", "CPU time per infill (us)"};
  for (int k = 0; k < 2 && !t[0][0].empty(); ++k)
    std::printf("| %s | %.0f | %.0f | %.0f | %.0f |\n", kTimeLabel[k], median(t[0][k]),
                *std::max_element(t[0][k].begin(), t[0][k].end()), median(t[1][k]),
                *std::max_element(t[1][k].begin(), t[1][k].end()));
  int over_jump = 0, over_speed = 0;
  for (const Metrics& r : real) {
    over_jump += r.vj_interior > r.vj_walk;
    over_speed += r.ankle_speed > r.walk_ankle_speed;
  }
  std::printf(
      "\nreal: interior velocity jump above the walk's own in %d of %zu cases, peak ankle "
      "speed above the walk's own in %d\n",
      over_jump, cases.size(), over_speed);
  return 0;
}
