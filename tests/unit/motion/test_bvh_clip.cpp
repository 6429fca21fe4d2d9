// BVH clips: retargeting onto the body model. A BVH written from known body-model poses (in
// centimetres Y-up and in metres Z-up) must be recovered to < 1 cm with the unit and up axis
// detected; the real CMU walk must give an upright walk at walking speed with the feet on the
// floor; bad options and skeletons give clear errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "expect_error.hpp"
#include "mogras/body/joint_limits.hpp"
#include "mogras/body/skeleton.hpp"
#include "mogras/body/skin.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/rng.hpp"
#include "mogras/geometry/rotation.hpp"
#include "mogras/io/bvh.hpp"
#include "mogras/motion/bvh_clip.hpp"

#include "builtin_body.hpp"
#include "test_paths.hpp"

using namespace mogras;
using namespace mogras::motion;

namespace {

const test_support::BuiltinBody& fixture() {
  return test_support::builtin_body();
}

// Z-up world from the model's canonical Y-up frame: (x, y, z) -> (x, -z, y).
Mat3d y_to_z() {
  Mat3d A;
  A << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return A;
}

// A walking-like sequence of body-model poses within the joint limits.
std::vector<body::FullPose> synthetic_poses(int frames, double fps) {
  Rng rng({11, 3});
  std::vector<body::FullPose> poses;
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps, w = 2 * kPi * t;
    body::FullPose p;
    p.rotations.assign(body::kNumJoints, Vec3d::Zero());
    const Mat3d G = Eigen::AngleAxisd(0.3 + 0.2 * t, Vec3d::UnitZ()).toRotationMatrix() * y_to_z();
    p.rotations[0] = geometry::axis_angle(G);
    p.transl = Vec3d(1.1 * t, 0.2 * t, 0.9 + 0.02 * std::sin(2 * w));
    p.rotations[body::kLeftHip] = Vec3d(-0.5 * std::sin(w), 0.05, 0.08);
    p.rotations[body::kRightHip] = Vec3d(0.5 * std::sin(w), -0.05, -0.08);
    p.rotations[body::kLeftKnee] = Vec3d(0.5 + 0.4 * std::sin(w + 1), 0, 0);
    p.rotations[body::kRightKnee] = Vec3d(0.5 - 0.4 * std::sin(w + 1), 0, 0);
    p.rotations[body::kLeftAnkle] = Vec3d(0.2 * std::sin(w), 0, 0);
    p.rotations[body::kSpine1] = Vec3d(0.1 * std::sin(w), 0.1, 0.02);
    p.rotations[body::kSpine2] = Vec3d(0.05, 0.1 * std::sin(w), 0);
    p.rotations[body::kLeftShoulder] = Vec3d(0, 0.3 * std::sin(w), -1.1);
    p.rotations[body::kRightShoulder] = Vec3d(0, 0.3 * std::sin(w), 1.1);
    p.rotations[body::kLeftElbow] = Vec3d(0, -0.6, 0);
    p.rotations[body::kRightElbow] = Vec3d(0, 0.6, 0);
    p.rotations[body::kNeck] = Vec3d(0.2, 0.1 * std::sin(w), 0);
    for (int k = 1; k <= body::kNumBodyJoints; ++k)
      for (int a = 0; a < 3; ++a)
        p.rotations[static_cast<std::size_t>(k)][a] += rng.uniform(-0.1, 0.1);
    poses.push_back(body::clamp_to_limits(p));
  }
  return poses;
}

