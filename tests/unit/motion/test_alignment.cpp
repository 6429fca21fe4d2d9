// Walk-to-scene alignment: free-space map, receptacle footprints and the candidate search, on
// small hand-made rooms (floor + table + obstacle, labelled) with the built-in body. Every
// accepted alignment is re-checked independently from the moved clip's SMPL-X parameters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/skin.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/free_space_map.hpp"
#include "mogras/motion/gait.hpp"
#include "mogras/motion/receptacle_footprint.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/floor_refine.hpp"
#include "mogras/scene/procedural.hpp"
#include "mogras/scene/receptacles.hpp"

#include "builtin_body.hpp"

using namespace mogras;
using namespace mogras::motion;
using scene::Scene;
namespace nyu40 = scene::nyu40;

namespace {

const test_support::BuiltinBody& the_body() {
  return test_support::builtin_body();
}

// ---- scenes -------------------------------------------------------------------------------

void add_tri(Scene& s, const Vec3d& a, const Vec3d& b, const Vec3d& c, scene::Label l) {
  const auto n = static_cast<std::uint32_t>(s.mesh.vertices.size());
  for (const Vec3d* p : {&a, &b, &c}) s.mesh.vertices.push_back(p->cast<float>());
  s.labels.insert(s.labels.end(), {l, l, l});
  s.mesh.faces.push_back({n, n + 1, n + 2});
}
// Quad a, a + u, a + u + v, a + v; normal u x v.
void add_quad(Scene& s, const Vec3d& a, const Vec3d& u, const Vec3d& v, scene::Label l) {
  add_tri(s, a, a + u, a + u + v, l);
  add_tri(s, a, a + u + v, a + v, l);
}
// Box [lo, hi] without its bottom face, top facing up.
void add_box(Scene& s, const Vec3d& lo, const Vec3d& hi, scene::Label l) {
  const Vec3d d = hi - lo;
  add_quad(s, {lo.x(), lo.y(), hi.z()}, {d.x(), 0, 0}, {0, d.y(), 0}, l);  // top
  add_quad(s, lo, {0, 0, d.z()}, {d.x(), 0, 0}, l);                        // y = lo
  add_quad(s, {lo.x(), hi.y(), lo.z()}, {d.x(), 0, 0}, {0, 0, d.z()}, l);  // y = hi
  add_quad(s, lo, {0, d.y(), 0}, {0, 0, d.z()}, l);                        // x = lo
  add_quad(s, {hi.x(), lo.y(), lo.z()}, {0, 0, d.z()}, {0, d.y(), 0}, l);  // x = hi
}
// Floor [0, X] x [0, Y] as cells of `cell` m, leaving out cells whose centre is in a hole.
struct Rect {
  double x0, y0, x1, y1;
  bool contains(double x, double y) const { return x > x0 && x < x1 && y > y0 && y < y1; }
  // Distance in the plane from (x, y) to the closed rectangle, and its nearest point.
  double distance(const Vec2d& p, Vec2d* q = nullptr) const {
    const Vec2d c(std::clamp(p.x(), x0, x1), std::clamp(p.y(), y0, y1));
    if (q) *q = c;
    return (p - c).norm();
  }
};
void add_floor(Scene& s, double X, double Y, double cell, const std::vector<Rect>& holes = {}) {
  for (double y = 0; y < Y - 1e-9; y += cell)
    for (double x = 0; x < X - 1e-9; x += cell) {
      const double cx = x + 0.5 * cell, cy = y + 0.5 * cell;
      bool hole = false;
      for (const Rect& h : holes) hole = hole || h.contains(cx, cy);
      if (!hole) add_quad(s, {x, y, 0}, {cell, 0, 0}, {0, cell, 0}, nyu40::floor);
    }
}
void add_walls(Scene& s, double X, double Y, double H) {
  add_quad(s, {0, 0, 0}, {X, 0, 0}, {0, 0, H}, nyu40::wall);
  add_quad(s, {X, 0, 0}, {0, Y, 0}, {0, 0, H}, nyu40::wall);
  add_quad(s, {X, Y, 0}, {-X, 0, 0}, {0, 0, H}, nyu40::wall);
  add_quad(s, {0, Y, 0}, {0, -Y, 0}, {0, 0, H}, nyu40::wall);
}

constexpr double kRoomX = 4.0, kRoomY = 3.5;
const Rect kTable{2.6, 1.35, 3.4, 2.15};   // top at 0.75
const Rect kObstacle{0.8, 2.3, 1.4, 2.9};  // a box 1 m high

Scene room(bool low_clutter = false) {
  Scene s;
  s.id = low_clutter ? "test_room_cluttered" : "test_room";
  add_floor(s, kRoomX, kRoomY, 0.25);
  add_walls(s, kRoomX, kRoomY, 2.4);
  add_box(s, {kTable.x0, kTable.y0, 0}, {kTable.x1, kTable.y1, 0.75}, nyu40::table);
  add_box(s, {kObstacle.x0, kObstacle.y0, 0}, {kObstacle.x1, kObstacle.y1, 1.0}, nyu40::box);
  if (low_clutter)  // 6 cm high boxes (below ankle height) covering the floor but the table
    for (const Rect& r : {Rect{0.05, 0.05, 3.95, 1.3}, Rect{0.05, 2.2, 3.95, 3.45},
                          Rect{0.05, 1.3, 2.55, 2.2}, Rect{3.45, 1.3, 3.95, 2.2}})
      add_box(s, {r.x0, r.y0, 0}, {r.x1, r.y1, 0.06}, nyu40::otherprop);
  return s;
}

struct SceneData {
  Scene scene;
  scene::CollisionFields fields;
  std::vector<scene::Receptacle> receptacles;
};
SceneData make_scene_data(Scene s) {
  SceneData d;
  d.scene = std::move(s);
  d.fields = scene::build_collision_fields(d.scene, {});
  d.receptacles = scene::extract_receptacles(d.scene, {});
  return d;
}
const SceneData& the_room() {
  static const SceneData d = make_scene_data(room());
  return d;
}

// ---- clips --------------------------------------------------------------------------------

Mat3d rz(double a) {
  return Eigen::AngleAxisd(a, Vec3d::UnitZ()).toRotationMatrix();
}

// The rest body with lowered arms, Z-up, facing +X, sliding `length` m along +X (frames at 30
// fps, speed 1 m/s).
Clip straight_clip(double length, const std::string& id = "test/straight") {
  Clip c;
  c.id = id;
  c.source = "procedural";
  c.fps = 30;
  const Mat3d R = rz(kPi / 2) * Eigen::AngleAxisd(kPi / 2, Vec3d::UnitX()).toRotationMatrix();
  const Vec3d orient = Eigen::AngleAxisd(R).angle() * Eigen::AngleAxisd(R).axis();
  const int n = static_cast<int>(std::lround(length * 30)) + 1;
  for (int f = 0; f < n; ++f) {
    ClipFrame fr;
    fr.global_orient = orient;
    fr.transl = Vec3d(double(f) / 30.0, 0.3, 0.9);  // arbitrary: the alignment moves it
    fr.body[body::kLeftShoulder - 1] = Vec3d(0, 0, -1.25);
    fr.body[body::kRightShoulder - 1] = Vec3d(0, 0, 1.25);
    c.frames.push_back(fr);
  }
  return c;
}

const PreparedClip& the_clip() {
  static const PreparedClip pc =
      prepare_clip(the_body().model, the_body().groups, straight_clip(1.2), 0);
  return pc;
}

// ---- independent re-check -----------------------------------------------------------------

// Checks every constraint of `al` from the moved clip's parameters with straightforward code:
// body::pose_vertices per frame against the occupancy grid, the SDF and the plane z = 0, the
// pelvis against the room, table and obstacle rectangles.
void recheck(const SceneData& d, const Alignment& al, const AlignmentOptions& opt,
             const Rect& receptacle, const std::vector<Rect>& furniture) {
  const body::BodyModel& model = the_body().model;
  const body::VertexGroups& groups = the_body().groups;
  const Clip& moved = al.moved;
  ASSERT_GT(moved.num_frames(), 0);
  const int V = model.num_vertices();
  double worst_depth = 0, worst_frac = 0, worst_sole = 0, min_clearance = 1e9;
  for (int f = 0; f < moved.num_frames(); ++f) {
    const body::BodyPose pose = frame_pose(moved, f);
    const body::RowMatX3d v = body::pose_vertices(model, pose);
    int inside = 0;
    for (int k = 0; k < V; ++k) {
      const Vec3d p = v.row(k).transpose();
      if (d.fields.occupancy.occupied(p.cast<float>())) {
        ++inside;
        worst_depth = std::max(worst_depth, -d.fields.sdf.value(p));
        min_clearance = std::min(min_clearance, d.fields.sdf.value(p));
      }
    }
    for (auto k : groups.collision)
      min_clearance = std::min(min_clearance, d.fields.sdf.value(v.row(k).transpose()));
    worst_frac = std::max(worst_frac, double(inside) / V);
    double sole = 1e9;
    for (int s = 0; s < 2; ++s)
      for (auto k : groups.soles[s]) sole = std::min(sole, v(k, 2));
    worst_sole = std::max(worst_sole, std::abs(sole));
    const Vec3d pelvis = body::pose_joints(model, pose)[0];
    // Inside the room, off the furniture (the free-space map is conservative by a voxel).
    EXPECT_GT(pelvis.x(), opt.path_clearance) << "frame " << f;
    EXPECT_LT(pelvis.x(), kRoomX - opt.path_clearance) << "frame " << f;
    EXPECT_GT(pelvis.y(), opt.path_clearance) << "frame " << f;
    EXPECT_LT(pelvis.y(), kRoomY - opt.path_clearance) << "frame " << f;
    for (const Rect& r : furniture)
      EXPECT_GE(r.distance(pelvis.head<2>()), opt.path_clearance - 1e-6) << "frame " << f;
    if (f == moved.num_frames() - 1) {
      EXPECT_LT((pelvis - al.end_pelvis).norm(), 1e-9);
      Vec2d q;
      const double reach = receptacle.distance(pelvis.head<2>(), &q);
      EXPECT_NEAR(reach, al.reach, 1e-6);  // the scene's vertices are float
      EXPECT_GE(reach, opt.min_reach - 1e-9);
      EXPECT_LE(reach, opt.max_reach + 1e-9);
      EXPECT_LT((q - al.target.head<2>()).norm(), 1e-6);
      EXPECT_NEAR(al.target.z(), 0.75, 1e-6);
      const Vec2d fwd = forward_direction(moved.frames.back());
      const Vec2d dir = (q - pelvis.head<2>()).normalized();
      const double err = std::acos(std::clamp(fwd.dot(dir), -1.0, 1.0));
      EXPECT_NEAR(err, al.facing_error, 1e-5);
      EXPECT_LE(err, opt.max_facing_error + 1e-6);
    }
  }
  // Float lookups in the search vs double here: allow one vertex and 0.1 mm.
  EXPECT_LE(worst_depth, opt.max_penetration + 1e-4);
  EXPECT_LT(worst_frac, opt.max_inside_fraction + 1.0 / V);
  EXPECT_LE(worst_sole, opt.max_sole_deviation + 1e-5);
  EXPECT_NEAR(worst_depth, al.diagnostics.max_penetration, 1e-4);
  EXPECT_NEAR(worst_frac, al.diagnostics.inside_fraction, 1.5 / V);
  EXPECT_NEAR(worst_sole, al.diagnostics.max_sole_deviation, 1e-5);
  EXPECT_NEAR(min_clearance, al.diagnostics.min_clearance, 1e-4);
  EXPECT_GT(al.diagnostics.min_path_clearance, opt.path_clearance - 1e-9);
}

void expect_same(const SceneAlignment& a, const SceneAlignment& b) {
  ASSERT_EQ(a.alignments.size(), b.alignments.size());
  for (std::size_t k = 0; k < a.alignments.size(); ++k) {
    const Alignment &x = a.alignments[k], &y = b.alignments[k];
    EXPECT_EQ(x.clip, y.clip);
    EXPECT_EQ(x.receptacle, y.receptacle);
    EXPECT_EQ(x.candidate, y.candidate);
    EXPECT_EQ(x.yaw, y.yaw);
    EXPECT_EQ(x.translation, y.translation);
    EXPECT_EQ(x.diagnostics.max_penetration, y.diagnostics.max_penetration);
    EXPECT_EQ(x.diagnostics.min_clearance, y.diagnostics.min_clearance);
    ASSERT_EQ(x.moved.num_frames(), y.moved.num_frames());
    for (int f = 0; f < x.moved.num_frames(); ++f) {
      EXPECT_EQ(x.moved.frames[f].transl, y.moved.frames[f].transl);
      EXPECT_EQ(x.moved.frames[f].global_orient, y.moved.frames[f].global_orient);
    }
  }
  EXPECT_EQ(a.stats.evaluated, b.stats.evaluated);
  EXPECT_EQ(a.stats.accepted, b.stats.accepted);
  EXPECT_EQ(a.stats.generated, b.stats.generated);
  EXPECT_EQ(a.stats.rejected, b.stats.rejected);
}

}  // namespace

