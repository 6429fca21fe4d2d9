// Receptacle extraction on hand-built scenes: a table, shelves, a cabinet with a plinth,
// tilted, small, too low / too high and non-receptacle surfaces, with and without instances.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/scene/receptacles.hpp"

using namespace mogras;
using namespace mogras::scene;

namespace {

/// Appends box [lo, hi] (12 triangles, counter-clockwise seen from outside), rotated by `rot`
/// about its centre, with one label and instance on all its (unshared) vertices.
void add_box(Scene& s, const Vec3d& lo, const Vec3d& hi, Label label, int instance,
             const Mat3d& rot = Mat3d::Identity()) {
  const auto base = static_cast<std::uint32_t>(s.mesh.vertices.size());
  const Vec3d centre = 0.5 * (lo + hi);
  for (int i = 0; i < 8; ++i) {
    const Vec3d p(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
    s.mesh.vertices.push_back((centre + rot * (p - centre)).cast<float>());
    s.labels.push_back(label);
    s.instance.push_back(instance);
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    s.mesh.faces.push_back({base + q[0], base + q[1], base + q[2]});
    s.mesh.faces.push_back({base + q[0], base + q[2], base + q[3]});
  }
}

int add_instance(Scene& s, Label l) {
  Instance in;
  in.id = static_cast<int>(s.instances.size());
  in.nyu40 = l;
  s.instances.push_back(in);
  return in.id;
}

Mat3d tilt_x(double a) {
  return Eigen::AngleAxisd(a, Vec3d::UnitX()).toRotationMatrix();
}

struct Expect {
  int instance;
  Label label;
  double height, area;
};

/// The furnished test room; `expected` gets the receptacles in output order.
Scene furnished_room(std::vector<Expect>& expected) {
  Scene s;
  s.id = "hand_built";
  add_box(s, {-1, -1, -0.02}, {8, 3, 0}, nyu40::floor, -1);  // the floor: not a receptacle

  const int table = add_instance(s, nyu40::table);  // top slab 1.2 x 0.8 at 0.75 m, 4 legs
  add_box(s, {0, 0, 0.72}, {1.2, 0.8, 0.75}, nyu40::table, table);
  for (double x : {0.0, 1.15})
    for (double y : {0.0, 0.75})
      add_box(s, {x, y, 0}, {x + 0.05, y + 0.05, 0.72}, nyu40::table, table);  // tops too small
  expected.push_back({table, nyu40::table, 0.75, 0.96});

  const int shelf = add_instance(s, nyu40::shelves);  // side panels and 3 boards
  add_box(s, {3.0, 0, 0}, {3.02, 0.3, 1.2}, nyu40::shelves, shelf);
  add_box(s, {3.78, 0, 0}, {3.8, 0.3, 1.2}, nyu40::shelves, shelf);
  for (double z : {0.3, 0.7, 1.1}) {
    add_box(s, {3.02, 0, z - 0.02}, {3.78, 0.3, z}, nyu40::shelves, shelf);
    expected.push_back({shelf, nyu40::shelves, z, 0.76 * 0.3});
  }

  const int cabinet = add_instance(s, nyu40::cabinet);  // body 0.9 m high and a 0.4 m plinth
  add_box(s, {5, 0, 0}, {5.8, 0.5, 0.9}, nyu40::cabinet, cabinet);
  add_box(s, {5.8, 0, 0}, {6.2, 0.5, 0.4}, nyu40::cabinet, cabinet);  // welded to the body
  expected.push_back({cabinet, nyu40::cabinet, 0.9, 0.8 * 0.5});

  const int desk = add_instance(s, nyu40::desk);  // tilted 0.3 rad > max_tilt: rejected
  add_box(s, {0, 2, 0.70}, {1.0, 2.6, 0.72}, nyu40::desk, desk, tilt_x(0.3));

  const int counter = add_instance(s, nyu40::counter);  // tilted 0.1 rad: accepted
  add_box(s, {2, 2, 0.88}, {3.0, 2.6, 0.9}, nyu40::counter, counter, tilt_x(0.1));
  // Its top face's centre is the box centre moved up by 0.01 m along the tilted normal.
  expected.push_back({counter, nyu40::counter, 0.89 + 0.01 * std::cos(0.1), 0.6});

  const int nightstand = add_instance(s, nyu40::nightstand);  // 0.15 x 0.2 = 0.03 m^2: small
  add_box(s, {4, 2, 0}, {4.15, 2.2, 0.5}, nyu40::nightstand, nightstand);

  const int coffee = add_instance(s, nyu40::table);  // top at 0.15 m: below min_height
  add_box(s, {5, 2, 0}, {5.8, 2.5, 0.15}, nyu40::table, coffee);

  const int chair = add_instance(s, nyu40::chair);  // seat at 0.45 m: not a receptacle label
  add_box(s, {6.5, 2, 0}, {6.95, 2.45, 0.45}, nyu40::chair, chair);

  const int tall = add_instance(s, nyu40::shelves);  // boards at 1.5 m and 2.2 m (too high)
  add_box(s, {7, 0, 1.48}, {7.6, 0.4, 1.5}, nyu40::shelves, tall);
  add_box(s, {7, 0, 2.18}, {7.6, 0.4, 2.2}, nyu40::shelves, tall);
  expected.push_back({tall, nyu40::shelves, 1.5, 0.24});
  return s;
}

void expect_matches(const std::vector<Receptacle>& got, const std::vector<Expect>& want,
                    bool with_instances) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(got[i].instance, with_instances ? want[i].instance : -1);
    EXPECT_EQ(got[i].label, want[i].label);
    EXPECT_NEAR(got[i].height, want[i].height, 1e-5);
    EXPECT_NEAR(got[i].area, want[i].area, 1e-5);
    EXPECT_NEAR(got[i].centroid.z(), got[i].height, 1e-12);
    EXPECT_TRUE(std::is_sorted(got[i].faces.begin(), got[i].faces.end()));
    EXPECT_EQ(got[i].faces.size(), 2u);  // each top is one box face: two triangles
  }
}

}  // namespace

