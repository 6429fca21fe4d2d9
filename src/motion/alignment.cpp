#include "mogras/motion/alignment.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>
#include <tuple>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/core/timer.hpp"

// The rules in full (moved here from mogras/motion/alignment.hpp; docs/ has the
// user-facing description).
//
// Walk-to-scene alignment (HUMANISE's method with collision fields): for a
// (scene, receptacle, clip) find rigid motions x -> R_z(yaw) x + t of the whole clip such that
// the walk ends next to the receptacle, facing it, without entering the scene, with the feet
// on the floor. Full description: docs/alignment.md.
//
// Conventions:
// - Scenes are floor-refined (floor at z = 0), Z-up, metres. Clips are Z-up (clip.hpp). The
//   moved clip is motion::moved_rigidly(clip, rest_pelvis, R, t): its posed vertices are
//   exactly R v + t of the clip's own.
// - Pelvis = posed joint 0. End pelvis = the last frame's pelvis. Forward = the last frame's
//   forward_direction (clip.hpp) rotated by yaw.
// - Vertical offset t_z (per clip, independent of yaw and x-y): -min over frames and sole
//   vertices of z, so the lowest sole point of the clip touches z = 0.
// - Reach: d = distance in the plane from the end pelvis to the receptacle's footprint
//   (receptacle_footprint.hpp), min_reach <= d <= max_reach. Target point = the footprint
//   point nearest to the end pelvis, lifted onto the receptacle surface. Facing error = angle
//   between the forward direction and (target - end pelvis) in the plane, <= max_facing_error.
// - Path: every pelvis position of every frame, and points every `path_step` on the segments
//   between consecutive frames, lies in a free-space-map cell (free_space_map.hpp) with
//   clearance >= path_clearance ("inside the room and off furniture").
// - Floor: h(x, y) = the scene's floor surface (CollisionFields::floor_surface,
//   scene/floor_surface.hpp; 0 where unknown or without one). For every frame, per side s:
//   b_s = min over that foot's sole points of z (the plane), a_s = min of z - h(x, y);
//   p_f = min_s b_s, s_f = min_s a_s, the floor correction c_f = p_f - s_f + 1e-6 m
//   (floor_offsets; the micrometre keeps the lowest sole point above the surface in rounding).
//   The correction applied is c' = smooth_floor_offsets(c, round(floor_smoothing fps),
//   max_floor_step / 2) (>= c: nothing sinks). Valid when |s_f| <= max_sole_deviation (one
//   foot on the floor, none sunk into it) and every planted foot (b_s <= p_f + max_floor_step)
//   ends within max_floor_step of its plane height after the correction:
//   a_s + c'_f - b_s <= max_floor_step. A foot over a step of the
//   surface (floor-labelled clutter) either lifts the other, planted foot off the floor or
//   sinks: the candidate is rejected (Rejection::floor), not moved.
// - Vertical placement: kept alignments get c'_f (floor_offsets, smoothed) added to the moved
//   clip's transl.z per frame: the walk rests on the floor surface, not on the plane.
// - Penetration (of every frame where it ends: the rigid motion plus the frame's smoothed floor
//   correction c'_f in z): a vertex is inside when its occupancy voxel is occupied
//   (VoxelGrid::occupied); its depth is max(0, -sdf). In every frame: max depth <=
//   max_penetration and (inside vertices) / (all vertices) < max_inside_fraction.
// - Staged rejection, cheapest first: reach/facing, path, floor, collision subset, all
//   vertices. The subset stage only rejects what it proves (a subset vertex deeper than the
//   limit, or at least ceil(max_inside_fraction V) inside subset vertices in a frame), so
//   staging never changes which candidates are accepted. Part culling (part_culling) skips a
//   body part in a frame when the SDF proves it far from every occupied voxel (exact too).
// Search (per receptacle and clip):
// - Coarse candidates: end positions on the world grid (grid_spacing m, aligned to the
//   origin) with min_reach <= d <= max_reach, times heading offsets k heading_step within
//   +-max_facing_error of the exact facing heading. Shuffled by
//   Rng({seed, hash(scene id), receptacle index, hash(clip id)}), cut to max_candidates.
// - Evaluated in that order (OpenMP over chunks of chunk_size candidates; the chunk is scanned
//   in order afterwards) until pool_size valid ones are found: the first pool_size valid in
//   the fixed order, so the thread count never changes the result. Statistics count exactly
//   the candidates up to the last one needed.
// - Local refinement (when the pool is not full): around the refine_seeds coarse candidates
//   that failed only in the floor or collision stages, least violating first (ties: order),
//   the 26 neighbours at half the grid spacing and half the heading step.
// - Kept: up to max_alignments from the pool by farthest-point selection (first = the first
//   valid), distance sqrt(|end_a - end_b|^2 + (heading_scale dyaw)^2), stopping below
//   min_separation.

