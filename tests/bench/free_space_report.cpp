// Issue 13 diagnosis harness (not a ctest): where the alignment's free-space map
// (motion/free_space_map.hpp) loses walkable floor or admits furniture on procedural rooms,
// clean or scan-like, measured against the room's own layout (scene::RoomSpec: the room
// rectangle and every furniture primitive, known exactly).
//
//   free_space_report CONFIG.toml [--set key=value ...] [--no-align]
//
// (FSR_DEBUG=1 in the environment also lists every unsafe cell with the primitive it lies in
// and every (receptacle, clip) pair left without an alignment.)
//
// Scenes are built as the run builds them (dataset::load_scene's procedural branch: build_scene,
// center_on_floor, then floor refinement, collision fields, receptacles and the usable
// receptacles with the configuration's options); clips are the configuration's clip library
// posed with the built-in body. Per room it prints
// - the map: floor, filled, blocked and free cells (m^2), and against the layout:
//   *walkable* = a cell centre inside the room and outside every primitive's footprint (a
//   primitive blocks when its z span meets [min_height, max_height]) by more than 3 cm; *lost*
//   = walkable but not free in the map, by cause (beyond the cut of a partial scan; no floor,
//   with the distance to the nearest floor cell; blocked); *unsafe* = free in the map but more
//   than 3 cm inside a blocking primitive or outside the room;
// - the coarse candidates of every (usable receptacle, drawn clip) pair: how many have a pelvis
//   path with clearance >= alignment.path_clearance in the map, in the layout (the same
//   clearance rule on the layout's walkable cells), both, and for those the layout accepts but
//   the map rejects, the cause at the first failing sample (in check order: last frame first);
// - align_clip's outcome per pair (unless --no-align): evaluated, accepted, kept, rejections.
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "mogras/config/load.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/dataset/clip_draw.hpp"
#include "mogras/dataset/receptacle_filter.hpp"
#include "mogras/dataset/stage_options.hpp"
#include "mogras/geometry/distance_transform.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/clip_library.hpp"
#include "mogras/scene/centering.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/floor_refine.hpp"
#include "mogras/scene/procedural.hpp"
#include "mogras/scene/receptacles.hpp"

#include "builtin_body.hpp"

using namespace mogras;