// ---- free-space map -----------------------------------------------------------------------

TEST(FreeSpaceMap, TriangleSquareOverlap) {
  const Vec2d lo(0, 0), hi(1, 1);
  EXPECT_TRUE(triangle_square_overlap_2d({0.2, 0.2}, {0.4, 0.2}, {0.2, 0.4}, lo, hi));  // inside
  EXPECT_TRUE(triangle_square_overlap_2d({-1, -1}, {3, -1}, {-1, 3}, lo, hi));  // contains it
  EXPECT_TRUE(triangle_square_overlap_2d({1, 1}, {2, 1}, {1, 2}, lo, hi));      // touches a corner
  // Near the corner but separated by the hypotenuse direction only.
  EXPECT_FALSE(triangle_square_overlap_2d({1.6, 0.5}, {0.5, 1.6}, {2, 2}, lo, hi));
  EXPECT_FALSE(triangle_square_overlap_2d({1.1, 0}, {2, 0}, {1.5, 1}, lo, hi));
  // Degenerate: a segment crossing the square, and one beside it.
  EXPECT_TRUE(triangle_square_overlap_2d({-1, 0.5}, {2, 0.5}, {0.5, 0.5}, lo, hi));
  EXPECT_FALSE(triangle_square_overlap_2d({-1, 0.25}, {2, 0.25}, {0.5, 0.25}, {0, 0}, {1, 0.2}));
  // Separated by an edge normal only (x + y >= 0.6 vs a square with x + y <= 0.4).
  EXPECT_FALSE(triangle_square_overlap_2d({-1, 1.6}, {1.6, -1}, {0.3, 1.3}, lo, {0.2, 0.2}));
}