namespace mogras::motion {

namespace {

constexpr double kAngleEps = 1e-9;

// Read-only view of the occupancy grid for the fused transform + lookup kernels; the same
// float arithmetic as VoxelGrid::occupied(const Vec3f&).
struct GridRef {
  const std::uint8_t* data = nullptr;
  float ox = 0, oy = 0, oz = 0, inv = 0;
  int nx = 0, ny = 0, nz = 0;
  explicit GridRef(const geometry::VoxelGrid& g)
      : data(g.data().data()),
        ox(float(g.origin().x())),
        oy(float(g.origin().y())),
        oz(float(g.origin().z())),
        inv(float(1.0 / g.voxel_size())),
        nx(g.nx()),
        ny(g.ny()),
        nz(g.nz()) {}
  bool occupied(float x, float y, float z) const {
    const float ux = (x - ox) * inv, uy = (y - oy) * inv, uz = (z - oz) * inv;
    if (!(ux >= 0.f && ux < float(nx) && uy >= 0.f && uy < float(ny) && uz >= 0.f &&
          uz < float(nz)))
      return false;
    const std::size_t id =
        std::size_t(int(ux)) + std::size_t(nx) * (std::size_t(int(uy)) + std::size_t(ny) * int(uz));
    return data[id] != 0;
  }
};

// The candidate's rigid motion in float for the kernels (and in double).
struct Xf {
  double c = 1, s = 0, tx = 0, ty = 0, tz = 0;
  float cf = 1, sf = 0, txf = 0, tyf = 0, tzf = 0;
  Xf(const PreparedClip& clip, double yaw, const Vec2d& end_xy) {
    c = std::cos(yaw);
    s = std::sin(yaw);
    const Vec3d& pe = clip.pelvis.back();
    tx = end_xy.x() - (c * pe.x() - s * pe.y());
    ty = end_xy.y() - (s * pe.x() + c * pe.y());
    tz = clip.z_offset;
    cf = float(c);
    sf = float(s);
    txf = float(tx);
    tyf = float(ty);
    tzf = float(tz);
  }
};

// Which parts of frame f may have a vertex in an occupied voxel (cull[q] = 1: provably not).
// Bound: with D the distance to the nearest occupied voxel centre (1-Lipschitz), the trilinear
// SDF satisfies D(c) >= sdf(c) - 0.37 h inside the centre box, and a vertex in an occupied
// voxel has D <= 0.87 h; so sdf(c) > r + 2 h rules out every vertex within r of c.
void cull_parts(const geometry::DistanceField& sdf, const PreparedClip& clip, const Xf& xf, int f,
                bool enabled, std::vector<std::uint8_t>& cull) {
  const int P = clip.num_parts;
  cull.assign(std::size_t(P), 0);
  if (!enabled) return;
  const double h = sdf.voxel_size();
  const Vec3d lo = sdf.origin() + Vec3d::Constant(0.5 * h);
  const Vec3d hi = sdf.origin() +
                   h * (Vec3d(sdf.dims()[0], sdf.dims()[1], sdf.dims()[2]) - Vec3d::Constant(0.5));
  for (int q = 0; q < P; ++q) {
    const std::size_t id = std::size_t(f) * P + q;
    const Vec3d c(xf.c * clip.px[id] - xf.s * clip.py[id] + xf.tx,
                  xf.s * clip.px[id] + xf.c * clip.py[id] + xf.ty, clip.pz[id] + xf.tz);
    if ((c.array() < lo.array()).any() || (c.array() > hi.array()).any()) continue;
    cull[std::size_t(q)] = sdf.value(c) > double(clip.pr[id]) + 2.0 * h ? 1 : 0;
  }
}

// One frame of a point group: inside count, max depth, optionally min SDF over all points.
struct GroupFrame {
  int inside = 0;
  double max_depth = 0;
  double min_sdf = std::numeric_limits<double>::infinity();  ///< inside points (+ all if asked)
};

// Inside test of one frame's points; depth (SDF) only at inside points, all SDF when all_sdf.
// Stops early when a depth exceeds depth_limit or the count reaches count_limit (if stop).
GroupFrame check_group_frame(const GridRef& g, const geometry::DistanceField& sdf, const Xf& xf,
                             const float* x, const float* y, const float* z, int n, bool stop,
                             double depth_limit, int count_limit, bool all_sdf) {
  GroupFrame r;
  for (int k = 0; k < n; ++k) {
    const float px = xf.cf * x[k] - xf.sf * y[k] + xf.txf;
    const float py = xf.sf * x[k] + xf.cf * y[k] + xf.tyf;
    const float pz = z[k] + xf.tzf;
    const bool in = g.occupied(px, py, pz);
    if (in || all_sdf) {
      const double v = sdf.value(Vec3d(px, py, pz));
      r.min_sdf = std::min(r.min_sdf, v);
      if (in) {
        ++r.inside;
        r.max_depth = std::max(r.max_depth, std::max(0.0, -v));
        if (stop && (r.max_depth > depth_limit || r.inside >= count_limit)) return r;
      }
    }
  }
  return r;
}

int inside_limit(double fraction, int n) {
  return std::max(1, static_cast<int>(std::ceil(fraction * n - 1e-9)));
}

}  // namespace

std::string_view rejection_name(Rejection r) {
  switch (r) {
    case Rejection::reach:
      return "reach";
    case Rejection::facing:
      return "facing";
    case Rejection::path:
      return "path";
    case Rejection::floor:
      return "floor";
    case Rejection::subset_depth:
      return "subset_depth";
    case Rejection::subset_inside:
      return "subset_inside";
    case Rejection::depth:
      return "depth";
    case Rejection::inside:
      return "inside";
  }
  return "unknown";
}

void AlignmentStats::add(const AlignmentStats& o) {
  generated += o.generated;
  refined += o.refined;
  evaluated += o.evaluated;
  accepted += o.accepted;
  kept += o.kept;
  for (int k = 0; k < kNumRejections; ++k) rejected[k] += o.rejected[k];
  seconds += o.seconds;
}

std::string describe(const AlignmentStats& st) {
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.1f", 100.0 * st.acceptance_rate());
  std::string out = std::string("evaluated ") + std::to_string(st.evaluated) + ", accepted " +
                    std::to_string(st.accepted) + " (" + rate + " %), kept " +
                    std::to_string(st.kept) + "; rejected:";
  bool any = false;
  for (int k = 0; k < kNumRejections; ++k) {
    if (st.rejected[std::size_t(k)] == 0) continue;
    out += std::string(any ? ", " : " ") + std::string(rejection_name(Rejection(k))) + " " +
           std::to_string(st.rejected[std::size_t(k)]);
    any = true;
  }
  if (!any) out += " none";
  return out;
}

void validate(const AlignmentOptions& o) {
  const OptionCheck check("alignment");
  check.non_negative("min_reach", o.min_reach, "m");
  check.require(o.max_reach >= o.min_reach, "max_reach", o.max_reach, ">= min_reach");
  check.in_closed("max_facing_error", o.max_facing_error, 0.0, kPi, "rad");
  check.non_negative("max_penetration", o.max_penetration, "m");
  check.in_left_open("max_inside_fraction", o.max_inside_fraction, 0.0, 1.0);
  check.non_negative("max_sole_deviation", o.max_sole_deviation, "m");
  check.non_negative("max_floor_step", o.max_floor_step, "m");
  check.in_closed("floor_smoothing", o.floor_smoothing, 0.0, 1.0, "s");
  check.non_negative("path_clearance", o.path_clearance, "m");
  check.positive("path_step", o.path_step, "m");
  validate(o.free_space);
  check.positive("grid_spacing", o.grid_spacing, "m");
  check.positive("heading_step", o.heading_step, "rad");
  check.at_least("refine_seeds", o.refine_seeds, 0);
  check.at_least("max_candidates", o.max_candidates, 0);
  check.at_least("pool_size", o.pool_size, 1);
  check.require(o.max_alignments >= 1 && o.max_alignments <= o.pool_size, "max_alignments",
                o.max_alignments, "in [1, pool_size = " + std::to_string(o.pool_size) + "]");
  check.at_least("max_per_receptacle", o.max_per_receptacle, 0);
  check.non_negative("min_separation", o.min_separation, "m");
  check.non_negative("heading_scale", o.heading_scale, "m/rad");
  check.at_least("chunk_size", o.chunk_size, 0);
  check.at_least("threads", o.threads, 0);
}

// ---------------------------------------------------------------------------------------------
// Per clip.

PreparedClip prepare_clip(const body::BodyModel& model, const body::VertexGroups& groups,
                          const Clip& clip, int index, const AlignmentOptions& options) {
  Stopwatch watch;
  validate(clip);
  MOGRAS_CHECK(!groups.collision.empty(), "alignment: the collision vertex group is empty");
  body::VertexList soles = groups.soles[0];
  soles.insert(soles.end(), groups.soles[1].begin(), groups.soles[1].end());
  std::sort(soles.begin(), soles.end());
  soles.erase(std::unique(soles.begin(), soles.end()), soles.end());
  MOGRAS_CHECK(!soles.empty(), "alignment: the sole vertex groups are empty");
  MOGRAS_CHECK(options.path_step > 0, "alignment: path_step must be positive");

  PreparedClip pc;
  pc.index = index;
  pc.clip = clip;
  const body::ShapedBody shaped = body::shape_body(model, clip.betas);
  pc.rest_pelvis = shaped.joints[0];
  const int F = clip.num_frames(), V = model.num_vertices();
  const int S = static_cast<int>(groups.collision.size()), L = static_cast<int>(soles.size());
  for (std::uint32_t v : groups.collision)
    MOGRAS_CHECK(int(v) < V, "alignment: collision vertex out of range");
  for (std::uint32_t v : soles) MOGRAS_CHECK(int(v) < V, "alignment: sole vertex out of range");
  pc.num_frames = F;
  pc.num_vertices = V;
  pc.num_subset = S;
  pc.num_soles = L;
  for (std::uint32_t v : soles)
    pc.sole_side.push_back(std::find(groups.soles[1].begin(), groups.soles[1].end(), v) !=
                                   groups.soles[1].end()
                               ? std::uint8_t(1)
                               : std::uint8_t(0));

  // Parts: dominant joint per vertex, hands -> wrists, jaw and eyes -> head.
  const int J = model.num_joints();
  auto part_of_joint = [](int j) {
    if (j >= body::kLeftHandJoints.begin && j < body::kLeftHandJoints.end)
      return int(body::kLeftWrist);
    if (j >= body::kRightHandJoints.begin && j < body::kRightHandJoints.end)
      return int(body::kRightWrist);
    if (j == body::kJaw || j == body::kLeftEye || j == body::kRightEye) return int(body::kHead);
    return j;
  };
  std::vector<int> part(static_cast<std::size_t>(V), 0);
  int P = 0;
  for (int v = 0; v < V; ++v) {
    int best = 0;
    for (int j = 1; j < J; ++j)
      if (model.weights(v, j) > model.weights(v, best)) best = j;
    part[std::size_t(v)] = std::min(part_of_joint(best), int(body::kRightWrist));
    P = std::max(P, part[std::size_t(v)] + 1);
  }
  pc.num_parts = P;
  std::vector<std::uint32_t> order(static_cast<std::size_t>(V));  // vertices in part order
  pc.part_begin.assign(std::size_t(P) + 1, 0);
  for (int v = 0; v < V; ++v) ++pc.part_begin[std::size_t(part[std::size_t(v)]) + 1];
  for (int q = 0; q < P; ++q) pc.part_begin[std::size_t(q) + 1] += pc.part_begin[std::size_t(q)];
  {
    std::vector<int> next(pc.part_begin.begin(), pc.part_begin.end() - 1);
    for (int v = 0; v < V; ++v) order[std::size_t(next[std::size_t(part[std::size_t(v)])]++)] = v;
  }
  std::vector<std::uint32_t> subset(groups.collision.begin(), groups.collision.end());
  std::stable_sort(subset.begin(), subset.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return part[a] < part[b]; });
  pc.subset_part_begin.assign(std::size_t(P) + 1, 0);
  for (std::uint32_t v : subset) ++pc.subset_part_begin[std::size_t(part[v]) + 1];
  for (int q = 0; q < P; ++q)
    pc.subset_part_begin[std::size_t(q) + 1] += pc.subset_part_begin[std::size_t(q)];
  pc.vertex_order = order;
  pc.subset_order = subset;
  const std::size_t FP = std::size_t(F) * P;
  pc.px.resize(FP), pc.py.resize(FP), pc.pz.resize(FP), pc.pr.resize(FP);
  const std::size_t FV = std::size_t(F) * V, FS = std::size_t(F) * S, FL = std::size_t(F) * L;
  pc.vx.resize(FV), pc.vy.resize(FV), pc.vz.resize(FV);
  pc.sx.resize(FS), pc.sy.resize(FS), pc.sz.resize(FS);
  pc.fx.resize(FL), pc.fy.resize(FL), pc.fz.resize(FL);
  pc.pelvis.resize(F);