namespace {

constexpr double kMargin = 0.03;  // m: layout tolerance (floor refinement moves x-y by mm-cm)

// Signed distance-like test: is room point p inside primitive q's footprint grown by g?
bool in_footprint(const scene::Primitive& q, const Vec2d& p, double g) {
  const Vec2d d = p - q.base.head<2>();
  if (q.kind == scene::Primitive::Kind::cylinder) return d.norm() <= q.size.x() + g;
  const double c = std::cos(q.yaw), s = std::sin(q.yaw);
  const Vec2d l(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  return std::abs(l.x()) <= 0.5 * q.size.x() + g && std::abs(l.y()) <= 0.5 * q.size.y() + g;
}

struct Layout {
  const scene::RoomSpec* spec = nullptr;
  Vec2d shift = Vec2d::Zero();  // world = room + shift
  double zlo = 0.1, zhi = 1.8;
  bool blocks(const scene::Primitive& q) const {
    return q.base.z() < zhi && q.base.z() + q.size.z() > zlo;
  }
  // -1: clearly blocked (inside by > margin), 1: clearly walkable, 0: within the margin.
  int walkable(const Vec2d& world) const {
    const Vec2d p = world - shift;
    const double sx = spec->size.x(), sy = spec->size.y();
    const double out = std::max({-p.x(), -p.y(), p.x() - sx, p.y() - sy});
    if (out > kMargin) return -1;
    bool near = out > -kMargin;
    for (const auto& q : spec->primitives) {
      if (!blocks(q)) continue;
      if (in_footprint(q, p, -kMargin)) return -1;
      if (in_footprint(q, p, kMargin)) near = true;
    }
    return near ? 0 : 1;
  }
  bool beyond_cut(const Vec2d& world) const {
    const auto& d = spec->scan;
    if (!d.enabled || d.cut_axis < 0) return false;
    const double v = (world - shift)[d.cut_axis];
    return d.cut_high ? v > d.cut : v < d.cut;
  }
};

struct Totals {
  double seconds = 0;  // build_free_space_map
  double floor = 0, filled = 0, blocked = 0, free = 0, walkable = 0, lost_cut = 0, lost_blocked = 0,
         unsafe = 0;
  std::array<double, 5> lost_nofloor{};  // by distance to floor: <=0.1, <=0.2, <=0.3, <=0.5, more
  long cand = 0, map_ok = 0, truth_ok = 0, both = 0, map_only = 0;
  std::array<long, 5> lost_cause{};  // outside map, beyond cut, no floor, blocked, clearance
  long pairs = 0, pairs_with = 0, evaluated = 0, accepted = 0, kept = 0;
  std::array<long, motion::kNumRejections> rejected{};
  int rooms = 0, usable = 0;
};

const char* kDist[5] = {"<=0.1", "<=0.2", "<=0.3", "<=0.5", ">0.5"};
const char* kCause[5] = {"outside_map", "beyond_cut", "no_floor", "blocked", "clearance"};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CONFIG.toml [--set key=value ...] [--no-align]\n", argv[0]);
    return 2;
  }
  std::vector<std::string> overrides;
  bool align = true;
  for (int a = 2; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--set") && a + 1 < argc)
      overrides.emplace_back(argv[++a]);
    else if (!std::strcmp(argv[a], "--no-align"))
      align = false;
    else {
      std::fprintf(stderr, "unknown argument %s\n", argv[a]);
      return 2;
    }
  }
  const config::RunConfig cfg = config::load_config_file(argv[1], overrides);
  const auto& body = test_support::builtin_body();
  const dataset::ApproachOptions aopt = dataset::approach_options(cfg);
  const motion::AlignmentOptions& opt = aopt.alignment;
  const motion::ClipLibrary lib =
      motion::build_clip_library(body.model, dataset::clip_library_options(cfg));
  std::vector<motion::PreparedClip> clips;
  for (std::size_t c = 0; c < lib.clips.size(); ++c)
    clips.push_back(motion::prepare_clip(body.model, body.groups, lib.clips[c], int(c), opt));
  const int nclips = int(clips.size());
  const scene::ProceduralOptions popt = dataset::procedural_options(cfg);
  std::printf("config %s, scan_like %d, %d clips, %lld rooms, path_clearance %.3f\n", argv[1],
              int(popt.scan_like), nclips, static_cast<long long>(cfg.scenes.count),
              opt.path_clearance);