TEST(FreeSpaceMap, FloorFurnitureAndClearance) {
  const SceneData& d = the_room();
  const FreeSpaceMap m = build_free_space_map(d.scene, d.fields, {});
  ASSERT_EQ(m.nx(), d.fields.occupancy.nx());
  ASSERT_EQ(m.ny(), d.fields.occupancy.ny());
  auto free_at = [&](double x, double y) {
    int i, j;
    m.cell_of(x, y, i, j);
    return m.free(i, j);
  };
  EXPECT_TRUE(free_at(1.0, 1.0));
  EXPECT_TRUE(free_at(2.0, 1.75));
  EXPECT_FALSE(free_at(3.0, 1.75));   // under the table (column filled)
  EXPECT_FALSE(free_at(1.1, 2.6));    // obstacle
  EXPECT_FALSE(free_at(-0.05, 1.0));  // outside the room: no floor
  EXPECT_FALSE(free_at(4.05, 1.0));
  const double h = m.cell_size();
  // Clearance: within two cells below the true distance to the blocked region.
  EXPECT_LE(m.clearance(2.0, 1.75), 0.6 + 1e-6);
  EXPECT_GE(m.clearance(2.0, 1.75), 0.6 - 2 * h);
  EXPECT_LE(m.clearance(1.0, 1.0), 1.0 + 1e-6);  // the walls x = 0 and y = 0
  EXPECT_GE(m.clearance(1.0, 1.0), 1.0 - 2 * h);
  EXPECT_LT(m.clearance(3.0, 1.75), 0.0f);
  EXPECT_NEAR(m.floor_height(1.0, 1.0), 0.0, 1e-6);
  EXPECT_EQ(m.filled_cells, 0u);
  EXPECT_GT(m.num_free, 0u);
}

TEST(FreeSpaceMap, ClosesSmallFloorHolesOnly) {
  Scene s;
  s.id = "holes";
  add_floor(s, 3.0, 2.0, 0.1, {Rect{0.5, 0.5, 0.7, 0.7}, Rect{1.5, 0.5, 2.4, 1.5}});
  add_walls(s, 3.0, 2.0, 2.0);
  const auto fields = scene::build_collision_fields(s, {});
  FreeSpaceOptions o;
  o.floor_close_radius = 0.15;
  o.unscanned_floor_radius = 0;  // the closing alone
  const FreeSpaceMap m = build_free_space_map(s, fields, o);
  auto cell = [&](double x, double y, int& i, int& j) { m.cell_of(x, y, i, j); };
  int i, j;
  cell(0.6, 0.6, i, j);  // 0.2 m hole: closed, no height measurement
  EXPECT_TRUE(m.has_floor(i, j));
  EXPECT_TRUE(std::isnan(m.floor_height(0.6, 0.6)));
  cell(1.95, 1.0, i, j);  // 0.9 x 1.0 m hole: stays open
  EXPECT_FALSE(m.has_floor(i, j));
  EXPECT_FALSE(m.free(i, j));
  EXPECT_GT(m.filled_cells, 0u);
  o.floor_close_radius = 0;
  const FreeSpaceMap m0 = build_free_space_map(s, fields, o);
  cell(0.6, 0.6, i, j);
  EXPECT_FALSE(m0.has_floor(i, j));
  o.min_height = 2.0;
  o.max_height = 1.0;
  EXPECT_THROW(build_free_space_map(s, fields, o), ConfigError);
}

// Unscanned floor (no floor face) next to scanned floor is walkable up to
// unscanned_floor_radius from it, never beyond, never through a wall or furniture, and has no
// floor height; a large unscanned region stays unwalkable. Brute force against the map without
// the rim: the rim's path distance is at least the Euclidean distance between cell centres and
// at most 8.3 % more.
TEST(FreeSpaceMap, UnscannedFloorNearScannedFloorWithinTheLimit) {
  Scene s;
  s.id = "unscanned";
  // Scanned floor x < 2.5 except a 0.3 m band along the wall y = 0; x > 2.5 is unscanned
  // (1.5 m wide); a box (labelled) stands in the unscanned part next to the scanned floor.
  add_floor(s, 4.0, 2.0, 0.05, {Rect{2.5, -1, 5, 3}, Rect{-1, -1, 5, 0.3}});
  add_walls(s, 4.0, 2.0, 2.0);
  add_box(s, {2.55, 1.0, 0}, {2.95, 1.4, 0.8}, nyu40::cabinet);
  const auto fields = scene::build_collision_fields(s, {});
  FreeSpaceOptions o;
  o.unscanned_floor_radius = 0;
  const FreeSpaceMap m0 = build_free_space_map(s, fields, o);
  o.unscanned_floor_radius = 0.2;
  const FreeSpaceMap m = build_free_space_map(s, fields, o);
  EXPECT_EQ(m0.unscanned_cells, 0u);
  EXPECT_GT(m.unscanned_cells, 0u);
  const double h = m.cell_size(), R = o.unscanned_floor_radius;
  std::vector<Vec2d> sources;  // scanned, unblocked floor cells
  for (int j = 0; j < m0.ny(); ++j)
    for (int i = 0; i < m0.nx(); ++i)
      if (m0.has_floor(i, j) && !m0.blocked(i, j)) sources.push_back(m0.cell_center(i, j));
  std::size_t rim = 0;
  for (int j = 0; j < m.ny(); ++j)
    for (int i = 0; i < m.nx(); ++i) {
      EXPECT_EQ(m.blocked(i, j), m0.blocked(i, j));
      if (m0.has_floor(i, j)) {
        EXPECT_TRUE(m.has_floor(i, j));
        continue;
      }
      const Vec2d c = m.cell_center(i, j);
      double d = 1e9;
      for (const Vec2d& q : sources) d = std::min(d, (c - q).norm());
      // Inside the room, off the cabinet (with a cell of margin): reached in a straight line.
      const bool open =
          c.x() > h && c.x() < 4.0 - h && c.y() > h && c.y() < 2.0 - h &&
          !(c.x() > 2.55 - h && c.x() < 2.95 + h && c.y() > 1.0 - h && c.y() < 1.4 + h);
      if (d > R + 1e-9 || m.blocked(i, j) || c.x() < 0 || c.y() < 0 || c.x() > 4.0 || c.y() > 2.0) {
        EXPECT_FALSE(m.free(i, j)) << "cell " << i << " " << j;
      } else if (open && d * 1.0824 <= R) {
        EXPECT_TRUE(m.free(i, j)) << "cell " << i << " " << j;
      }
      if (m.has_floor(i, j)) {
        ++rim;
        EXPECT_TRUE(std::isnan(m.floor_height(c.x(), c.y())));
      }
    }
  EXPECT_EQ(rim, m.unscanned_cells);
  // Known answers: 0.1 m into the unscanned part and into the band: walkable; 0.5 m in: not.
  int i, j;
  m.cell_of(2.6, 0.7, i, j);
  EXPECT_TRUE(m.free(i, j));
  EXPECT_FALSE(m0.free(i, j));
  m.cell_of(1.0, 0.2, i, j);
  EXPECT_TRUE(m.free(i, j));
  m.cell_of(3.0, 0.7, i, j);
  EXPECT_FALSE(m.free(i, j));
  m.cell_of(3.5, 1.5, i, j);
  EXPECT_FALSE(m.free(i, j));
  // Outside the wall x = 0, 5 cm from scanned floor but behind the wall: not floor.
  m.cell_of(-0.05, 1.0, i, j);
  ASSERT_TRUE(m.in_map(i, j));
  EXPECT_FALSE(m.has_floor(i, j));
  // Floor heights are those of the map without the rim.
  for (std::size_t k = 0; k < m.floor_height_cells().size(); ++k) {
    const float a = m.floor_height_cells()[k], b = m0.floor_height_cells()[k];
    EXPECT_TRUE((std::isnan(a) && std::isnan(b)) || a == b);
  }
  o.unscanned_floor_radius = -0.1;
  EXPECT_THROW(build_free_space_map(s, fields, o), ConfigError);
}