  const int nt = options.threads > 0 ? options.threads : omp_get_max_threads();
#pragma omp parallel num_threads(nt)
  {
    body::Kinematics kin;
    body::RowMatX3d verts;
#pragma omp for schedule(static)
    for (int f = 0; f < F; ++f) {
      const body::FullPose pose = frame_full_pose(clip.frames[std::size_t(f)]);
      body::forward_kinematics(model, shaped, pose, kin);
      body::pose_vertices(model, shaped, kin, verts);
      pc.pelvis[f] = kin.positions[0];
      const std::size_t o = std::size_t(f) * V;
      for (int k = 0; k < V; ++k) {
        const auto v = order[std::size_t(k)];
        pc.vx[o + k] = float(verts(v, 0));
        pc.vy[o + k] = float(verts(v, 1));
        pc.vz[o + k] = float(verts(v, 2));
      }
      for (int q = 0; q < P; ++q) {
        const int b = pc.part_begin[std::size_t(q)], e = pc.part_begin[std::size_t(q) + 1];
        Vec3d c = Vec3d::Zero();
        for (int k = b; k < e; ++k) c += Vec3d(pc.vx[o + k], pc.vy[o + k], pc.vz[o + k]);
        if (e > b) c /= double(e - b);
        const Vec3f cf = c.cast<float>();
        float r = 0;
        for (int k = b; k < e; ++k)
          r = std::max(r, (Vec3f(pc.vx[o + k], pc.vy[o + k], pc.vz[o + k]) - cf).norm());
        const std::size_t id = std::size_t(f) * P + q;
        pc.px[id] = cf.x(), pc.py[id] = cf.y(), pc.pz[id] = cf.z();
        pc.pr[id] = r * 1.0001f + 1e-5f;  // float rounding of the transformed points
      }
      for (int k = 0; k < S; ++k) {
        const auto v = subset[std::size_t(k)];
        pc.sx[std::size_t(f) * S + k] = float(verts(v, 0));
        pc.sy[std::size_t(f) * S + k] = float(verts(v, 1));
        pc.sz[std::size_t(f) * S + k] = float(verts(v, 2));
      }
      for (int k = 0; k < L; ++k) {
        const auto v = soles[k];
        pc.fx[std::size_t(f) * L + k] = float(verts(v, 0));
        pc.fy[std::size_t(f) * L + k] = float(verts(v, 1));
        pc.fz[std::size_t(f) * L + k] = float(verts(v, 2));
      }
    }
  }
  double zmin = std::numeric_limits<double>::infinity();
  for (float z : pc.fz) zmin = std::min(zmin, double(z));
  pc.z_offset = -zmin;

