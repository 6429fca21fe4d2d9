// Per-frame contact labels on posed frames of the built-in body with a placed box (its SDF
// from the object module, exact distances near the surface): the culled labels against the
// reference (every vertex evaluated) and against a brute force over the analytic box distance,
// for frames where the hand touches, penetrates, nearly touches or is far from the box; the
// culling boundary itself (points just outside the grown grid box); floor labels against a
// brute force with the body lowered below z = 0; option checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "builtin_body.hpp"
#include "expect_error.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/eval/frame_contacts.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/object/object.hpp"

using namespace mogras;
using namespace mogras::eval;

namespace {

// Half extents exactly representable in float (the mesh stores floats), so the analytic box
// distance is the exact distance to the mesh.
const Vec3d kHalf(0.0625, 0.046875, 0.03125);

geometry::TriMesh box_mesh(const Vec3d& half) {
  geometry::TriMesh m;
  for (int c = 0; c < 8; ++c)
    m.vertices.push_back(Vec3f(float((c & 1) ? half.x() : -half.x()),
                               float((c & 2) ? half.y() : -half.y()),
                               float((c & 4) ? half.z() : -half.z())));
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f)
    m.faces.push_back(Face{std::uint32_t(t[0]), std::uint32_t(t[1]), std::uint32_t(t[2])});
  return m;
}

double box_sdf(const Vec3d& p, const Vec3d& half) {
  const Vec3d q = p.cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

/// The box as an object (base at z = 0 in its frame), its exact distances, built once.
struct BoxObject {
  object::Object obj = object::make_object(box_mesh(kHalf), "box", "test", "box");
  geometry::MeshPredicates exact{obj.mesh, "box"};
  Vec3d centre = 0.5 * (obj.bounds.lo + obj.bounds.hi);  // object frame

  PlacedObject placed(const Mat3d& R, const Vec3d& t) const {
    PlacedObject o;
    o.sdf = &obj.sdf;
    o.exact = &exact;
    o.exact_band = 0.025;  // > object_band + the grid's error: exact labels
    o.rotation = R;
    o.translation = t;
    return o;
  }
  /// Exact signed distance of a world point.
  double distance(const PlacedObject& o, const Vec3d& w) const {
    return box_sdf(o.rotation.transpose() * (w - o.translation) - centre, kHalf);
  }
};

const BoxObject& box() {
  static const BoxObject* b = new BoxObject;
  return *b;
}

/// The built-in body posed Z-up (+Y up rotated to +Z), raised so its lowest vertex is at
/// z = floor_z; `arm` bends the right shoulder and elbow.
body::RowMatX3d posed_body(double floor_z, double arm) {
  const auto& b = test_support::builtin_body();
  body::BodyPose p;
  p.global_orient = Vec3d(kPi / 2, 0, 0);
  p.body[body::kRightShoulder - 1] = Vec3d(0, 0, arm);
  p.body[body::kRightElbow - 1] = Vec3d(0, -arm, 0);
  body::RowMatX3d v = body::pose_vertices(b.model, p);
  const double lowest = v.col(2).minCoeff();
  v.col(2).array() += floor_z - lowest;
  return v;
}

Vec3d centroid(const body::RowMatX3d& v, const body::VertexList& list) {
  Vec3d c = Vec3d::Zero();
  for (std::uint32_t i : list) c += v.row(i).transpose();
  return c / double(list.size());
}

bool ascending_unique(const std::vector<std::uint32_t>& v) {
  return std::adjacent_find(v.begin(), v.end(), [](auto a, auto b) { return a >= b; }) == v.end();
}

void check_object_labels() {
  const auto& body = test_support::builtin_body();
  const BoxObject& b = box();
  ASSERT_TRUE(object_inside_grid(b.obj.sdf));
  ASSERT_TRUE(b.exact.is_manifold());
  const int right = int(body::Side::right);
  const FrameContactOptions options;

  struct Case {
    const char* name;
    double arm;    // right arm bend
    double above;  // palm centroid height above the box's top face (negative: inside)
    Mat3d R;
    Vec3d far = Vec3d::Zero();  // extra offset of the box
    bool contacts;              // some object contact expected
  };
  const Mat3d yaw = Eigen::AngleAxisd(0.4, Vec3d::UnitZ()).toRotationMatrix();
  const Mat3d tilt = Eigen::AngleAxisd(0.3, Vec3d(1, 0.5, 0).normalized()).toRotationMatrix();
  const std::vector<Case> cases = {
      {"touching", 0.0, 0.006, yaw, Vec3d::Zero(), true},
      {"penetrating", 0.0, -0.012, tilt * yaw, Vec3d::Zero(), true},
      {"penetrating, arm bent", 0.5, -0.02, tilt, Vec3d::Zero(), true},
      {"near", 0.0, 0.042, yaw, Vec3d::Zero(), false},
      {"far", 0.3, 0.0, tilt, Vec3d(2.5, -1.0, 0.4), false},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const body::RowMatX3d v = posed_body(0.0, c.arm);
    const auto n = std::uint32_t(v.rows());
    const Vec3d palm = centroid(v, body.groups.palm[right]);
    // The box's top face centre (object frame (0, 0, 2 hz) + the centre's xy) under the palm.
    const Vec3d top = c.R * Vec3d(b.centre.x(), b.centre.y(), b.obj.bounds.hi.z());
    const Vec3d t = palm - Vec3d(0, 0, c.above) - top + c.far;
    const PlacedObject o = b.placed(c.R, t);

    const FrameContacts fast = frame_contacts(v, body.groups, &o, options);
    const FrameContacts ref = frame_contacts_reference(v, body.groups, &o, options);
    EXPECT_EQ(fast.object, ref.object);
    EXPECT_EQ(fast.floor, ref.floor);
    EXPECT_TRUE(ascending_unique(fast.object));
    EXPECT_EQ(ref.distance_evaluations, n);
    EXPECT_LT(fast.distance_evaluations, n / 4);  // culling active
    if (c.far.norm() > 0) {
      EXPECT_EQ(fast.distance_evaluations, 0u);
    }

    // Brute force: the analytic distance of every vertex (the exact band covers the labels).
    std::vector<std::uint32_t> expected;
    int inside = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      const double d = b.distance(o, v.row(i).transpose());
      if (d <= options.object_band) expected.push_back(i);
      inside += d < 0 ? 1 : 0;
    }
    EXPECT_EQ(fast.object, expected);
    std::printf("%-22s %5zu contacts, %4d inside, %5u of %u vertices evaluated\n", c.name,
                fast.object.size(), inside, fast.distance_evaluations, n);
    EXPECT_EQ(!expected.empty(), c.contacts) << expected.size() << " contacts";
    if (c.above < 0) {
      EXPECT_GT(inside, 0);
    }
    if (c.contacts) {
      EXPECT_GT(fast.distance_evaluations, fast.object.size());
    }
  }

  // No object: no object contacts, nothing evaluated, the same floor labels.
  const body::RowMatX3d v = posed_body(0.0, 0.0);
  const FrameContacts none = frame_contacts(v, body.groups, nullptr, options);
  EXPECT_TRUE(none.object.empty());
  EXPECT_EQ(none.distance_evaluations, 0u);
  EXPECT_EQ(none.floor, frame_contacts_reference(v, body.groups, nullptr, options).floor);
}