// Obstacles block the map whatever their label: an unlabelled box, floor-labelled clutter
// 0.3 m high (a mislabelled furniture bottom) and an unlabelled box over a floor hole, none of
// them in the occupancy grid. Unlabelled floor is walkable but has no floor height.
TEST(FreeSpaceMap, ObstaclesAndFloorWhateverTheLabel) {
  Scene s;
  s.id = "labels";
  add_floor(s, 4.0, 2.0, 0.05, {Rect{2.8, 0.8, 3.3, 1.3}, Rect{0.5, 1.5, 1.0, 1.8}});
  add_walls(s, 4.0, 2.0, 2.0);
  add_box(s, {0.5, 0.5, 0}, {1.0, 1.0, 1.0}, nyu40::unlabeled);
  add_box(s, {1.5, 0.5, 0}, {2.0, 1.0, 0.3}, nyu40::floor);
  add_box(s, {2.85, 0.85, 0}, {3.25, 1.25, 0.9}, nyu40::unlabeled);  // over the hole
  // An unlabelled floor patch in place of the floor-labelled faces.
  for (double y = 1.5; y < 1.8 - 1e-9; y += 0.05)
    for (double x = 0.5; x < 1.0 - 1e-9; x += 0.05)
      add_quad(s, {x, y, 0.001}, {0.05, 0, 0}, {0, 0.05, 0}, nyu40::unlabeled);
  // The occupancy by labels only (collision.unlabelled_obstacles = false) does not see them;
  // by default it sees the unlabelled boxes, not the floor-labelled one.
  scene::CollisionOptions labels_only;
  labels_only.unlabelled_obstacles = false;
  const auto fields = scene::build_collision_fields(s, labels_only);
  const auto fields_default = scene::build_collision_fields(s, {});
  for (const Vec3f& p :
       {Vec3f(0.75f, 0.75f, 0.5f), Vec3f(1.75f, 0.75f, 0.2f), Vec3f(3.05f, 1.05f, 0.5f)})
    EXPECT_FALSE(fields.occupancy.occupied(p));  // the labels hide them from the occupancy
  EXPECT_TRUE(fields_default.occupancy.occupied(Vec3f(0.75f, 0.75f, 0.5f)));
  EXPECT_TRUE(fields_default.occupancy.occupied(Vec3f(3.05f, 1.05f, 0.5f)));
  EXPECT_FALSE(fields_default.occupancy.occupied(Vec3f(1.75f, 0.75f, 0.2f)));
  FreeSpaceOptions o;
  const FreeSpaceMap m = build_free_space_map(s, fields, o);
  o.mesh_obstacles = false;
  o.unlabelled_floor = false;
  const FreeSpaceMap old = build_free_space_map(s, fields, o);
  int i, j;
  for (const Vec2d& p : {Vec2d(0.75, 0.75), Vec2d(0.55, 0.55), Vec2d(1.75, 0.75), Vec2d(1.95, 0.95),
                         Vec2d(3.05, 1.05), Vec2d(2.9, 0.9)}) {
    m.cell_of(p.x(), p.y(), i, j);
    EXPECT_TRUE(m.blocked(i, j)) << p.transpose();
    EXPECT_FALSE(m.free(i, j)) << p.transpose();
    EXPECT_LT(m.clearance(p.x(), p.y()), 0.0f);
  }
  old.cell_of(0.75, 0.75, i, j);
  EXPECT_TRUE(old.free(i, j));  // what the voxels alone let through
  old.cell_of(1.75, 0.75, i, j);
  EXPECT_TRUE(old.free(i, j));
  EXPECT_GT(m.mesh_blocked_cells, 0u);
  EXPECT_EQ(old.mesh_blocked_cells, 0u);
  // Between the obstacles: free in both.
  m.cell_of(1.25, 0.75, i, j);
  EXPECT_TRUE(m.free(i, j));
  // The unlabelled floor patch: walkable, no height; a hole without the option (and the rim).
  m.cell_of(0.75, 1.65, i, j);
  EXPECT_TRUE(m.free(i, j));
  EXPECT_TRUE(std::isnan(m.floor_height(0.75, 1.65)));
  EXPECT_GT(m.unlabelled_cells, 0u);
  o.unscanned_floor_radius = 0;
  const FreeSpaceMap none = build_free_space_map(s, fields, o);
  none.cell_of(0.75, 1.65, i, j);
  EXPECT_FALSE(none.has_floor(i, j));
  EXPECT_NEAR(m.floor_height(0.3, 1.65), 0.0, 1e-6);  // floor-labelled: measured
}

// A walk through an obstacle is rejected by the path stage whatever the obstacle's label: the
// straight 1.2 m walk ending 0.5 m in front of the table, with an unlabelled box, a
// floor-labelled 0.3 m box, or an unlabelled box over a floor hole across its path.
TEST(FreeSpaceMap, WalksThroughObstaclesAreRejected) {
  const PreparedClip& pc = the_clip();
  const Vec2d end(2.1, 1.75);
  const double yaw = wrap_angle(0.0 - pc.end_heading);  // walking along +X, facing the table
  struct Case {
    const char* name;
    scene::Label label;
    double top;
    bool hole;
  };
  AlignmentOptions opt;
  for (const Case& k :
       {Case{"none", nyu40::unlabeled, 0, false}, Case{"unlabelled", nyu40::unlabeled, 1.0, false},
        Case{"floor-labelled", nyu40::floor, 0.3, false},
        Case{"unlabelled over a hole", nyu40::unlabeled, 0.9, true}}) {
    SCOPED_TRACE(k.name);
    const Rect box{1.35, 1.55, 1.6, 1.95};
    Scene s;
    s.id = std::string("walk_") + k.name;
    add_floor(s, kRoomX, kRoomY, 0.05, k.hole ? std::vector<Rect>{box} : std::vector<Rect>{});
    add_walls(s, kRoomX, kRoomY, 2.4);
    add_box(s, {kTable.x0, kTable.y0, 0}, {kTable.x1, kTable.y1, 0.75}, nyu40::table);
    if (k.top > 0) add_box(s, {box.x0, box.y0, 0}, {box.x1, box.y1, k.top}, k.label);
    const SceneData d = make_scene_data(std::move(s));
    ASSERT_EQ(d.receptacles.size(), 1u);
    const AlignmentScene as = prepare_scene(d.scene, d.fields, d.receptacles, opt);
    const CandidateCheck c = check_candidate(as, 0, pc, yaw, end, opt, true);
    if (k.top == 0) {
      EXPECT_GE(c.diagnostics.min_path_clearance, opt.path_clearance);  // the way is clear
      continue;
    }
    EXPECT_FALSE(c.valid);
    EXPECT_EQ(c.reason, Rejection::path);
    EXPECT_LT(c.diagnostics.min_path_clearance, 0.0);
    AlignmentOptions voxels_only = opt;
    voxels_only.free_space.mesh_obstacles = false;
    const AlignmentScene av = prepare_scene(d.scene, d.fields, d.receptacles, voxels_only);
    const CandidateCheck cv = check_candidate(av, 0, pc, yaw, end, voxels_only, true);
    if (k.label == nyu40::floor) {
      // Floor-labelled clutter is not in the occupancy: the voxels alone let the walk through.
      EXPECT_GE(cv.diagnostics.min_path_clearance, opt.path_clearance);
    } else {
      // Unlabelled obstacles are in the occupancy too (collision.unlabelled_obstacles).
      EXPECT_FALSE(cv.valid);
      EXPECT_LT(cv.diagnostics.min_path_clearance, 0.0);
    }
  }
}