  for (int f = 0; f < F; ++f) {
    const Vec2d a = pc.pelvis[f].head<2>();
    pc.path.push_back(a);
    if (f + 1 < F) {
      const Vec2d b = pc.pelvis[f + 1].head<2>();
      const int n = static_cast<int>(std::ceil((b - a).norm() / options.path_step));
      for (int k = 1; k < n; ++k) pc.path.push_back(a + (b - a) * (double(k) / n));
    }
  }
  pc.end_forward = forward_direction(clip.frames.back());
  pc.end_heading = std::atan2(pc.end_forward.y(), pc.end_forward.x());
  pc.prepare_seconds = watch.seconds();
  return pc;
}

// ---------------------------------------------------------------------------------------------
// Per scene.

std::vector<EndPosition> grid_end_positions(const ReceptacleFootprint& fp, double spacing,
                                            double min_reach, double max_reach) {
  std::vector<EndPosition> out;
  if (fp.triangles.empty()) return out;
  const double s = spacing;
  const double lox = fp.bounds.lo.x() - max_reach, hix = fp.bounds.hi.x() + max_reach;
  const double loy = fp.bounds.lo.y() - max_reach, hiy = fp.bounds.hi.y() + max_reach;
  const auto i0 = std::llround(std::ceil(lox / s)), i1 = std::llround(std::floor(hix / s));
  const auto j0 = std::llround(std::ceil(loy / s)), j1 = std::llround(std::floor(hiy / s));
  for (auto j = j0; j <= j1; ++j)
    for (auto i = i0; i <= i1; ++i) {
      EndPosition e;
      e.end = Vec2d(double(i) * s, double(j) * s);
      e.reach = fp.nearest(e.end, e.target);
      if (e.reach >= min_reach - 1e-9 && e.reach <= max_reach + 1e-9) out.push_back(e);
    }
  return out;
}

AlignmentScene prepare_scene(const scene::Scene& scene, const scene::CollisionFields& fields,
                             std::span<const scene::Receptacle> receptacles,
                             const AlignmentOptions& options) {
  validate(options);
  if (fields.sdf.empty())
    throw Error("alignment of scene " + scene.id +
                ": the collision fields have no signed distance field (penetration depths need "
                "it; build them with signed_distance = true)");
  AlignmentScene s;
  s.id = scene.id;
  s.key = hash_string(scene.id);
  s.fields = &fields;
  s.free_space = build_free_space_map(scene, fields, options.free_space);
  for (const auto& r : receptacles) s.footprints.push_back(make_footprint(scene, r));
  s.end_grid_spacing = options.grid_spacing;
  s.end_min_reach = options.min_reach;
  s.end_max_reach = options.max_reach;
  for (const auto& fp : s.footprints)
    s.end_positions.push_back(
        grid_end_positions(fp, options.grid_spacing, options.min_reach, options.max_reach));
  return s;
}

// ---------------------------------------------------------------------------------------------
// One candidate.