// Points just outside the grid box grown by the band are culled, and the reference finds no
// contact there either, for any band (grid-only and exact distances); points just inside are
// evaluated.
TEST(FrameContacts, CullingBoundaryNeverChangesTheResult) {
  const BoxObject& b = box();
  const geometry::DistanceField& sdf = b.obj.sdf;
  const Vec3d lo = sdf.origin();
  const Vec3d hi = lo + sdf.voxel_size() * Vec3d(sdf.dims()[0], sdf.dims()[1], sdf.dims()[2]);
  const Mat3d R = Eigen::AngleAxisd(1.1, Vec3d(0.2, -1, 0.4).normalized()).toRotationMatrix();
  const Vec3d t(0.7, -0.3, 0.8);
  body::VertexGroups groups;  // no feet: object labels only
  for (double band : {0.0, 0.005, 0.02, 0.2}) {
    for (bool exact : {false, true}) {
      SCOPED_TRACE(testing::Message() << "band " << band << (exact ? " exact" : " grid"));
      PlacedObject o = b.placed(R, t);
      if (!exact) o.exact = nullptr;
      o.exact_band = band + 0.005;
      // Per face of the grown box, points 1 um outside and inside it over a lattice of the
      // face that reaches 1 um beyond its edges (edges and corners outside along two or three
      // axes).
      const double eps = 1e-6;
      const Vec3d glo = lo - Vec3d::Constant(band), ghi = hi + Vec3d::Constant(band);
      std::vector<Vec3d> q;
      for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side)
          for (double u : {-eps, eps, 0.3, 0.7, 1 - eps, 1 + eps})
            for (double w : {-eps, eps, 0.45, 1 - eps, 1 + eps})
              for (double out : {eps, -eps}) {
                Vec3d p;
                const int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
                p[a] = side ? ghi[a] + out : glo[a] - out;
                p[a1] = glo[a1] + (ghi[a1] - glo[a1]) * u;
                p[a2] = glo[a2] + (ghi[a2] - glo[a2]) * w;
                q.push_back(p);
              }
      body::RowMatX3d v(q.size(), 3);
      for (std::size_t i = 0; i < q.size(); ++i) v.row(i) = (R * q[i] + t).transpose();
      FrameContactOptions options;
      options.object_band = band;
      const FrameContacts fast = frame_contacts(v, groups, &o, options);
      const FrameContacts ref = frame_contacts_reference(v, groups, &o, options);
      EXPECT_EQ(fast.object, ref.object);
      EXPECT_TRUE(ref.object.empty());  // nothing within the band out there
      // The inside points (eps < 0) are evaluated, apart from lattice points that lie outside
      // along another axis (on the box's edges and corners).
      const auto in_grown_box = [&](const Vec3d& p) {
        return (p.array() >= glo.array() && p.array() <= ghi.array()).all();
      };
      std::uint32_t interior = 0;
      double nearest = 1e9;  // the smallest distance outside the grown box
      for (const Vec3d& p : q) {
        if (in_grown_box(p))
          ++interior;
        else
          nearest = std::min(nearest, o.signed_distance(R * p + t));
      }
      EXPECT_GT(interior, q.size() / 10);
      EXPECT_LT(interior, q.size() / 3);
      EXPECT_EQ(fast.distance_evaluations, interior);
      // Above the band by at least half a voxel (the grid's outer layer is >= 0).
      EXPECT_GT(nearest, band + 0.5 * sdf.voxel_size() - 1e-9);
    }
  }
}