// ---- footprint ----------------------------------------------------------------------------

TEST(ReceptacleFootprint, NearestPointAndTarget) {
  const SceneData& d = the_room();
  ASSERT_EQ(d.receptacles.size(), 1u);  // the table top (the obstacle is a box)
  const ReceptacleFootprint fp = make_footprint(d.scene, d.receptacles[0]);
  Vec3d t;
  // (float scene vertices: 1e-6)
  EXPECT_NEAR(fp.nearest({2.1, 1.75}, t), 0.5, 1e-6);
  EXPECT_LT((t - Vec3d(2.6, 1.75, 0.75)).norm(), 1e-6);
  EXPECT_NEAR(fp.nearest({2.3, 1.05}, t), std::hypot(0.3, 0.3), 1e-6);  // corner
  EXPECT_LT((t - Vec3d(2.6, 1.35, 0.75)).norm(), 1e-6);
  EXPECT_EQ(fp.nearest({3.0, 1.7}, t), 0.0);  // over the surface
  EXPECT_LT((t - Vec3d(3.0, 1.7, 0.75)).norm(), 1e-6);
  // Against the rectangle on a grid of points.
  for (double x = 1.9; x < 4.0; x += 0.137)
    for (double y = 0.7; y < 2.9; y += 0.121)
      EXPECT_NEAR(fp.nearest({x, y}, t), kTable.distance({x, y}), 1e-6);
}

// ---- prepared clip ------------------------------------------------------------------------

static void prepared_clip_is_the_posed_clip() {
  const PreparedClip& pc = the_clip();
  const body::BodyModel& model = the_body().model;
  ASSERT_EQ(pc.num_frames, 37);
  ASSERT_EQ(pc.num_vertices, model.num_vertices());
  const int f = 20;
  const body::RowMatX3d v = body::pose_vertices(model, frame_pose(pc.clip, f));
  double err = 0;
  for (int k = 0; k < pc.num_vertices; ++k) {
    const std::size_t o = std::size_t(f) * pc.num_vertices + k;
    err = std::max(err, (Vec3d(pc.vx[o], pc.vy[o], pc.vz[o]) -
                         v.row(pc.vertex_order[std::size_t(k)]).transpose())
                            .norm());
  }
  for (int k = 0; k < pc.num_subset; ++k) {
    const std::size_t o = std::size_t(f) * pc.num_subset + k;
    err = std::max(err, (Vec3d(pc.sx[o], pc.sy[o], pc.sz[o]) -
                         v.row(pc.subset_order[std::size_t(k)]).transpose())
                            .norm());
  }
  // Every vertex once; the subset is the collision group; parts are bounded by their spheres.
  std::vector<std::uint32_t> sorted = pc.vertex_order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < sorted.size(); ++k) ASSERT_EQ(sorted[k], k);
  sorted = pc.subset_order;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, the_body().groups.collision);
  for (int q = 0; q < pc.num_parts; ++q) {
    const std::size_t id = std::size_t(f) * pc.num_parts + q;
    const Vec3d c(pc.px[id], pc.py[id], pc.pz[id]);
    for (int k = pc.part_begin[q]; k < pc.part_begin[q + 1]; ++k) {
      const std::size_t o = std::size_t(f) * pc.num_vertices + k;
      EXPECT_LE((Vec3d(pc.vx[o], pc.vy[o], pc.vz[o]) - c).norm(), pc.pr[id]);
    }
  }
  EXPECT_LT(err, 1e-5);
  // The lowest sole vertex of the clip meets z = 0 after the offset.
  double zmin = 1e9;
  for (float z : pc.fz) zmin = std::min(zmin, double(z));
  EXPECT_NEAR(zmin + pc.z_offset, 0.0, 1e-12);
  EXPECT_NEAR(pc.end_heading, 0.0, 1e-9);  // facing +X
  EXPECT_LT((pc.pelvis.back() - (pc.clip.frames.back().transl + pc.rest_pelvis)).norm(), 1e-9);
  // Path samples at most path_step apart.
  for (std::size_t k = 1; k < pc.path.size(); ++k)
    EXPECT_LE((pc.path[k] - pc.path[k - 1]).norm(), AlignmentOptions{}.path_step + 1e-12);
}

static void transform_moves_the_posed_vertices() {
  const PreparedClip& pc = the_clip();
  const double yaw = 0.7;
  const Vec2d end(1.9, 1.6);
  const Mat4d T = candidate_transform(pc, yaw, end);
  const Mat3d R = T.block<3, 3>(0, 0);
  const Vec3d t = T.block<3, 1>(0, 3);
  EXPECT_LT((R - rz(yaw)).norm(), 1e-12);
  EXPECT_LT(((R * pc.pelvis.back() + t).head<2>() - end).norm(), 1e-12);
  const Clip moved = moved_rigidly(pc.clip, pc.rest_pelvis, R, t);
  const int f = 5;
  const body::RowMatX3d a = body::pose_vertices(the_body().model, frame_pose(pc.clip, f));
  const body::RowMatX3d b = body::pose_vertices(the_body().model, frame_pose(moved, f));
  double err = 0;
  for (int k = 0; k < a.rows(); k += 7)
    err = std::max(err, (R * a.row(k).transpose() + t - b.row(k).transpose()).norm());
  EXPECT_LT(err, 1e-9);
}

// ---- search -------------------------------------------------------------------------------

static void accepted_alignments_pass_an_independent_check() {
  const SceneData& d = the_room();
  AlignmentOptions opt;
  opt.seed = 7;
  const AlignmentScene as = prepare_scene(d.scene, d.fields, d.receptacles, opt);
  const PairAlignment pa = align_clip(as, 0, the_clip(), opt);
  ASSERT_FALSE(pa.alignments.empty());
  EXPECT_LE(int(pa.alignments.size()), opt.max_alignments);
  EXPECT_EQ(pa.stats.accepted, opt.pool_size);
  EXPECT_EQ(pa.stats.kept, std::int64_t(pa.alignments.size()));
  std::int64_t rejected = 0;
  for (auto n : pa.stats.rejected) rejected += n;
  EXPECT_EQ(pa.stats.evaluated, pa.stats.accepted + rejected);
  EXPECT_EQ(pa.stats.rejected[int(Rejection::reach)], 0);   // by construction
  EXPECT_EQ(pa.stats.rejected[int(Rejection::facing)], 0);  // by construction
  EXPECT_GT(pa.stats.rejected[int(Rejection::path)], 0);    // walls and furniture
  for (const Alignment& al : pa.alignments) {
    SCOPED_TRACE("candidate " + std::to_string(al.candidate));
    recheck(d, al, opt, kTable, {kTable, kObstacle});
    EXPECT_EQ(al.clip_id, "test/straight");
    EXPECT_EQ(al.receptacle, 0);
    EXPECT_LT((al.transform.block<3, 1>(0, 3) - al.translation).norm(), 1e-15);
  }
  // Spread: pairwise selection distance >= min_separation.
  for (std::size_t a = 0; a < pa.alignments.size(); ++a)
    for (std::size_t b = a + 1; b < pa.alignments.size(); ++b) {
      const auto &x = pa.alignments[a], &y = pa.alignments[b];
      const double dyaw = std::remainder(x.yaw - y.yaw, 2 * kPi) * opt.heading_scale;
      const double dist =
          std::sqrt((x.end_pelvis - y.end_pelvis).head<2>().squaredNorm() + dyaw * dyaw);
      EXPECT_GE(dist, opt.min_separation);
    }
}