Mat4d candidate_transform(const PreparedClip& clip, double yaw, const Vec2d& end_xy) {
  const Xf xf(clip, yaw, end_xy);
  Mat4d T = Mat4d::Identity();
  T(0, 0) = xf.c;
  T(0, 1) = -xf.s;
  T(1, 0) = xf.s;
  T(1, 1) = xf.c;
  T(0, 3) = xf.tx;
  T(1, 3) = xf.ty;
  T(2, 3) = xf.tz;
  return T;
}

namespace {

// Sole heights of frame f of a clip under the rigid motion (c, s, tx, ty, tz) on the floor
// surface (the floor rule at the top of this file).
struct SoleHeights {
  double b[2] = {0, 0}, a[2] = {0, 0};            // per side: min z, min z - h
  double p = 0, s = 0;                            // min over the sides
  double offset() const { return p - s + 1e-6; }  // 1e-6 m above, as the grasp's snap
  // Largest a_s + c - b_s over the planted sides (b_s <= p + band) with the correction c; 0
  // when none is above.
  double step_gap(double c, double band) const {
    double g = 0;
    for (int k = 0; k < 2; ++k)
      if (std::isfinite(b[k]) && b[k] <= p + band) g = std::max(g, a[k] + c - b[k]);
    return g;
  }
};

SoleHeights sole_heights(const PreparedClip& clip, const geometry::HeightMap& floor, double c,
                         double s, double tx, double ty, double tz, int f) {
  SoleHeights r;
  const double inf = std::numeric_limits<double>::infinity();
  r.b[0] = r.b[1] = r.a[0] = r.a[1] = inf;
  const int L = clip.num_soles;
  const std::size_t o = std::size_t(f) * L;
  for (int k = 0; k < L; ++k) {
    const double x = c * clip.fx[o + k] - s * clip.fy[o + k] + tx;
    const double y = s * clip.fx[o + k] + c * clip.fy[o + k] + ty;
    const double z = double(clip.fz[o + k]) + tz;
    const int side = clip.sole_side[std::size_t(k)];
    r.b[side] = std::min(r.b[side], z);
    r.a[side] = std::min(r.a[side], z - floor.height(x, y));
  }
  r.p = std::min(r.b[0], r.b[1]);
  r.s = std::min(r.a[0], r.a[1]);
  return r;
}

}  // namespace

std::vector<double> smooth_floor_offsets(std::span<const double> raw, int w, double slack) {
  const int n = int(raw.size());
  std::vector<double> out(raw.begin(), raw.end());
  if (w <= 0 || n == 0) return out;
  // Moving mean by a running sum over the clamped window.
  std::vector<double> prefix(std::size_t(n) + 1, 0.0);
  for (int f = 0; f < n; ++f) prefix[std::size_t(f) + 1] = prefix[std::size_t(f)] + raw[f];
  for (int f = 0; f < n; ++f) {
    const int lo = std::max(0, f - w), hi = std::min(n - 1, f + w);
    const double mean = (prefix[std::size_t(hi) + 1] - prefix[std::size_t(lo)]) / (hi - lo + 1);
    out[std::size_t(f)] = std::min(std::max(mean, raw[f]), raw[f] + slack);
  }
  return out;
}

std::vector<double> floor_offsets(const AlignmentScene& scene, const PreparedClip& clip,
                                  const Mat4d& T, const AlignmentOptions& opt) {
  MOGRAS_CHECK(scene.fields != nullptr, "alignment: scene not prepared");
  const geometry::HeightMap& floor = scene.fields->placement_floor();
  std::vector<double> raw(std::size_t(clip.num_frames), 0.0);
  for (int f = 0; f < clip.num_frames; ++f)
    raw[std::size_t(f)] =
        sole_heights(clip, floor, T(0, 0), T(1, 0), T(0, 3), T(1, 3), T(2, 3), f).offset();
  const int w = int(std::lround(opt.floor_smoothing * clip.clip.fps));
  return smooth_floor_offsets(raw, w, 0.5 * opt.max_floor_step);
}

