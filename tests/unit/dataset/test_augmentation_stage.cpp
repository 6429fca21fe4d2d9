// The augmentation stage on a constructed approach (a floor, a table, the built-in body, a
// procedural walk aligned to the table, a can placed on it and its grasp, chained as the
// approach stage chains them): the row's references and offsets as given, the ball's centre
// and the grasp pelvis recomputed independently (make_grasp_object, forward kinematics), every
// kept point checked by brute force against the scene's occupancy (every occupied voxel
// against the standing-room cuboid), the band, the receptacle's footprint and the facing yaw;
// the stream keyed by the grasp row; the verifying start pose (heading and pelvis by forward
// kinematics); and the verified grasps (success and failed_limits consistent, counted).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "box_scene.hpp"
#include "builtin_body.hpp"
#include "mogras/body/skeleton.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/dataset/alignment_stage.hpp"
#include "mogras/dataset/augmentation_stage.hpp"
#include "mogras/dataset/grasp_stage.hpp"
#include "mogras/dataset/placement_stage.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/clip.hpp"
#include "mogras/motion/gait.hpp"
#include "mogras/motion/infill.hpp"
#include "mogras/motion/receptacle_footprint.hpp"
#include "mogras/object/placement.hpp"
#include "mogras/object/procedural_objects.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/receptacles.hpp"
#include "table_approach.hpp"