static void procedural_walk_passes_an_independent_check() {
  // A real gait (swinging feet, arm swing, pelvis bob), 1.2 m along +X.
  GaitOptions g;
  g.duration = 1.0;
  const Clip walk = make_walk(the_body().model, g);
  const SceneData& d = the_room();
  AlignmentOptions opt;
  opt.seed = 3;
  const PreparedClip pc = prepare_clip(the_body().model, the_body().groups, walk, 5, opt);
  EXPECT_NEAR(pc.end_heading, 0.0, 0.1);  // walks along +X (pelvis yaw oscillation aside)
  const AlignmentScene as = prepare_scene(d.scene, d.fields, d.receptacles, opt);
  const PairAlignment pa = align_clip(as, 0, pc, opt);
  ASSERT_FALSE(pa.alignments.empty());
  for (const Alignment& al : pa.alignments) {
    SCOPED_TRACE("candidate " + std::to_string(al.candidate));
    EXPECT_EQ(al.clip, 5);
    EXPECT_EQ(al.clip_id, walk.id);
    recheck(d, al, opt, kTable, {kTable, kObstacle});
  }
}

static void staged_checks_agree_with_complete_checks() {
  const SceneData& d = the_room();
  AlignmentOptions opt;
  const AlignmentScene as = prepare_scene(d.scene, d.fields, d.receptacles, opt);
  const PreparedClip& pc = the_clip();
  AlignmentOptions no_cull = opt;
  no_cull.part_culling = false;
  int valid = 0, n = 0;
  std::array<int, kNumRejections> reasons{};
  for (double x = 1.9; x <= 3.9; x += 0.3)
    for (double y = 0.8; y <= 2.8; y += 0.3)
      for (double dyaw : {-0.7, 0.0, 0.3}) {
        const Vec2d end(x, y);
        Vec3d q;
        const double reach = as.footprints[0].nearest(end, q);
        const Vec2d dir = q.head<2>() - end;
        const double yaw = (reach > 0 ? std::atan2(dir.y(), dir.x()) : 0.0) + dyaw;
        const CandidateCheck s = check_candidate(as, 0, pc, yaw, end, opt, false);
        const CandidateCheck c = check_candidate(as, 0, pc, yaw, end, opt, true);
        ASSERT_EQ(s.valid, c.valid) << x << " " << y << " " << dyaw;
        // Part culling is exact: the same counts and depths without it.
        const CandidateCheck u = check_candidate(as, 0, pc, yaw, end, no_cull, true);
        EXPECT_EQ(u.valid, c.valid);
        EXPECT_EQ(u.diagnostics.inside_fraction, c.diagnostics.inside_fraction);
        EXPECT_EQ(u.diagnostics.max_penetration, c.diagnostics.max_penetration);
        EXPECT_EQ(check_candidate(as, 0, pc, yaw, end, no_cull, false).valid, s.valid);
        // The staged reason is of the same stage group as the complete check's first one.
        if (!s.valid) {
          auto group = [](Rejection r) {
            return r == Rejection::subset_inside ? int(Rejection::subset_depth)
                   : r == Rejection::inside      ? int(Rejection::depth)
                                                 : int(r);
          };
          EXPECT_EQ(group(s.reason), group(c.reason)) << x << " " << y << " " << dyaw;
          ++reasons[int(s.reason)];
        }
        valid += s.valid;
        ++n;
      }
  EXPECT_GT(valid, 0);
  EXPECT_GT(reasons[int(Rejection::reach)], 0);
  EXPECT_GT(reasons[int(Rejection::facing)], 0);
  EXPECT_GT(reasons[int(Rejection::path)], 0);
}

static void none_where_the_walk_does_not_fit() {
  // A 0.9 m x 0.9 m room: a 1.2 m walk fits in no direction (diagonal 1.27 m minus
  // clearances).
  Scene s;
  s.id = "closet";
  add_floor(s, 0.9, 0.9, 0.15);
  add_walls(s, 0.9, 0.9, 2.4);
  add_box(s, {0.35, 0.35, 0}, {0.55, 0.55, 0.8}, nyu40::table);
  const SceneData d = make_scene_data(std::move(s));
  ASSERT_EQ(d.receptacles.size(), 1u);
  AlignmentOptions opt;
  const AlignmentScene as = prepare_scene(d.scene, d.fields, d.receptacles, opt);
  const PairAlignment pa = align_clip(as, 0, the_clip(), opt);
  EXPECT_TRUE(pa.alignments.empty());
  EXPECT_EQ(pa.stats.accepted, 0);
  EXPECT_GT(pa.stats.evaluated, 0);
  EXPECT_EQ(pa.stats.rejected[int(Rejection::path)], pa.stats.evaluated);
  EXPECT_EQ(pa.stats.refined, 0);  // no collision-stage near misses to refine around
}

static void none_when_low_clutter_covers_the_floor() {
  // 6 cm boxes everywhere but under the table: the pelvis path is free (below ankle height),
  // the feet are not.
  const SceneData d = make_scene_data(room(true));
  ASSERT_EQ(d.receptacles.size(), 1u);
  AlignmentOptions opt;
  opt.max_candidates = 300;
  opt.refine_seeds = 4;
  const AlignmentScene as = prepare_scene(d.scene, d.fields, d.receptacles, opt);
  const PairAlignment pa = align_clip(as, 0, the_clip(), opt);
  EXPECT_TRUE(pa.alignments.empty());
  const auto& r = pa.stats.rejected;
  EXPECT_GT(pa.stats.evaluated, 0);
  EXPECT_GT(r[int(Rejection::subset_depth)] + r[int(Rejection::subset_inside)], 0);
  EXPECT_GT(r[int(Rejection::path)], 0);  // walls, table, obstacle
  EXPECT_EQ(r[int(Rejection::floor)], 0);
  EXPECT_EQ(r[int(Rejection::path)] + r[int(Rejection::subset_depth)] +
                r[int(Rejection::subset_inside)] + r[int(Rejection::depth)] +
                r[int(Rejection::inside)],
            pa.stats.evaluated);
  EXPECT_GT(pa.stats.refined, 0);  // collision near misses are refined around
}