// A BVH whose joints are the model's pelvis and 21 body joints (SMPL-X names), in `unit`
// metres per BVH unit, with up axis 'y' (the model's canonical frame) or 'z' (the Z-up world).
io::Bvh bvh_from_poses(const body::BodyModel& model, const std::vector<body::FullPose>& poses,
                       double fps, double unit, char up) {
  const body::ShapedBody shaped = body::shape_body(model, {});
  const auto& parents = body::joint_parents();
  // BVH world = C * Z-up world; BVH rest frame = B * canonical frame.
  const Mat3d A = y_to_z();
  const Mat3d C = up == 'y' ? Mat3d(A.transpose()) : Mat3d::Identity();
  const Mat3d B = up == 'y' ? Mat3d::Identity() : A;
  using io::BvhChannel;
  io::Bvh b;
  b.source = "synthetic.bvh";
  for (int k = 0; k <= body::kNumBodyJoints; ++k) {
    io::BvhJoint j;
    j.name = std::string(body::joint_name(k));
    j.parent = parents[static_cast<std::size_t>(k)];
    j.offset = k == 0 ? Vec3d::Zero()
                      : Vec3d(B *
                              (shaped.joints[static_cast<std::size_t>(k)] -
                               shaped.joints[static_cast<std::size_t>(j.parent)]) /
                              unit);
    if (k == 0)
      j.channels = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition,
                    BvhChannel::kZrotation, BvhChannel::kYrotation, BvhChannel::kXrotation};
    else if (k % 2)
      j.channels = {BvhChannel::kZrotation, BvhChannel::kXrotation, BvhChannel::kYrotation};
    else
      j.channels = {BvhChannel::kXrotation, BvhChannel::kYrotation, BvhChannel::kZrotation};
    j.first_channel = b.num_channels;
    b.num_channels += static_cast<int>(j.channels.size());
    b.joints.push_back(j);
  }
  b.end_sites.push_back({body::kHead, B * Vec3d(0, 0.15, 0) / unit});
  b.frame_time = 1.0 / fps;
  b.num_frames = static_cast<int>(poses.size());
  for (const auto& p : poses) {
    for (int k = 0; k <= body::kNumBodyJoints; ++k) {
      const auto& ch = b.joints[static_cast<std::size_t>(k)].channels;
      const Mat3d R = geometry::rodrigues(p.rotations[static_cast<std::size_t>(k)]);
      Mat3d local;
      if (k == 0) {
        // Root: position of the pelvis, rotation from the rest frame to the BVH world.
        const Vec3d pelvis = shaped.joints[0] + p.transl;
        const Vec3d pos = C * pelvis / unit;
        for (int a = 0; a < 3; ++a) b.values.push_back(pos[a]);
        local = C * R * B.transpose();
        const auto e = io::bvh_euler_degrees(local, {ch[3], ch[4], ch[5]});
        b.values.insert(b.values.end(), e.begin(), e.end());
      } else {
        local = B * R * B.transpose();
        const auto e = io::bvh_euler_degrees(local, {ch[0], ch[1], ch[2]});
        b.values.insert(b.values.end(), e.begin(), e.end());
      }
    }
  }
  return b;
}

std::vector<Vec3d> posed_joints(const body::BodyModel& model, const body::FullPose& pose) {
  const body::ShapedBody shaped = body::shape_body(model, {});
  body::Kinematics kin;
  body::forward_kinematics(model, shaped, pose, kin);
  return kin.positions;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

}  // namespace

TEST(BvhClip, SyntheticBvhFromModelPosesIsRecovered) {
  const auto& fx = fixture();
  const double fps = 30;
  const auto poses = synthetic_poses(40, fps);
  for (const auto& [unit, up] : {std::pair{0.01, 'y'}, std::pair{1.0, 'z'}}) {
    SCOPED_TRACE(std::string("unit ") + std::to_string(unit) + ", up " + up);
    const io::Bvh bvh = bvh_from_poses(fx.model, poses, fps, unit, up);
    // Sanity of the generator: the BVH's own forward kinematics gives the model's joints.
    {
      const io::BvhPose bp = io::bvh_frame_pose(bvh, 7);
      const auto mj = posed_joints(fx.model, poses[7]);
      const Mat3d C = up == 'y' ? Mat3d(y_to_z().transpose()) : Mat3d::Identity();
      for (int k = 0; k <= body::kNumBodyJoints; ++k)
        ASSERT_LT(
            (bp.positions[static_cast<std::size_t>(k)] * unit - C * mj[static_cast<std::size_t>(k)])
                .norm(),
            1e-9);
    }
    RetargetReport rep;
    const Clip clip = bvh_to_clip(bvh, fx.model, fx.groups, {}, &rep);
    EXPECT_EQ(rep.preset, "smplx");
    EXPECT_EQ(rep.mapped_joints, 22);
    EXPECT_EQ(rep.up_axis, up);
    EXPECT_DOUBLE_EQ(rep.unit_scale, unit);
    EXPECT_NEAR(rep.body_scale, 1.0, 1e-9);
    ASSERT_GE(rep.warnings.size(), 2u);  // up axis and unit detected
    EXPECT_NE(rep.warnings[0].find("up axis detected"), std::string::npos);
    EXPECT_NE(rep.warnings[1].find(unit == 1.0 ? "unit detected as metres"
                                               : "unit detected as centimetres"),
              std::string::npos);
    EXPECT_FALSE(rep.dropped_first_frame);
    ASSERT_EQ(clip.num_frames(), 40);
    EXPECT_DOUBLE_EQ(clip.fps, 30.0);
    EXPECT_EQ(clip.source, "bvh");
    double max_err = 0, sum = 0;
    for (int f = 0; f < clip.num_frames(); ++f) {
      body::FullPose fit = frame_full_pose(clip.frames[static_cast<std::size_t>(f)]);
      fit.transl.z() -= rep.floor_shift;
      EXPECT_TRUE(body::within_limits(fit, 1e-9)) << "frame " << f;
      const auto a = posed_joints(fx.model, fit);
      const auto b = posed_joints(fx.model, poses[static_cast<std::size_t>(f)]);
      for (int k = 0; k <= body::kNumBodyJoints; ++k) {
        const double e = (a[static_cast<std::size_t>(k)] - b[static_cast<std::size_t>(k)]).norm();
        max_err = std::max(max_err, e);
        sum += e;
      }
    }
    std::cout << "synthetic (" << unit << " m, " << up << " up): mean joint error "
              << sum / (40 * 22) * 1000 << " mm, max " << max_err * 1000 << " mm; report mean "
              << rep.mean_error * 1000 << " mm, direction " << rep.mean_direction_error
              << " deg, iterations " << rep.mean_iterations << "\n";
    EXPECT_LT(max_err, 0.01);
    EXPECT_LT(rep.max_error, 0.01);
  }
}