void check_floor_labels() {
  const auto& body = test_support::builtin_body();
  std::vector<bool> foot(std::size_t(body.model.num_vertices()), false);
  for (int s = 0; s < 2; ++s)
    for (std::uint32_t i : body.groups.feet_lower_legs[s]) foot[i] = true;
  for (double floor_z : {-0.012, 0.0, 0.015}) {
    for (double band : {0.0, 0.02, 0.05}) {
      SCOPED_TRACE(testing::Message() << "lowest vertex at " << floor_z << ", band " << band);
      const body::RowMatX3d v = posed_body(floor_z, 0.2);
      FrameContactOptions options;
      options.floor_band = band;
      const FrameContacts c = frame_contacts(v, body.groups, nullptr, options);
      std::vector<std::uint32_t> expected;
      int below = 0;
      for (std::uint32_t i = 0; i < std::uint32_t(v.rows()); ++i) {
        if (foot[i] && v(i, 2) <= band) expected.push_back(i);
        below += foot[i] && v(i, 2) < 0 ? 1 : 0;
      }
      EXPECT_EQ(c.floor, expected);
      EXPECT_TRUE(ascending_unique(c.floor));
      if (floor_z < 0) {
        EXPECT_GT(below, 0);
      }
      EXPECT_EQ(c.floor.empty(), floor_z > band);
      // Both feet touch once the band reaches 5 mm above the lowest vertex.
      int sides = 0;
      for (int s = 0; s < 2; ++s)
        sides += std::any_of(c.floor.begin(), c.floor.end(), [&](std::uint32_t i) {
          return std::binary_search(body.groups.feet_lower_legs[s].begin(),
                                    body.groups.feet_lower_legs[s].end(), i);
        });
      if (band - floor_z >= 0.005) {
        EXPECT_EQ(sides, 2);
      }
    }
  }
}

// One test for both (the built-in body takes a second or two to build in each test process).
TEST(FrameContacts, PosedBuiltinBodyMatchesReferenceAndBruteForce) {
  {
    SCOPED_TRACE("object labels");
    check_object_labels();
  }
  {
    SCOPED_TRACE("floor labels");
    check_floor_labels();
  }
}

TEST(FrameContacts, ErrorsAndOptions) {
  body::VertexGroups groups;
  groups.feet_lower_legs[1] = {0, 3};
  body::RowMatX3d v = body::RowMatX3d::Zero(3, 3);
  EXPECT_THROW(frame_contacts(v, groups, nullptr), Error);
  EXPECT_THROW(frame_contacts_reference(v, groups, nullptr), Error);
  groups.feet_lower_legs[1] = {0, 2};
  v(2, 2) = 0.03;
  EXPECT_EQ(frame_contacts(v, groups, nullptr).floor, std::vector<std::uint32_t>{0});
  const PlacedObject no_field;
  EXPECT_THROW(frame_contacts(v, groups, &no_field), Error);
  EXPECT_FALSE(object_inside_grid(geometry::DistanceField()));
  // A grid whose outer layer holds a negative value fails the culling precondition.
  std::vector<float> values(27, 1.0f);
  EXPECT_TRUE(object_inside_grid(geometry::DistanceField(Vec3d::Zero(), 0.01, {3, 3, 3}, values)));
  values[13] = -1.0f;  // the centre voxel
  EXPECT_TRUE(object_inside_grid(geometry::DistanceField(Vec3d::Zero(), 0.01, {3, 3, 3}, values)));
  values[12] = -1.0f;  // (0, 1, 1): on the x = 0 face
  EXPECT_FALSE(object_inside_grid(geometry::DistanceField(Vec3d::Zero(), 0.01, {3, 3, 3}, values)));

  validate(FrameContactOptions{});
  validate(FrameContactOptions{0.0, 0.2});
  validate(FrameContactOptions{0.2, 0.0});
  using test::expect_option_refused;
  expect_option_refused<FrameContactOptions>([](auto& o) { o.object_band = -1e-9; },
                                             "contacts option object_band");
  expect_option_refused<FrameContactOptions>([](auto& o) { o.object_band = 0.2000001; },
                                             "object_band");
  expect_option_refused<FrameContactOptions>([](auto& o) { o.floor_band = std::nan(""); },
                                             "contacts option floor_band");
  expect_option_refused<FrameContactOptions>([](auto& o) { o.floor_band = 0.21; }, "floor_band");
}

}  // namespace