static void same_result_at_one_and_two_threads_and_deterministic() {
  const SceneData& d = the_room();
  AlignmentOptions opt;
  opt.seed = 11;
  opt.chunk_size = 8;
  opt.max_per_receptacle = 4;
  const AlignmentScene as = prepare_scene(d.scene, d.fields, d.receptacles, opt);
  const PreparedClip other =
      prepare_clip(the_body().model, the_body().groups, straight_clip(0.8, "test/short"), 1, opt);
  const std::vector<PreparedClip> clips = {the_clip(), other};
  opt.threads = 1;
  const SceneAlignment a = align_scene(as, clips, opt);
  opt.threads = 2;
  const SceneAlignment b = align_scene(as, clips, opt);
  opt.chunk_size = 64;  // the chunk size does not change the result either
  const SceneAlignment c = align_scene(as, clips, opt);
  ASSERT_FALSE(a.alignments.empty());
  EXPECT_LE(a.alignments.size(), 4u);
  expect_same(a, b);
  expect_same(a, c);
  ASSERT_EQ(a.pairs.size(), 2u);
  // Another seed: another candidate order (almost surely other first candidates).
  opt.seed = 12;
  const SceneAlignment e = align_scene(as, clips, opt);
  ASSERT_FALSE(e.alignments.empty());
  bool differ = false;
  for (std::size_t k = 0; k < std::min(a.alignments.size(), e.alignments.size()); ++k)
    differ = differ || a.alignments[k].yaw != e.alignments[k].yaw ||
             a.alignments[k].translation != e.alignments[k].translation;
  EXPECT_TRUE(differ);
}

TEST(Alignment, StatsDescription) {
  AlignmentStats st;
  st.evaluated = 120;
  st.accepted = 12;
  st.kept = 3;
  st.rejected[int(Rejection::path)] = 80;
  st.rejected[int(Rejection::subset_depth)] = 28;
  EXPECT_EQ(describe(st),
            "evaluated 120, accepted 12 (10.0 %), kept 3; rejected: path 80, subset_depth 28");
  EXPECT_EQ(describe(AlignmentStats{}), "evaluated 0, accepted 0 (0.0 %), kept 0; rejected: none");
  AlignmentStats sum = st;
  sum.add(st);
  EXPECT_EQ(sum.rejected[int(Rejection::path)], 160);
  EXPECT_DOUBLE_EQ(sum.acceptance_rate(), 0.1);
  for (int k = 0; k < kNumRejections; ++k) EXPECT_NE(rejection_name(Rejection(k)), "unknown");
}

TEST(Alignment, OptionsAreValidated) {
  AlignmentOptions o;
  EXPECT_NO_THROW(validate(o));
  auto bad = [](auto change) {
    AlignmentOptions x;
    change(x);
    EXPECT_THROW(validate(x), ConfigError);
  };
  bad([](AlignmentOptions& x) { x.min_reach = -0.1; });
  bad([](AlignmentOptions& x) { x.max_reach = 0.05; });
  bad([](AlignmentOptions& x) { x.max_inside_fraction = 0; });
  bad([](AlignmentOptions& x) { x.grid_spacing = 0; });
  bad([](AlignmentOptions& x) { x.max_alignments = 20; });
  bad([](AlignmentOptions& x) { x.chunk_size = -1; });
  // The alignment needs the SDF.
  const SceneData& d = the_room();
  scene::CollisionFields no_sdf;
  no_sdf.occupancy = d.fields.occupancy;
  EXPECT_THROW(prepare_scene(d.scene, no_sdf, d.receptacles, o), Error);
}

// A default procedural room (warped floor, refined): every kept alignment of a procedural
// walk checked with generic code (voxel columns, floor vertices, receptacle triangles).
static void procedural_room_alignments_pass_generic_checks() {
  Scene sc = scene::build_scene(scene::make_room_spec(scene::ProceduralOptions{}, 1, 0));
  scene::refine_floor(sc, scene::FloorRefineOptions{});
  const SceneData d = make_scene_data(std::move(sc));
  ASSERT_FALSE(d.receptacles.empty());
  GaitOptions g;
  g.duration = 1.5;
  const PreparedClip pc =
      prepare_clip(the_body().model, the_body().groups, make_walk(the_body().model, g), 0);
  AlignmentOptions opt;
  opt.max_alignments = 2;
  const AlignmentScene as = prepare_scene(d.scene, d.fields, d.receptacles, opt);
  const geometry::VoxelGrid& occ = d.fields.occupancy;
  std::vector<Vec2d> floor_xy;
  for (std::size_t v = 0; v < d.scene.num_vertices(); ++v)
    if (scene::is_floor(d.scene.labels[v]))
      floor_xy.push_back(d.scene.mesh.vertices[v].head<2>().cast<double>());
  int found = 0;
  for (int r = 0; r < int(d.receptacles.size()) && found < 2; ++r) {
    const PairAlignment pa = align_clip(as, r, pc, opt);
    for (const Alignment& al : pa.alignments) {
      ++found;
      const body::BodyModel& model = the_body().model;
      for (int f = 0; f < al.moved.num_frames(); ++f) {
        const body::BodyPose pose = frame_pose(al.moved, f);
        const body::RowMatX3d v = body::pose_vertices(model, pose);
        int inside = 0;
        double depth = 0, sole = 1e9;
        for (int k = 0; k < v.rows(); ++k)
          if (occ.occupied(Vec3f(v.row(k).transpose().cast<float>()))) {
            ++inside;
            depth = std::max(depth, -d.fields.sdf.value(v.row(k).transpose()));
          }
        for (int s = 0; s < 2; ++s)
          for (auto k : the_body().groups.soles[s]) sole = std::min(sole, v(k, 2));
        EXPECT_LT(double(inside) / v.rows(), opt.max_inside_fraction + 1.0 / v.rows());
        EXPECT_LE(depth, opt.max_penetration + 1e-4);
        // The refined floor is within ~1 cm of z = 0; the search uses its measured heights.
        EXPECT_LE(std::abs(sole), opt.max_sole_deviation + 0.01) << "frame " << f;
        // The feet rest on the floor surface (the plane's z = 0 sank them by up to ~1 cm).
        double on = 1e9;
        for (int s = 0; s < 2; ++s)
          for (auto k : the_body().groups.soles[s])
            on = std::min(on, v(k, 2) - d.fields.floor_surface.height(v(k, 0), v(k, 1)));
        EXPECT_GE(on, -1e-6) << "frame " << f;
        EXPECT_LE(on, opt.max_floor_step) << "frame " << f;
        // Pelvis: no occupied voxel in its column between 0.1 and 1.8 m, floor nearby.
        const Vec3d pelvis = body::pose_joints(model, pose)[0];
        const Vec3i c = occ.voxel_of(pelvis.cast<float>());
        ASSERT_TRUE(occ.in_grid(c.x(), c.y(), 0));
        for (int k = 0; k < occ.nz(); ++k) {
          const double z0 = occ.origin().z() + k * occ.voxel_size();
          if (z0 + occ.voxel_size() < 0.1 || z0 > 1.8) continue;
          EXPECT_FALSE(occ.occupied(c.x(), c.y(), k)) << "frame " << f << " z " << z0;
        }
        double dfloor = 1e9;
        for (const Vec2d& q : floor_xy) dfloor = std::min(dfloor, (q - pelvis.head<2>()).norm());
        EXPECT_LT(dfloor, 0.1) << "frame " << f;
        if (f == al.moved.num_frames() - 1) {
          // Reach against the receptacle's triangles, one by one.
          double reach = 1e9;
          for (std::uint32_t face : d.receptacles[std::size_t(r)].faces) {
            const auto& F = d.scene.mesh.faces[face];
            Vec3d w;
            const Vec2d q = closest_point_triangle_2d(
                pelvis.head<2>(), d.scene.mesh.vertices[F[0]].head<2>().cast<double>(),
                d.scene.mesh.vertices[F[1]].head<2>().cast<double>(),
                d.scene.mesh.vertices[F[2]].head<2>().cast<double>(), w);
            reach = std::min(reach, (q - pelvis.head<2>()).norm());
          }
          EXPECT_NEAR(reach, al.reach, 1e-6);
          EXPECT_GE(reach, opt.min_reach - 1e-9);
          EXPECT_LE(reach, opt.max_reach + 1e-9);
          const Vec2d fwd = forward_direction(al.moved.frames.back());
          const Vec2d dir = (al.target.head<2>() - pelvis.head<2>()).normalized();
          EXPECT_LE(std::acos(std::clamp(fwd.dot(dir), -1.0, 1.0)), opt.max_facing_error + 1e-6);
        }
      }
    }
  }
  EXPECT_GT(found, 0);
}