  Totals T;
  for (int index = 0; index < int(cfg.scenes.count); ++index) {
    const scene::RoomSpec spec =
        scene::make_room_spec(popt, static_cast<std::uint64_t>(cfg.run.seed), index);
    scene::Scene s = scene::build_scene(spec);
    if (cfg.scenes.center_on_floor) scene::center_on_floor(s);
    if (cfg.floor.enabled) scene::refine_floor(s, dataset::floor_options(cfg));
    const auto fields = scene::build_collision_fields(s, dataset::collision_options(cfg));
    const auto recs = scene::extract_receptacles(s, dataset::receptacle_options(cfg));
    dataset::AlignmentCounts counts;
    const auto used = dataset::usable_receptacles(
        recs, &s.mesh, fields.occupancy, aopt.max_receptacles, aopt.max_receptacle_height, counts);
    const motion::AlignmentScene as = motion::prepare_scene(s, fields, used.receptacles, opt);
    const motion::FreeSpaceMap& m = as.free_space;
    Layout L;
    L.spec = &spec;
    L.shift = s.translation_applied.head<2>();
    L.zlo = opt.free_space.min_height;
    L.zhi = opt.free_space.max_height;

    // Cells.
    const double a = m.cell_size() * m.cell_size();
    const int nx = m.nx(), ny = m.ny();
    std::vector<std::uint8_t> floor(std::size_t(nx) * ny), walk(floor.size()), walk01(floor.size());
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        floor[m.index(i, j)] = m.has_floor(i, j);
        const int w = L.walkable(m.cell_center(i, j));
        walk[m.index(i, j)] = w > 0;
        walk01[m.index(i, j)] = w >= 0;
      }
    const auto dfloor = geometry::squared_distance_transform(floor, {nx, ny, 1}, true);
    Totals R;
    R.seconds = m.build_seconds;
    R.floor = a * m.floor_cells;
    R.filled = a * m.filled_cells;
    R.blocked = a * m.blocked_cells;
    R.free = a * m.num_free;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t id = m.index(i, j);
        const Vec2d c = m.cell_center(i, j);
        if (m.free(i, j) && L.walkable(c) < 0) {
          R.unsafe += a;
          if (std::getenv("FSR_DEBUG")) {
            const Vec2d p = c - L.shift;
            int which = -1;
            for (std::size_t q = 0; q < spec.primitives.size(); ++q)
              if (L.blocks(spec.primitives[q]) && in_footprint(spec.primitives[q], p, -kMargin))
                which = int(q);
            if (which >= 0) {
              const auto& q = spec.primitives[std::size_t(which)];
              std::printf(
                  "    unsafe cell (%.2f %.2f) prim %d label %d base z %.2f top %.2f inst %d\n",
                  p.x(), p.y(), which, int(q.label), q.base.z(), q.base.z() + q.size.z(),
                  q.instance);
            } else
              std::printf("    unsafe cell (%.2f %.2f) outside room\n", p.x(), p.y());
          }
        }
        if (!walk[id]) continue;
        R.walkable += a;
        if (m.free(i, j)) continue;
        if (L.beyond_cut(c))
          R.lost_cut += a;
        else if (!m.has_floor(i, j)) {
          const double d =
              dfloor[id] == geometry::kNoSite ? 1e9 : m.cell_size() * std::sqrt(double(dfloor[id]));
          const int b = d <= 0.1 ? 0 : d <= 0.2 ? 1 : d <= 0.3 ? 2 : d <= 0.5 ? 3 : 4;
          R.lost_nofloor[b] += a;
        } else
          R.lost_blocked += a;
      }
    // Layout clearance on the same lattice (walkable within the margin counts as free, the
    // border as non-free), the map's rule.
    std::vector<float> tclear(floor.size(), -1.0f);
    {
      const int px = nx + 2, py = ny + 2;
      std::vector<std::uint8_t> pad(std::size_t(px) * py, 0);
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          pad[std::size_t(i + 1) + std::size_t(px) * (j + 1)] = walk01[m.index(i, j)];
      const auto d = geometry::squared_distance_transform(pad, {px, py, 1}, false);
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          if (walk01[m.index(i, j)])
            tclear[m.index(i, j)] =
                float(m.cell_size() *
                      (std::sqrt(double(d[std::size_t(i + 1) + std::size_t(px) * (j + 1)])) - 0.5));
    }
    auto truth_clear = [&](double x, double y) {
      int i, j;
      m.cell_of(x, y, i, j);
      if (i < 0 || j < 0 || i >= nx || j >= ny) return 1.0f;  // beyond the scan: the room decides
      return tclear[m.index(i, j)];
    };

    // Candidates.
    const double step = opt.heading_step;
    const int K = int(std::floor(opt.max_facing_error / step + 1e-9));
    for (std::size_t ri = 0; ri < used.receptacles.size(); ++ri) {
      const auto draw = dataset::draw_clips(aopt.seed, hash_string(s.id), used.index[ri], nclips,
                                            aopt.clips_per_receptacle);
      for (int ci : draw) {
        const motion::PreparedClip& pc = clips[std::size_t(ci)];
        const long map_ok0 = R.map_ok, truth_ok0 = R.truth_ok;
        for (const auto& e : as.end_positions[ri])
          for (int k = -K; k <= K; ++k) {
            const Vec2d dir = e.target.head<2>() - e.end;
            const double yaw =
                std::remainder(std::atan2(dir.y(), dir.x()) + k * step - pc.end_heading, 2 * M_PI);
            const Mat4d X = motion::candidate_transform(pc, yaw, e.end);
            bool mok = true, tok = true;
            int cause = -1;
            for (std::size_t q = pc.path.size(); q-- > 0;) {
              const Vec2d p = X.topLeftCorner<2, 2>() * pc.path[q] + X.block<2, 1>(0, 3);
              const float c = m.clearance(p.x(), p.y());
              // The layout outside the scanned lattice: walkable if the room says so.
              int ii, jj;
              m.cell_of(p.x(), p.y(), ii, jj);
              const float tc =
                  m.in_map(ii, jj) ? truth_clear(p.x(), p.y()) : (L.walkable(p) > 0 ? 1.0f : -1.0f);
              if (tc < opt.path_clearance) tok = false;
              if (c < opt.path_clearance && mok) {
                mok = false;
                if (!m.in_map(ii, jj))
                  cause = 0;
                else if (L.beyond_cut(p))
                  cause = 1;
                else if (!m.has_floor(ii, jj))
                  cause = 2;
                else if (m.blocked(ii, jj))
                  cause = 3;
                else
                  cause = 4;
              }
            }
            ++R.cand;
            R.map_ok += mok;
            R.truth_ok += tok;
            R.both += mok && tok;
            R.map_only += mok && !tok;
            if (tok && !mok) ++R.lost_cause[std::size_t(cause)];
          }
        if (align) {
          const motion::PairAlignment pa = motion::align_clip(as, int(ri), pc, opt);
          ++R.pairs;
          R.pairs_with += !pa.alignments.empty();
          if (pa.alignments.empty() && std::getenv("FSR_DEBUG"))
            std::printf("    empty pair rec %zu clip %d: path ok in layout %ld, in map %ld; %s\n",
                        ri, ci, R.truth_ok - truth_ok0, R.map_ok - map_ok0,
                        motion::describe(pa.stats).c_str());
          R.evaluated += pa.stats.evaluated;
          R.accepted += pa.stats.accepted;
          R.kept += pa.stats.kept;
          for (int r = 0; r < motion::kNumRejections; ++r)
            R.rejected[std::size_t(r)] += pa.stats.rejected[std::size_t(r)];
        }
      }
    }
    double lost_nf = 0;
    for (double v : R.lost_nofloor) lost_nf += v;
    std::printf(
        "\n%s room %.1f x %.1f cut %d holes %zu usable %zu/%zu (high %lld, covered %lld)\n"
        "  map (%.0f ms, %zu faces) m^2: floor %.2f (filled %.2f) blocked %.2f free %.2f | layout "
        "walkable %.2f, lost "
        "%.2f (cut %.2f, no floor %.2f [",
        s.id.c_str(), spec.size.x(), spec.size.y(), spec.scan.cut_axis,
        spec.scan.floor_holes.size(), used.receptacles.size(), recs.size(),
        static_cast<long long>(counts.high_receptacles),
        static_cast<long long>(counts.covered_receptacles), 1e3 * R.seconds, s.mesh.faces.size(),
        R.floor, R.filled, R.blocked, R.free, R.walkable, R.lost_cut + lost_nf + R.lost_blocked,
        R.lost_cut, lost_nf);
    for (int b = 0; b < 5; ++b)
      std::printf("%s%s %.2f", b ? ", " : "", kDist[b], R.lost_nofloor[std::size_t(b)]);
    std::printf("], blocked %.2f), unsafe %.3f\n", R.lost_blocked, R.unsafe);
    std::printf(
        "  candidates %ld: path ok in map %ld, in layout %ld, both %ld, map only %ld; layout-only "
        "by cause:",
        R.cand, R.map_ok, R.truth_ok, R.both, R.map_only);
    for (int c = 0; c < 5; ++c) std::printf(" %s %ld", kCause[c], R.lost_cause[std::size_t(c)]);
    std::printf("\n");
    if (align) {
      std::printf(
          "  align: pairs %ld (with alignments %ld) evaluated %ld accepted %ld kept %ld; rejected:",
          R.pairs, R.pairs_with, R.evaluated, R.accepted, R.kept);
      for (int r = 0; r < motion::kNumRejections; ++r)
        if (R.rejected[std::size_t(r)])
          std::printf(" %s %ld", std::string(motion::rejection_name(motion::Rejection(r))).c_str(),
                      R.rejected[std::size_t(r)]);
      std::printf("\n");
    }
    // Sum.
    T.floor += R.floor;
    T.filled += R.filled;
    T.blocked += R.blocked;
    T.free += R.free;
    T.walkable += R.walkable;
    T.lost_cut += R.lost_cut;
    T.lost_blocked += R.lost_blocked;
    T.unsafe += R.unsafe;
    for (int b = 0; b < 5; ++b) T.lost_nofloor[std::size_t(b)] += R.lost_nofloor[std::size_t(b)];
    T.cand += R.cand;
    T.map_ok += R.map_ok;
    T.truth_ok += R.truth_ok;
    T.both += R.both;
    T.map_only += R.map_only;
    for (int c = 0; c < 5; ++c) T.lost_cause[std::size_t(c)] += R.lost_cause[std::size_t(c)];
    T.pairs += R.pairs;
    T.pairs_with += R.pairs_with;
    T.evaluated += R.evaluated;
    T.accepted += R.accepted;
    T.kept += R.kept;
    for (int r = 0; r < motion::kNumRejections; ++r)
      T.rejected[std::size_t(r)] += R.rejected[std::size_t(r)];
    T.usable += int(used.receptacles.size());
    T.seconds += R.seconds;
    ++T.rooms;
  }
  double lost_nf = 0;
  for (double v : T.lost_nofloor) lost_nf += v;
  std::printf(
      "\nTOTAL %d rooms, %d usable receptacles, maps built in %.0f ms\n  map m^2: floor %.2f "
      "(filled %.2f) blocked %.2f "
      "free %.2f | walkable %.2f, lost cut %.2f, no floor %.2f [",
      T.rooms, T.usable, 1e3 * T.seconds, T.floor, T.filled, T.blocked, T.free, T.walkable,
      T.lost_cut, lost_nf);
  for (int b = 0; b < 5; ++b)
    std::printf("%s%s %.2f", b ? ", " : "", kDist[b], T.lost_nofloor[std::size_t(b)]);
  std::printf("], blocked %.2f, unsafe %.3f\n", T.lost_blocked, T.unsafe);
  std::printf(
      "  candidates %ld: path ok in map %ld, in layout %ld, both %ld, map only %ld; layout-only by "
      "cause:",
      T.cand, T.map_ok, T.truth_ok, T.both, T.map_only);
  for (int c = 0; c < 5; ++c) std::printf(" %s %ld", kCause[c], T.lost_cause[std::size_t(c)]);
  std::printf("\n");
  if (align) {
    std::printf(
        "  align: pairs %ld (with alignments %ld) evaluated %ld accepted %ld kept %ld; rejected:",
        T.pairs, T.pairs_with, T.evaluated, T.accepted, T.kept);
    for (int r = 0; r < motion::kNumRejections; ++r)
      if (T.rejected[std::size_t(r)])
        std::printf(" %s %ld", std::string(motion::rejection_name(motion::Rejection(r))).c_str(),
                    T.rejected[std::size_t(r)]);
    std::printf("\n");
  }
  return 0;
}