namespace {

// The check with the footprint distance and target of end_xy already known.
CandidateCheck check_impl(const AlignmentScene& scene, const PreparedClip& clip, double yaw,
                          const Vec2d& end_xy, double reach, const Vec3d& target,
                          const AlignmentOptions& opt, bool full) {
  CandidateCheck r;
  AlignmentDiagnostics& dg = r.diagnostics;
  bool failed = false;
  auto fail = [&](Rejection why, double violation) {
    if (!failed) {
      failed = true;
      r.reason = why;
      r.violation = violation;
    }
  };
  const Xf xf(clip, yaw, end_xy);

  // Stage 0: reach and facing.
  r.reach = reach;
  r.target = target;
  if (r.reach < opt.min_reach - 1e-9 || r.reach > opt.max_reach + 1e-9) {
    fail(Rejection::reach, 0);
    if (!full) return r;
  }
  {
    const Vec2d fwd(xf.c * clip.end_forward.x() - xf.s * clip.end_forward.y(),
                    xf.s * clip.end_forward.x() + xf.c * clip.end_forward.y());
    const Vec2d dir = r.target.head<2>() - end_xy;
    r.facing_error =
        dir.norm() > 1e-12
            ? std::abs(wrap_angle(std::atan2(dir.y(), dir.x()) - std::atan2(fwd.y(), fwd.x())))
            : 0.0;
    if (r.facing_error > opt.max_facing_error + kAngleEps) {
      fail(Rejection::facing, 0);
      if (!full) return r;
    }
  }

  // Stage 1: pelvis path in free space.
  const FreeSpaceMap& map = scene.free_space;
  dg.min_path_clearance = std::numeric_limits<double>::infinity();
  for (std::size_t k = clip.path.size(); k-- > 0;) {
    const Vec2d& q = clip.path[k];
    const double x = xf.c * q.x() - xf.s * q.y() + xf.tx, y = xf.s * q.x() + xf.c * q.y() + xf.ty;
    const double c = map.clearance(x, y);
    dg.min_path_clearance = std::min(dg.min_path_clearance, c);
    if (c < 0 || c < opt.path_clearance) {
      fail(Rejection::path, opt.path_clearance - c);
      if (!full) return r;
    }
  }

  // Stage 2: soles on the floor surface, with the smoothed floor correction of every frame.
  const int F = clip.num_frames;
  const geometry::HeightMap& floor = scene.fields->placement_floor();
  std::vector<SoleHeights> sh(static_cast<std::size_t>(F));
  std::vector<double> raw(static_cast<std::size_t>(F));
  for (int f = 0; f < F; ++f) {
    sh[std::size_t(f)] = sole_heights(clip, floor, xf.c, xf.s, xf.tx, xf.ty, xf.tz, f);
    raw[std::size_t(f)] = sh[std::size_t(f)].offset();
  }
  const std::vector<double> offset = smooth_floor_offsets(
      raw, int(std::lround(opt.floor_smoothing * clip.clip.fps)), 0.5 * opt.max_floor_step);
  for (int f = F - 1; f >= 0; --f) {
    const SoleHeights& h = sh[std::size_t(f)];
    dg.max_sole_deviation = std::max(dg.max_sole_deviation, std::abs(h.s));
    if (std::abs(h.s) > opt.max_sole_deviation) {
      fail(Rejection::floor, std::abs(h.s) / std::max(opt.max_sole_deviation, 1e-12));
      if (!full) return r;
    }
    const double step = h.step_gap(offset[std::size_t(f)], opt.max_floor_step);
    dg.max_floor_step = std::max(dg.max_floor_step, step);
    if (step > opt.max_floor_step) {
      fail(Rejection::floor, step / std::max(opt.max_floor_step, 1e-12));
      if (!full) return r;
    }
  }

  // Stages 3 and 4: collision subset, then every vertex; frames from the last.
  const GridRef grid(scene.fields->occupancy);
  const geometry::DistanceField& sdf = scene.fields->sdf;
  const int V = clip.num_vertices, S = clip.num_subset;
  const int limit = inside_limit(opt.max_inside_fraction, V);
  const int P = clip.num_parts;
  std::vector<std::uint8_t> cull;
  // The motion of frame f: the rigid one with the frame's floor correction added to t_z (the
  // frames are checked where they end up).
  auto at_frame = [&](int f) {
    Xf x = xf;
    x.tz += offset[std::size_t(f)];
    x.tzf = float(x.tz);
    return x;
  };
  // One frame of a group (subset or all), part by part, culled parts skipped.
  auto frame_check = [&](int f, const std::vector<int>& begin, int n, const std::vector<float>& X,
                         const std::vector<float>& Y, const std::vector<float>& Z, bool use_cull,
                         bool all_sdf) {
    const std::size_t o = std::size_t(f) * n;
    const Xf xff = at_frame(f);
    GroupFrame g;
    for (int q = 0; q < P; ++q) {
      if (use_cull && cull[std::size_t(q)]) continue;
      const int b = begin[std::size_t(q)], e = begin[std::size_t(q) + 1];
      const GroupFrame gq =
          check_group_frame(grid, sdf, xff, &X[o + b], &Y[o + b], &Z[o + b], e - b, !full,
                            opt.max_penetration, limit - g.inside, all_sdf);
      g.inside += gq.inside;
      g.max_depth = std::max(g.max_depth, gq.max_depth);
      g.min_sdf = std::min(g.min_sdf, gq.min_sdf);
      if (!full && (g.max_depth > opt.max_penetration || g.inside >= limit)) break;
    }
    return g;
  };
  dg.min_clearance = std::numeric_limits<double>::infinity();
  for (int f = F - 1; f >= 0; --f) {
    cull_parts(sdf, clip, at_frame(f), f, opt.part_culling && !full, cull);
    const GroupFrame g =
        frame_check(f, clip.subset_part_begin, S, clip.sx, clip.sy, clip.sz, !full, full);
    dg.min_clearance = std::min(dg.min_clearance, g.min_sdf);
    if (g.max_depth > opt.max_penetration) {
      fail(Rejection::subset_depth, g.max_depth / std::max(opt.max_penetration, 1e-12));
      if (!full) return r;
    }
    if (g.inside >= limit) {
      fail(Rejection::subset_inside, double(g.inside) / limit);
      if (!full) return r;
    }
  }
  for (int f = F - 1; f >= 0; --f) {
    cull_parts(sdf, clip, at_frame(f), f, opt.part_culling, cull);
    const GroupFrame g = frame_check(f, clip.part_begin, V, clip.vx, clip.vy, clip.vz, true, false);
    dg.min_clearance = std::min(dg.min_clearance, g.min_sdf);
    dg.max_penetration = std::max(dg.max_penetration, g.max_depth);
    const double frac = double(g.inside) / V;
    if (dg.worst_inside_frame < 0 || frac > dg.inside_fraction) {
      dg.inside_fraction = frac;
      dg.worst_inside_frame = f;
    }
    if (g.max_depth > opt.max_penetration) {
      fail(Rejection::depth, g.max_depth / std::max(opt.max_penetration, 1e-12));
      if (!full) return r;
    }
    if (g.inside >= limit) {
      fail(Rejection::inside, double(g.inside) / limit);
      if (!full) return r;
    }
  }
  r.valid = !failed;
  return r;
}

}  // namespace

CandidateCheck check_candidate(const AlignmentScene& scene, int receptacle,
                               const PreparedClip& clip, double yaw, const Vec2d& end_xy,
                               const AlignmentOptions& opt, bool full) {
  MOGRAS_CHECK(receptacle >= 0 && receptacle < int(scene.footprints.size()),
               "alignment: receptacle index out of range");
  MOGRAS_CHECK(scene.fields != nullptr, "alignment: scene not prepared");
  Vec3d target;
  const double reach = scene.footprints[std::size_t(receptacle)].nearest(end_xy, target);
  return check_impl(scene, clip, yaw, end_xy, reach, target, opt, full);
}