namespace {

struct CmuFit {
  Clip clip;
  RetargetReport report;
};

const CmuFit* cmu_fit() {
  static const std::optional<CmuFit> fit = []() -> std::optional<CmuFit> {
    const auto path = mogras::test::real_file("motions/cmu_walk_example.bvh");
    if (path.empty()) return std::nullopt;
    CmuFit f;
    f.clip = load_bvh_clip(path.string(), fixture().model, fixture().groups, {}, &f.report);
    return f;
  }();
  return fit ? &*fit : nullptr;
}

}  // namespace

namespace {

void check_cmu_detection(const std::filesystem::path& path) {
  const auto& r = cmu_fit()->report;
  const Clip& clip = cmu_fit()->clip;
  for (const auto& w : r.warnings) std::cout << "warning: " << w << "\n";
  std::cout << "CMU: unit " << r.unit_scale << " m, stature ~" << r.stature_estimate
            << " m, body scale " << r.body_scale << ", floor shift " << r.floor_shift
            << " m, planted frames " << r.planted_frames << "/" << r.frames << "\n";
  EXPECT_EQ(r.preset, "cmu");
  EXPECT_EQ(r.up_axis, 'y');
  EXPECT_NEAR(r.unit_scale, 0.0254 / 0.45, 1e-12);
  EXPECT_GT(r.stature_estimate, 1.4);
  EXPECT_LT(r.stature_estimate, 1.9);
  EXPECT_EQ(r.mapped_joints, 19);
  EXPECT_TRUE(r.dropped_first_frame);  // the T-pose frame
  EXPECT_EQ(r.frames, 277);
  EXPECT_DOUBLE_EQ(r.source_fps, 120.0);
  EXPECT_DOUBLE_EQ(clip.fps, 30.0);
  EXPECT_EQ(clip.num_frames(), 70);  // every 4th of 277
  EXPECT_EQ(clip.id, "bvh/cmu_walk_example");
  EXPECT_EQ(clip.file, path.string());
}

void check_cmu_fit() {
  const auto& fx = fixture();
  const auto& r = cmu_fit()->report;
  const Clip& clip = cmu_fit()->clip;
  std::cout << "CMU fit: joint error mean " << r.mean_error * 100 << " cm, max "
            << r.max_error * 100 << " cm; direction error mean " << r.mean_direction_error
            << " deg, max " << r.max_direction_error << " deg; " << r.mean_iterations
            << " iterations per frame\n";
  // Measured: 5.7 / 13.6 cm (mostly CMU's short thorax: its shoulders sit 15 cm lower
  // relative to the pelvis than the model's) and 1.4 / 8.3 deg.
  EXPECT_LT(r.mean_error, 0.08);
  EXPECT_LT(r.max_error, 0.20);
  EXPECT_LT(r.mean_direction_error, 2.5);
  EXPECT_LT(r.max_direction_error, 15.0);

  // Pelvis: forward at walking speed, upright, facing the way it walks.
  std::vector<std::vector<Vec3d>> joints;
  for (const auto& f : clip.frames) joints.push_back(posed_joints(fx.model, frame_full_pose(f)));
  const Vec3d d = joints.back()[0] - joints.front()[0];
  const double speed = Vec2d(d.x(), d.y()).norm() / clip.duration();
  std::cout << "CMU pelvis speed " << speed << " m/s over " << clip.duration() << " s\n";
  EXPECT_GT(speed, 0.8);
  EXPECT_LT(speed, 1.8);
  const Vec2d dir = Vec2d(d.x(), d.y()).normalized();
  for (int f = 0; f < clip.num_frames(); ++f) {
    const auto& j = joints[static_cast<std::size_t>(f)];
    EXPECT_GT(j[body::kHead].z(), j[body::kPelvis].z() + 0.4) << "frame " << f;
    EXPECT_GT(j[body::kPelvis].z(), 0.7) << "frame " << f;
    EXPECT_GT(forward_direction(clip.frames[static_cast<std::size_t>(f)]).dot(dir), 0.85)
        << "frame " << f;
    EXPECT_TRUE(
        body::within_limits(frame_full_pose(clip.frames[static_cast<std::size_t>(f)]), 1e-9));
  }

  // Feet on the floor: the lowest sole vertex of a planted foot within 2 cm of z = 0, never
  // below it (measured: at most 0.36 cm); at every frame one foot is near the floor (walking
  // has no flight phase; measured: 4.8 cm at worst, just before a heel strike, when neither
  // foot is planted).
  ASSERT_EQ(r.sole_height.size(), 277u);
  double worst_planted = 0, worst_frame = 0;
  int planted = 0;
  for (std::size_t f = 0; f < r.sole_height.size(); ++f) {
    const double lo = std::min(r.sole_height[f][0], r.sole_height[f][1]);
    worst_frame = std::max(worst_frame, lo);
    for (int s = 0; s < 2; ++s) {
      if (!r.planted[f][static_cast<std::size_t>(s)]) continue;
      ++planted;
      EXPECT_GE(r.sole_height[f][static_cast<std::size_t>(s)], -1e-12);
      worst_planted = std::max(worst_planted, r.sole_height[f][static_cast<std::size_t>(s)]);
    }
  }
  std::cout << "CMU soles: highest planted sole " << worst_planted * 100
            << " cm, highest lower-foot sole " << worst_frame * 100 << " cm, " << planted
            << " planted foot-frames\n";
  EXPECT_GT(planted, 200);
  EXPECT_LT(worst_planted, 0.02);
  // Every frame touches the floor (alignment.max_sole_deviation is 2 cm): frames with no
  // planted foot hold their lower foot there (RetargetOptions::ground_max_height).
  EXPECT_LT(worst_frame, 0.01);
}

void check_static_root_skeleton_with_namespaced_names(const std::filesystem::path& path) {
  // The CMU file under a static root, every joint named "mocap:<name>".
  std::string t = read_text(path);
  t = replace_all(t, "ROOT Hips", "ROOT Reference\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\nJOINT Hips");
  t = replace_all(t, "JOINT ", "JOINT mocap:");
  t = replace_all(t, "MOTION", "}\nMOTION");
  const io::Bvh bvh = io::parse_bvh(t, "static_root.bvh");
  ASSERT_EQ(bvh.joints.size(), 32u);
  RetargetReport r;
  const Clip clip = bvh_to_clip(bvh, fixture().model, fixture().groups, {}, &r);
  EXPECT_EQ(r.preset, "static_root");
  ASSERT_FALSE(r.joint_map.empty());
  EXPECT_EQ(r.joint_map[0], std::make_pair(std::string("mocap:Hips"), std::string("pelvis")));
  EXPECT_NEAR(r.unit_scale, 0.0254 / 0.45, 1e-12);
  // The pelvis follows the same path as with the cmu preset.
  const Clip& ref = cmu_fit()->clip;
  ASSERT_EQ(clip.num_frames(), ref.num_frames());
  for (int f = 0; f < clip.num_frames(); ++f) {
    const auto a =
        posed_joints(fixture().model, frame_full_pose(clip.frames[static_cast<std::size_t>(f)]));
    const auto b =
        posed_joints(fixture().model, frame_full_pose(ref.frames[static_cast<std::size_t>(f)]));
    EXPECT_LT((a[0] - b[0]).norm(), 0.05) << "frame " << f;
  }
}

void check_options_override_detection(const std::filesystem::path& path) {
  BvhClipOptions o;
  o.unit_scale = 0.05;
  o.up_axis = "y";
  o.preset = "cmu";
  o.joint_map = {{"Neck1", "none"}, {"Neck", "neck"}};
  o.target_fps = 60;
  o.floor = false;  // (faster; no floor work)
  RetargetReport r;
  const Clip clip = load_bvh_clip(path.string(), fixture().model, fixture().groups, o, &r);
  EXPECT_DOUBLE_EQ(r.unit_scale, 0.05);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("frame 0 dropped"), std::string::npos);
  EXPECT_DOUBLE_EQ(clip.fps, 60.0);
  EXPECT_EQ(clip.num_frames(), 139);
  bool neck = false;
  for (const auto& [b, m] : r.joint_map) {
    EXPECT_NE(b, "Neck1");
    if (m == "neck") neck = b == "Neck";
  }
  EXPECT_TRUE(neck);
  EXPECT_EQ(r.floor_shift, 0.0);
  EXPECT_EQ(r.planted_frames, 0);
}

}  // namespace