TEST(Receptacles, FurnishedRoomWithInstances) {
  std::vector<Expect> want;
  const Scene s = furnished_room(want);
  const auto got = extract_receptacles(s, ReceptacleOptions{});
  expect_matches(got, want, true);
  ASSERT_FALSE(got.empty());
  const Receptacle& top = got.front();  // the table top: bounds and centroid
  EXPECT_NEAR((top.bounds.lo - Vec3d(0, 0, 0.75)).norm(), 0, 1e-6);
  EXPECT_NEAR((top.bounds.hi - Vec3d(1.2, 0.8, 0.75)).norm(), 0, 1e-6);
  EXPECT_NEAR((top.centroid - Vec3d(0.6, 0.4, 0.75)).norm(), 0, 1e-6);
  // The patch as its own mesh: same area, only the vertices it uses.
  const auto pm = receptacle_mesh(s, top);
  EXPECT_EQ(pm.num_faces(), 2u);
  EXPECT_EQ(pm.num_vertices(), 4u);
  EXPECT_NEAR(geometry::surface_area(pm), top.area, 1e-9);
}

TEST(Receptacles, OptionsChangeTheAnswer) {
  std::vector<Expect> want;
  const Scene s = furnished_room(want);
  ReceptacleOptions o;
  o.max_tilt = 0.35;  // now the desk counts; with min_area 0.0 the small tops too
  o.min_area = 0.0;
  o.height_tolerance = 0.1;   // the desk top's two triangles differ by 0.06 m in height
  o.top_only_labels.clear();  // and the cabinet plinth
  o.labels.push_back(nyu40::chair);
  const auto got = extract_receptacles(s, o);
  int desk = 0, nightstand = 0, chair = 0, cabinet = 0, leg_tops = 0;
  for (const auto& r : got) {
    if (r.label == nyu40::desk) {
      EXPECT_NEAR(r.area, 0.6, 1e-6);
    }
    desk += r.label == nyu40::desk;
    nightstand += r.label == nyu40::nightstand;
    chair += r.label == nyu40::chair;
    cabinet += r.label == nyu40::cabinet;
    leg_tops += r.label == nyu40::table && std::abs(r.height - 0.72) < 1e-6;
  }
  EXPECT_EQ(desk, 1);
  EXPECT_EQ(nightstand, 1);
  EXPECT_EQ(chair, 1);
  EXPECT_EQ(cabinet, 2);   // plinth 0.4 m and top 0.9 m, in height order
  EXPECT_EQ(leg_tops, 4);  // 0.05 x 0.05 m leg tops at 0.72 m
  // Shelf side-panel tops (0.02 x 0.3 at 1.2 m) too.
  int panel_tops = 0;
  for (const auto& r : got)
    panel_tops += r.label == nyu40::shelves && std::abs(r.area - 0.006) < 1e-6;
  EXPECT_EQ(panel_tops, 2);
  // Within one instance, ascending height.
  for (std::size_t i = 1; i < got.size(); ++i) {
    if (got[i].instance == got[i - 1].instance) {
      EXPECT_GE(got[i].height, got[i - 1].height);
    } else {
      EXPECT_GT(got[i].instance, got[i - 1].instance);
    }
  }
  // With the default 0.03 m band the tilted desk top splits into its two triangles.
  o.height_tolerance = 0.03;
  int desk_patches = 0;
  double desk_area = 0;
  for (const auto& r : extract_receptacles(s, o))
    if (r.label == nyu40::desk) {
      ++desk_patches;
      desk_area += r.area;
    }
  EXPECT_EQ(desk_patches, 2);
  EXPECT_NEAR(desk_area, 0.6, 1e-6);
}

TEST(Receptacles, LabelConnectivityWithoutInstances) {
  std::vector<Expect> want;
  Scene s = furnished_room(want);
  s.instance.clear();
  s.instances.clear();
  // Label objects are built in the same order as the instances above, and the cabinet plinth
  // is welded to the cabinet body (bit-identical corner coordinates), so the result is the
  // same apart from the instance field.
  expect_matches(extract_receptacles(s, ReceptacleOptions{}), want, false);

  // An unwelded plinth is a cabinet of its own, whose top counts.
  Scene t = s;
  add_box(t, {5.8, 0.6, 0}, {6.2, 1.0, 0.4}, nyu40::cabinet, -1);
  t.instance.clear();
  const auto got = extract_receptacles(t, ReceptacleOptions{});
  ASSERT_EQ(got.size(), want.size() + 1);
  EXPECT_NEAR(got.back().height, 0.4, 1e-6);
  EXPECT_NEAR(got.back().area, 0.16, 1e-6);
}