// ---------------------------------------------------------------------------------------------
// Search.

namespace {

struct Candidate {
  Vec2d end = Vec2d::Zero();
  Vec3d target = Vec3d::Zero();
  double reach = 0;
  double offset = 0;  ///< heading offset from the exact facing heading
  double yaw = 0;
  bool refined = false;
};

struct Pooled {
  Candidate cand;
  std::int64_t order = 0;
};

struct Seed {
  double violation = 0;
  std::int64_t order = 0;
  Candidate cand;
};

bool is_collision_stage(Rejection r) {
  return r == Rejection::floor || r == Rejection::subset_depth || r == Rejection::subset_inside ||
         r == Rejection::depth || r == Rejection::inside;
}

double selection_distance(const Vec2d& ea, double ya, const Vec2d& eb, double yb, double scale) {
  const double dy = wrap_angle(ya - yb) * scale;
  return std::sqrt((ea - eb).squaredNorm() + dy * dy);
}

// Farthest-point selection over points (end, yaw), first = index 0; ties: lowest index.
std::vector<std::size_t> farthest_points(const std::vector<Vec2d>& ends,
                                         const std::vector<double>& yaws, int max_count,
                                         double min_separation, double scale) {
  std::vector<std::size_t> chosen;
  const std::size_t n = ends.size();
  if (n == 0 || max_count <= 0) return chosen;
  std::vector<double> dmin(n, std::numeric_limits<double>::infinity());
  std::size_t next = 0;
  while (true) {
    chosen.push_back(next);
    if (int(chosen.size()) >= max_count) break;
    double best = -1;
    std::size_t arg = n;
    for (std::size_t k = 0; k < n; ++k) {
      dmin[k] =
          std::min(dmin[k], selection_distance(ends[k], yaws[k], ends[next], yaws[next], scale));
      if (dmin[k] > best) {
        best = dmin[k];
        arg = k;
      }
    }
    if (arg == n || best < min_separation || best <= 0) break;
    next = arg;
  }
  return chosen;
}

}  // namespace