// One test for everything that needs the built-in body (ctest runs each test in its own
// process, and the body takes 2-3 s to build).
TEST(BvhClip, RealCmuWalk) {
  MOGRAS_REQUIRE_REAL_FILE(path, "motions/cmu_walk_example.bvh");
  {
    SCOPED_TRACE("detection");
    check_cmu_detection(path);
  }
  {
    SCOPED_TRACE("fit");
    check_cmu_fit();
  }
  {
    SCOPED_TRACE("static root");
    check_static_root_skeleton_with_namespaced_names(path);
  }
  {
    SCOPED_TRACE("options");
    check_options_override_detection(path);
  }
}

TEST(BvhClip, BadOptionsAndSkeletons) {
  MOGRAS_REQUIRE_REAL_FILE(path, "motions/cmu_walk_example.bvh");
  // Every error below is raised before the fit: an empty model and groups do.
  struct {
    body::BodyModel model;
    body::VertexGroups groups;
  } fx;
  const io::Bvh bvh = io::read_bvh(path);
  auto run = [&](const BvhClipOptions& o) { return bvh_to_clip(bvh, fx.model, fx.groups, o); };
  auto expect_config = [&](const BvhClipOptions& o, const std::string& frag) {
    try {
      run(o);
      ADD_FAILURE() << "no ConfigError (expected '" << frag << "')";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(frag), std::string::npos) << e.what();
    }
  };
  BvhClipOptions o;
  o.preset = "mixamo";
  expect_config(o, "\"mixamo\"");
  o = {};
  o.joint_map = {{"Tail", "pelvis"}};
  expect_config(o, "'Tail' is not a joint of");
  o.joint_map = {{"LeftHand", "left_index1"}};
  expect_config(o, "not an SMPL-X body joint");
  o.joint_map = {{"LeftHand", "pelvis"}, {"Hips", "left_wrist"}, {"Spine", "left_wrist"}};
  expect_config(o, "mapped from two BVH joints");
  o = {};
  o.up_axis = "x";
  expect_config(o, "up_axis");
  o = {};
  o.target_fps = 0;
  expect_config(o, "target_fps");
  // A skeleton without knees for the preset: InputError naming the file and the joint.
  o = {};
  o.joint_map = {{"LeftLeg", "none"}};
  mogras::test::expect_input_error([&] { run(o); },
                                   {path.string(), "HIERARCHY", "'left_knee'", "joint_map"});
  // Unrecognisable names.
  std::string t = replace_all(read_text(path), "Hips", "Root");
  const io::Bvh renamed = io::parse_bvh(t, "renamed.bvh");
  try {
    bvh_to_clip(renamed, fx.model, fx.groups, {});
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("renamed.bvh"), std::string::npos) << e.what();
  }
  // Parse errors come through with the file name.
  const auto dir = mogras::test::scratch_dir();
  { std::ofstream(dir / "bad.bvh") << replace_all(read_text(path), "Frames: 278", "Frames: 3"); }
  mogras::test::expect_input_error(
      [&] { load_bvh_clip((dir / "bad.bvh").string(), fx.model, fx.groups); },
      {"bad.bvh", "Frames count mismatch"});
}