TEST(Receptacles, VerticesWithAnotherLabelAreExcluded) {
  std::vector<Expect> want;
  Scene s = furnished_room(want);
  // Table top slab: vertices 8..15 (after the floor); its top quad is (12,13,15),(12,15,14).
  // Relabel vertex 13 (used by one of the two top triangles only).
  s.labels[13] = nyu40::otherprop;
  const auto got = extract_receptacles(s, ReceptacleOptions{});
  ASSERT_EQ(got.size(), want.size());
  EXPECT_EQ(got[0].faces.size(), 1u);
  EXPECT_NEAR(got[0].area, 0.48, 1e-6);
}

TEST(Receptacles, SlopedSurfaceSplitsByHeight) {
  // A welded strip 2 m long rising 0.15 rad (within max_tilt): 10 quads, 20 triangles.
  Scene s;
  const int n = 10;
  const double slope = std::tan(0.15);
  for (int i = 0; i <= n; ++i)
    for (double y : {0.0, 0.6}) {
      const double x = 0.2 * i;
      s.mesh.vertices.emplace_back(float(x), float(y), float(0.5 + slope * x));
      s.labels.push_back(nyu40::counter);
    }
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t a = 2 * i, b = 2 * i + 2, c = 2 * i + 3, d = 2 * i + 1;
    s.mesh.faces.push_back({a, b, c});
    s.mesh.faces.push_back({a, c, d});
  }
  const double total = geometry::surface_area(s.mesh);
  ReceptacleOptions o;
  o.min_area = 0;
  const auto split = extract_receptacles(s, o);
  EXPECT_GE(split.size(), 5u);  // 0.3 m rise, patches spanning at most 2 x 0.03 m
  double sum = 0;
  std::size_t faces = 0;
  for (std::size_t i = 0; i < split.size(); ++i) {
    sum += split[i].area;
    faces += split[i].faces.size();
    double lo = 1e9, hi = -1e9;
    for (auto f : split[i].faces) {
      double z = 0;
      for (auto v : s.mesh.faces[f]) z += s.mesh.vertices[v].z() / 3.0;
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
    EXPECT_LE(hi - lo, 2 * o.height_tolerance + 1e-9);
    if (i > 0) {
      EXPECT_GT(split[i].height, split[i - 1].height);
    }
  }
  EXPECT_EQ(faces, s.mesh.faces.size());  // every face in exactly one patch
  EXPECT_NEAR(sum, total, 1e-9);
  o.height_tolerance = 1.0;  // one patch
  const auto one = extract_receptacles(s, o);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0].area, total, 1e-9);
  EXPECT_NEAR(one[0].height, 0.5 + slope * 1.0, 1e-6);
}

TEST(Receptacles, RejectsBadInputAndOptions) {
  std::vector<Expect> want;
  const Scene good = furnished_room(want);
  Scene s = good;
  s.labels.pop_back();
  EXPECT_THROW(extract_receptacles(s, {}), InputError);
  s = good;
  s.instance[5] = 99;
  EXPECT_THROW(extract_receptacles(s, {}), InputError);
  s = good;
  s.instance.pop_back();
  EXPECT_THROW(extract_receptacles(s, {}), InputError);
  ReceptacleOptions o;
  o.max_tilt = 2.0;
  EXPECT_THROW(extract_receptacles(good, o), ConfigError);
  o = {};
  o.min_height = 3.0;
  EXPECT_THROW(extract_receptacles(good, o), ConfigError);
  o = {};
  o.min_area = -1;
  EXPECT_THROW(extract_receptacles(good, o), ConfigError);
  // An empty scene has no receptacles.
  EXPECT_TRUE(extract_receptacles(Scene{}, {}).empty());
}

TEST(Receptacles, ValidatorBoundsAreExact) {
  ReceptacleOptions o;
  EXPECT_NO_THROW(validate(o));
  o.max_tilt = 0;
  EXPECT_NO_THROW(validate(o));
  o.max_tilt = std::nextafter(kPi / 2, 0.0);
  EXPECT_NO_THROW(validate(o));
  o.max_tilt = kPi / 2;
  EXPECT_THROW(validate(o), ConfigError);
  o = {};
  o.min_height = o.max_height;
  EXPECT_NO_THROW(validate(o));
  o.min_height = std::nextafter(o.max_height, 10.0);
  try {
    validate(o);
    ADD_FAILURE() << "min_height > max_height accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("receptacles option min_height = "), std::string::npos)
        << e.what();
  }
  o = {};
  o.height_tolerance = -0.01;
  EXPECT_THROW(validate(o), ConfigError);
  o = {};
  o.min_area = 0;
  EXPECT_NO_THROW(validate(o));
}