// A floor-labelled slab 12 mm high over x < 2 (a rug, or a scan's floor clutter): within
// max_sole_deviation of the plane, so the rigid placement on z = 0 accepted walks with both
// feet 12 mm inside it. Now walks on either level rest on it (both feet of the sliding rest pose
// planted, within max_floor_step above the surface, none below), and walks across the step
// (one foot up, one down) are rejected by the floor stage.
static void stepped_floor_walks_rest_on_the_surface() {
  Scene s = room();
  s.id = "test_room_stepped";
  add_box(s, {0.0, 0.0, 0.0}, {2.0, kRoomY, 0.012}, nyu40::floor);
  SceneData d = make_scene_data(std::move(s));
  AlignmentOptions opt;
  opt.max_alignments = 6;
  opt.min_separation = 0.1;
  const geometry::HeightMap& h = d.fields.floor_surface;
  {
    // The old placement on the plane (the ablation): accepted walks sink into the slab.
    d.fields.floor_placement = false;
    const AlignmentScene plane = prepare_scene(d.scene, d.fields, d.receptacles, opt);
    const PairAlignment pp = align_clip(plane, 0, the_clip(), opt);
    double deepest = 0;
    for (const Alignment& al : pp.alignments) {
      const body::RowMatX3d v = body::pose_vertices(the_body().model, frame_pose(al.moved, 0));
      for (int side = 0; side < 2; ++side)
        for (auto k : the_body().groups.soles[side])
          deepest = std::max(deepest, h.height(v(k, 0), v(k, 1)) - v(k, 2));
    }
    EXPECT_GT(deepest, 0.011);
    EXPECT_EQ(pp.stats.rejected[int(Rejection::floor)], 0);
    d.fields.floor_placement = true;
  }
  const AlignmentScene as = prepare_scene(d.scene, d.fields, d.receptacles, opt);
  const PairAlignment pa = align_clip(as, 0, the_clip(), opt);
  ASSERT_FALSE(pa.alignments.empty());
  EXPECT_GT(pa.stats.rejected[int(Rejection::floor)], 0);
  ASSERT_FALSE(h.empty());
  EXPECT_NEAR(h.height(1.0, 1.0), 0.012, 1e-6);
  EXPECT_NEAR(h.height(3.0, 1.0), 0.0, 1e-6);
  int lifted = 0;
  for (const Alignment& al : pa.alignments) {
    ASSERT_EQ(al.floor_offset.size(), std::size_t(al.moved.num_frames()));
    for (int f = 0; f < al.moved.num_frames(); ++f) {
      const body::RowMatX3d v = body::pose_vertices(the_body().model, frame_pose(al.moved, f));
      for (int side = 0; side < 2; ++side) {
        double gap = 1e9;
        for (auto k : the_body().groups.soles[side])
          gap = std::min(gap, v(k, 2) - h.height(v(k, 0), v(k, 1)));
        EXPECT_GE(gap, -1e-6) << "frame " << f << " side " << side;
        EXPECT_LE(gap, opt.max_floor_step) << "frame " << f << " side " << side;
      }
      lifted += al.floor_offset[std::size_t(f)] > 0.011 ? 1 : 0;
    }
  }
  EXPECT_GT(lifted, 0);  // some walks rest on the slab
}

// The smoothing of the floor correction: between the raw value and raw + slack, the moving mean
// where that lies in between, unchanged with w = 0.
TEST(Alignment, FloorOffsetSmoothing) {
  std::vector<double> raw;
  for (int f = 0; f < 40; ++f) raw.push_back(f < 20 ? 0.0 : 0.006);  // a 6 mm step up
  raw[5] = -0.002;
  const double slack = 0.0025;
  const std::vector<double> out = smooth_floor_offsets(raw, 3, slack);
  ASSERT_EQ(out.size(), raw.size());
  for (int f = 0; f < 40; ++f) {
    EXPECT_GE(out[std::size_t(f)], raw[std::size_t(f)]);
    EXPECT_LE(out[std::size_t(f)], raw[std::size_t(f)] + slack + 1e-15);
    double mean = 0;
    int n = 0;
    for (int g = std::max(0, f - 3); g <= std::min(39, f + 3); ++g, ++n)
      mean += raw[std::size_t(g)];
    mean /= n;
    const double want = std::min(std::max(mean, raw[std::size_t(f)]), raw[std::size_t(f)] + slack);
    EXPECT_NEAR(out[std::size_t(f)], want, 1e-15) << f;
  }
  EXPECT_NEAR(out[19], 0.0025, 1e-15);         // before the step: lifted by the slack only
  EXPECT_NEAR(out[18], 2 * 0.006 / 7, 1e-15);  // the mean, below the slack
  EXPECT_NEAR(out[22], 0.006, 1e-15);          // after it: the raw value (mean is lower)
  EXPECT_EQ(smooth_floor_offsets(raw, 0, slack), raw);
  EXPECT_TRUE(smooth_floor_offsets({}, 3, slack).empty());
}

// The checks sharing the built-in body are grouped in two tests: ctest runs every test in its
// own process, and building the body takes ~2.5 s.
TEST(Alignment, ClipPreparationSearchAndDeterminism) {
  {
    SCOPED_TRACE("prepared clip");
    prepared_clip_is_the_posed_clip();
  }
  {
    SCOPED_TRACE("transform");
    transform_moves_the_posed_vertices();
  }
  {
    SCOPED_TRACE("accepted alignments, test clip");
    accepted_alignments_pass_an_independent_check();
  }
  {
    SCOPED_TRACE("accepted alignments, procedural walk");
    procedural_walk_passes_an_independent_check();
  }
  {
    SCOPED_TRACE("procedural room");
    procedural_room_alignments_pass_generic_checks();
  }
  {
    SCOPED_TRACE("stepped floor");
    stepped_floor_walks_rest_on_the_surface();
  }
  {
    SCOPED_TRACE("staged vs complete checks");
    staged_checks_agree_with_complete_checks();
  }
  {
    SCOPED_TRACE("threads and determinism");
    same_result_at_one_and_two_threads_and_deterministic();
  }
}

TEST(Alignment, NoAlignmentWhereNoneIsPossible) {
  {
    SCOPED_TRACE("closet");
    none_where_the_walk_does_not_fit();
  }
  {
    SCOPED_TRACE("low clutter");
    none_when_low_clutter_covers_the_floor();
  }
}