namespace mogras::dataset {
namespace {

using test::add_box;

constexpr std::int32_t kApproach = 3, kGraspRow = 5, kSequenceRow = 4;  // stored as given

struct Fixture : test::TableApproach {
  motion::ReceptacleFootprint footprint;
};

/// A floor, a table 0.8 m x 1 m x 0.75 m and a wall behind it; built once (a few seconds).
const Fixture& fixture() {
  static const Fixture* f = [] {
    auto* x = new Fixture;
    x->scene.id = "augmentation_table";
    add_box(x->scene, Vec3d(-1.5, -2, -0.2), Vec3d(4.5, 2, 0), scene::nyu40::floor);
    add_box(x->scene, Vec3d(2.8, -0.5, 0), Vec3d(3.6, 0.5, 0.75), scene::nyu40::table);
    add_box(x->scene, Vec3d(3.9, -2, 0), Vec3d(4.1, 2, 2.2), scene::nyu40::wall);
    test::build_table_approach(*x);
    x->footprint = motion::make_footprint(x->scene, x->receptacles.at(0));
    return x;
  }();
  return *f;
}

/// A result with an earlier sample's augmentation in it.
SceneResult prefilled() {
  SceneResult r;
  r.augmentations.resize(1);
  r.augmentation_points.resize(7);
  return r;
}

SceneResult run(const motion::AugmentationOptions& o, std::int32_t grasp_row = kGraspRow,
                int threads = 0) {
  const Fixture& f = fixture();
  SceneResult r = prefilled();
  grasp::SynthesisOptions so;  // the defaults
  so.threads = threads;
  augment_sample(f.a, f.row, f.g, f.footprint, f.fields, f.res, o, so, 11, hash_string(f.scene.id),
                 kApproach, grasp_row, kSequenceRow, r);
  return r;
}

Vec3d vec(const std::array<double, 3>& a) {
  return Vec3d(a[0], a[1], a[2]);
}

/// Brute force: does any occupied voxel's open box meet the open box b?
bool brute_occupied(const geometry::VoxelGrid& g, const Box3d& b) {
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        if (!g.occupied(i, j, k)) continue;
        const Vec3d lo = g.origin() + g.voxel_size() * Vec3d(i, j, k);
        const Vec3d hi = g.origin() + g.voxel_size() * Vec3d(i + 1, j + 1, k + 1);
        if ((lo.array() < b.hi.array()).all() && (hi.array() > b.lo.array()).all()) return true;
      }
  return false;
}

void rows_and_points() {
  const Fixture& f = fixture();
  const motion::AugmentationOptions o;
  const SceneResult r = run(o);
  ASSERT_EQ(r.augmentations.size(), 2u);
  const AugmentationRow& ar = r.augmentations[1];
  EXPECT_EQ(ar.approach, kApproach);
  EXPECT_EQ(ar.grasp, kGraspRow);
  EXPECT_EQ(ar.sequence, kSequenceRow);
  EXPECT_EQ(ar.first_point, 7);
  EXPECT_EQ(ar.num_points, 10);
  EXPECT_EQ(ar.kept, 10);
  EXPECT_EQ(r.augmentation_points.size(), 17u);
  EXPECT_EQ(ar.verified, 0);
  EXPECT_EQ(ar.sampled, 5000);
  EXPECT_GE(ar.sampled, ar.not_above_receptacle);
  EXPECT_GE(ar.not_above_receptacle, ar.near_floor);
  EXPECT_GE(ar.near_floor, ar.in_band);
  EXPECT_GE(ar.in_band, ar.collision_free);
  EXPECT_GE(ar.collision_free, ar.kept);
  EXPECT_LT(ar.not_above_receptacle, ar.sampled);  // the table is under the ball
  // The ball's centre: the grasp object's centre; the pelvis: the grasp pose's pelvis joint.
  const object::Object& obj = f.res.objects[0];
  const Mat3d R = Eigen::AngleAxisd(f.row.object_yaw, Vec3d::UnitZ()).toRotationMatrix();
  const grasp::GraspObject go =
      grasp::make_grasp_object(obj.mesh, obj.sdf, R, vec(f.row.object_position));
  EXPECT_LT((vec(ar.object_centre) - go.centre).norm(), 1e-12);
  body::Kinematics kin;
  body::forward_kinematics(*f.res.body, body::shape_body(*f.res.body, {}), f.g.pose, kin);
  const Vec3d pelvis = kin.positions[body::kPelvis];
  EXPECT_LT((vec(ar.pelvis) - pelvis).norm(), 1e-9);
  for (int i = 0; i < ar.num_points; ++i) {
    const AugmentationPoint& p = r.augmentation_points[static_cast<std::size_t>(7 + i)];
    const Vec3d x = vec(p.position);
    EXPECT_EQ(p.success, -1);
    EXPECT_EQ(p.failed_limits, -1);
    EXPECT_LE((x - go.centre).norm(), o.radius);
    EXPECT_LE(std::abs(x.z() - pelvis.z()), o.height_band);
    Vec3d target;
    EXPECT_GT(f.footprint.nearest(x.head<2>(), target), 0.0);  // not over the table
    const double h = f.fields.placement_floor().height(x.x(), x.y());
    EXPECT_FALSE(brute_occupied(f.fields.occupancy, motion::standing_cuboid(x, h, o)));
    // Nothing of the table or the wall within the cuboid's half-size in the plane.
    EXPECT_FALSE(x.x() > 2.8 - 0.2 && x.x() < 3.6 + 0.2 && std::abs(x.y()) < 0.5 + 0.2);
    EXPECT_LT(x.x(), 3.9 - 0.2);
    const Vec2d d = (go.centre - x).head<2>();
    EXPECT_NEAR(std::cos(p.yaw) * d.y() - std::sin(p.yaw) * d.x(), 0.0, 1e-9);
    EXPECT_GT(std::cos(p.yaw) * d.x() + std::sin(p.yaw) * d.y(), 0.0);
  }
  // Deterministic, keyed by the grasp row.
  const SceneResult again = run(o);
  const SceneResult other = run(o, kGraspRow + 1);
  for (int i = 0; i < 10; ++i) {
    const auto k = static_cast<std::size_t>(7 + i);
    EXPECT_EQ(again.augmentation_points[k].position, r.augmentation_points[k].position);
    EXPECT_EQ(again.augmentation_points[k].sample, r.augmentation_points[k].sample);
  }
  EXPECT_NE(other.augmentation_points[8].position, r.augmentation_points[8].position);
  EXPECT_GT(r.times.augmentation, 0.0);
}

void start_pose_faces_the_object() {
  const Fixture& f = fixture();
  const body::FullPose start = motion::frame_full_pose(f.a.moved.frames.back());
  const body::ShapedBody shaped = body::shape_body(*f.res.body, {});
  const Vec3d point(1.9, 0.7, 0.93);
  for (const double yaw : {-2.5, -0.3, 0.0, 1.0, 3.1}) {
    const body::FullPose s = augmented_start_pose(start, shaped.joints[body::kPelvis],
                                                  f.fields.placement_floor(), point, yaw);
    const Vec2d h = motion::pose_heading(s);
    EXPECT_NEAR(std::remainder(std::atan2(h.y(), h.x()) - yaw, 2 * M_PI), 0.0, 1e-9) << yaw;
    body::Kinematics k0, k1;
    body::forward_kinematics(*f.res.body, shaped, start, k0);
    body::forward_kinematics(*f.res.body, shaped, s, k1);
    EXPECT_LT((k1.positions[body::kPelvis].head<2>() - point.head<2>()).norm(), 1e-9);
    // A flat floor: the pelvis keeps its height; the body pose is the walk's.
    EXPECT_NEAR(k1.positions[body::kPelvis].z(), k0.positions[body::kPelvis].z(), 1e-9);
    for (std::size_t j = 1; j < s.rotations.size(); ++j)
      EXPECT_EQ(s.rotations[j], start.rotations[j]);
  }
}

void verified_grasps() {
  motion::AugmentationOptions o;
  o.keep = 2;
  o.verify = true;
  const SceneResult r = run(o);
  const AugmentationRow& ar = r.augmentations[1];
  EXPECT_EQ(ar.verified, 1);
  EXPECT_EQ(ar.num_points, 2);
  int successes = 0;
  for (int i = 0; i < ar.num_points; ++i) {
    const AugmentationPoint& p = r.augmentation_points[static_cast<std::size_t>(7 + i)];
    ASSERT_TRUE(p.success == 0 || p.success == 1);
    EXPECT_GE(p.failed_limits, 0);
    EXPECT_EQ(p.success == 1, p.failed_limits == 0);
    successes += p.success;
  }
  EXPECT_EQ(ar.verified_successes, successes);
  // The same outcome on 1 and 2 threads.
  for (const int threads : {1, 2}) {
    const SceneResult t = run(o, kGraspRow, threads);
    for (int i = 0; i < 2; ++i) {
      const auto k = static_cast<std::size_t>(7 + i);
      EXPECT_EQ(t.augmentation_points[k].success, r.augmentation_points[k].success) << threads;
      EXPECT_EQ(t.augmentation_points[k].failed_limits, r.augmentation_points[k].failed_limits);
    }
  }
  // The same points as unverified (verification does not touch the stream).
  motion::AugmentationOptions plain = o;
  plain.verify = false;
  const SceneResult q = run(plain);
  for (int i = 0; i < 2; ++i)
    EXPECT_EQ(q.augmentation_points[static_cast<std::size_t>(7 + i)].position,
              r.augmentation_points[static_cast<std::size_t>(7 + i)].position);
}

// Each TEST runs in its own process under ctest: the checks sharing the fixture are one TEST.
TEST(AugmentationStage, ConstructedApproach) {
  {
    SCOPED_TRACE("RowsAndPoints");
    rows_and_points();
  }
  {
    SCOPED_TRACE("StartPoseFacesTheObject");
    start_pose_faces_the_object();
  }
  {
    SCOPED_TRACE("VerifiedGrasps");
    verified_grasps();
  }
}

}  // namespace
}  // namespace mogras::dataset