PairAlignment align_clip(const AlignmentScene& scene, int receptacle, const PreparedClip& clip,
                         const AlignmentOptions& opt) {
  Stopwatch watch;
  validate(opt);
  MOGRAS_CHECK(receptacle >= 0 && receptacle < int(scene.footprints.size()),
               "alignment: receptacle index out of range");
  const ReceptacleFootprint& fp = scene.footprints[std::size_t(receptacle)];
  PairAlignment out;
  out.receptacle = receptacle;
  out.clip = clip.index;
  AlignmentStats& st = out.stats;

  const double s = opt.grid_spacing, a = opt.heading_step;
  const int K = static_cast<int>(std::floor(opt.max_facing_error / a + 1e-9));
  auto make_at = [&](const EndPosition& e, double offset, bool refined, Candidate& c) {
    const Vec2d dir = e.target.head<2>() - e.end;
    const double phi = dir.norm() > 1e-12 ? std::atan2(dir.y(), dir.x()) : 0.0;
    c.end = e.end;
    c.target = e.target;
    c.reach = e.reach;
    c.offset = offset;
    c.yaw = wrap_angle(phi + offset - clip.end_heading);
    c.refined = refined;
  };
  auto make = [&](const Vec2d& p, double offset, bool refined, Candidate& c) {
    EndPosition e;
    e.end = p;
    e.reach = fp.nearest(p, e.target);
    if (e.reach < opt.min_reach - 1e-9 || e.reach > opt.max_reach + 1e-9) return false;
    make_at(e, offset, refined, c);
    return true;
  };
  auto key_of = [&](const Vec2d& p, double offset) {
    return std::make_tuple(std::llround(p.x() / (0.5 * s)), std::llround(p.y() / (0.5 * s)),
                           std::llround(offset / (0.5 * a)));
  };

  // Coarse candidates on the world grid.
  std::vector<Candidate> coarse;
  {
    const bool cached = receptacle < int(scene.end_positions.size()) &&
                        scene.end_grid_spacing == s && scene.end_min_reach == opt.min_reach &&
                        scene.end_max_reach == opt.max_reach;
    const std::vector<EndPosition> ends =
        cached ? std::vector<EndPosition>()
               : grid_end_positions(fp, s, opt.min_reach, opt.max_reach);
    for (const EndPosition& e : cached ? scene.end_positions[std::size_t(receptacle)] : ends)
      for (int k = -K; k <= K; ++k) {
        Candidate c;
        make_at(e, k * a, false, c);
        coarse.push_back(c);
      }
    Rng rng(
        {opt.seed, scene.key, static_cast<std::uint64_t>(receptacle), hash_string(clip.clip.id)});
    for (std::size_t n = coarse.size(); n > 1; --n)
      std::swap(coarse[n - 1], coarse[std::size_t(rng.uniform_int(0, std::int64_t(n) - 1))]);
    if (opt.max_candidates > 0 && coarse.size() > std::size_t(opt.max_candidates))
      coarse.resize(std::size_t(opt.max_candidates));
  }
  st.generated = std::int64_t(coarse.size());

  std::vector<Pooled> pool;
  std::vector<Seed> seeds;
  std::int64_t order = 0;
  const int nt = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  const int chunk = opt.chunk_size > 0 ? opt.chunk_size : (nt > 1 ? 8 * nt : 1);
  // Evaluates `list` in order until the pool is full; parallel inside chunks.
  auto evaluate = [&](const std::vector<Candidate>& list, bool collect_seeds) {
    std::vector<CandidateCheck> res;
    for (std::size_t b = 0; b < list.size() && int(pool.size()) < opt.pool_size;
         b += std::size_t(chunk)) {
      const std::size_t e = std::min(list.size(), b + std::size_t(chunk));
      res.assign(e - b, CandidateCheck{});
      const std::ptrdiff_t n = std::ptrdiff_t(e - b);
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt) if (n > 1 && nt > 1)
      for (std::ptrdiff_t k = 0; k < n; ++k) {
        const Candidate& c = list[b + std::size_t(k)];
        res[std::size_t(k)] = check_impl(scene, clip, c.yaw, c.end, c.reach, c.target, opt, false);
      }
      for (std::size_t k = b; k < e && int(pool.size()) < opt.pool_size; ++k) {
        const CandidateCheck& r = res[k - b];
        ++st.evaluated;
        if (r.valid) {
          pool.push_back({list[k], order});
        } else {
          ++st.rejected[std::size_t(r.reason)];
          if (collect_seeds && is_collision_stage(r.reason))
            seeds.push_back({r.violation, order, list[k]});
        }
        ++order;
      }
    }
  };
  evaluate(coarse, true);

  if (opt.refine && int(pool.size()) < opt.pool_size && !seeds.empty() && opt.refine_seeds > 0) {
    std::sort(seeds.begin(), seeds.end(), [](const Seed& x, const Seed& y) {
      return x.violation != y.violation ? x.violation < y.violation : x.order < y.order;
    });
    if (seeds.size() > std::size_t(opt.refine_seeds)) seeds.resize(std::size_t(opt.refine_seeds));
    std::set<std::tuple<long long, long long, long long>> seen;
    for (const Candidate& c : coarse) seen.insert(key_of(c.end, c.offset));
    std::vector<Candidate> fine;
    for (const Seed& sd : seeds)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          for (int dk = -1; dk <= 1; ++dk) {
            if (dx == 0 && dy == 0 && dk == 0) continue;
            const Vec2d p = sd.cand.end + 0.5 * s * Vec2d(dx, dy);
            const double off = sd.cand.offset + 0.5 * a * dk;
            if (std::abs(off) > opt.max_facing_error + kAngleEps) continue;
            if (!seen.insert(key_of(p, off)).second) continue;
            Candidate c;
            if (make(p, off, true, c)) fine.push_back(c);
          }
    st.generated += std::int64_t(fine.size());
    st.refined = std::int64_t(fine.size());
    evaluate(fine, false);
  }
  st.accepted = std::int64_t(pool.size());

  // Spread.
  std::vector<Vec2d> ends;
  std::vector<double> yaws;
  for (const Pooled& p : pool) {
    ends.push_back(p.cand.end);
    yaws.push_back(p.cand.yaw);
  }
  const auto chosen =
      farthest_points(ends, yaws, opt.max_alignments, opt.min_separation, opt.heading_scale);
  for (std::size_t idx : chosen) {
    const Pooled& p = pool[idx];
    const CandidateCheck r =
        check_candidate(scene, receptacle, clip, p.cand.yaw, p.cand.end, opt, true);
    MOGRAS_CHECK(r.valid, "alignment: staged and complete checks disagree (internal error)");
    Alignment al;
    al.clip = clip.index;
    al.clip_id = clip.clip.id;
    al.receptacle = receptacle;
    al.yaw = p.cand.yaw;
    al.transform = candidate_transform(clip, p.cand.yaw, p.cand.end);
    al.translation = al.transform.block<3, 1>(0, 3);
    al.end_pelvis = al.transform.block<3, 3>(0, 0) * clip.pelvis.back() + al.translation;
    al.target = r.target;
    al.reach = r.reach;
    al.facing_error = r.facing_error;
    al.heading_offset = p.cand.offset;
    al.refined = p.cand.refined;
    al.candidate = p.order;
    al.diagnostics = r.diagnostics;
    al.floor_offset = floor_offsets(scene, clip, al.transform, opt);
    if (opt.keep_moved_clip) {
      const Mat3d R = al.transform.block<3, 3>(0, 0);
      al.moved = moved_rigidly(clip.clip, clip.rest_pelvis, R, al.translation);
      for (std::size_t f = 0; f < al.moved.frames.size(); ++f)
        al.moved.frames[f].transl.z() += al.floor_offset[f];
    }
    al.end_pelvis.z() += al.floor_offset.back();
    out.alignments.push_back(std::move(al));
  }
  st.kept = std::int64_t(out.alignments.size());
  st.seconds = watch.seconds();
  return out;
}

SceneAlignment align_scene(const AlignmentScene& scene, std::span<const PreparedClip> clips,
                           const AlignmentOptions& opt) {
  Stopwatch watch;
  validate(opt);
  SceneAlignment out;
  for (int r = 0; r < int(scene.footprints.size()); ++r) {
    std::vector<Alignment> rec;
    for (const PreparedClip& c : clips) {
      PairAlignment pa = align_clip(scene, r, c, opt);
      out.stats.add(pa.stats);
      for (Alignment& al : pa.alignments) rec.push_back(std::move(al));
      pa.alignments.clear();
      out.pairs.push_back(std::move(pa));
    }
    if (opt.max_per_receptacle > 0 && int(rec.size()) > opt.max_per_receptacle) {
      std::vector<Vec2d> ends;
      std::vector<double> yaws;
      for (const Alignment& al : rec) {
        ends.push_back(al.end_pelvis.head<2>());
        yaws.push_back(al.yaw);
      }
      auto chosen = farthest_points(ends, yaws, opt.max_per_receptacle, 0.0, opt.heading_scale);
      std::sort(chosen.begin(), chosen.end());
      std::vector<Alignment> kept;
      for (std::size_t k : chosen) kept.push_back(std::move(rec[k]));
      rec = std::move(kept);
    }
    for (Alignment& al : rec) out.alignments.push_back(std::move(al));
  }
  out.stats.kept = std::int64_t(out.alignments.size());
  out.seconds = watch.seconds();
  return out;
}

}  // namespace mogras::motion
