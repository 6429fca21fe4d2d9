// BVH clips: retargeting onto the body model. A BVH written from known body-model poses (in
// centimetres Y-up and in metres Z-up) must be recovered to < 1 cm with the unit and up axis
// detected; the real CMU walk must give an upright walk at walking speed with the feet on the
// floor; bad options and skeletons give clear errors.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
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
  std::cout << r.map_choice << "\n";
  EXPECT_EQ(r.map_choice.rfind("joint map: preset cmu (auto; ", 0), 0u) << r.map_choice;
  for (const auto& w : r.warnings) EXPECT_EQ(w.find("joint map"), std::string::npos) << w;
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
  // The CMU names under a static root and a namespace: still the cmu preset.
  EXPECT_EQ(r.preset, "cmu");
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
  o.preset = "motionbuilder";
  expect_config(o, "\"motionbuilder\"");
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
  // Unrecognisable names that are no humanoid either: NameKeysAndPresetsWithoutFitting.
  // Parse errors come through with the file name.
  const auto dir = mogras::test::scratch_dir();
  { std::ofstream(dir / "bad.bvh") << replace_all(read_text(path), "Frames: 278", "Frames: 3"); }
  mogras::test::expect_input_error(
      [&] { load_bvh_clip((dir / "bad.bvh").string(), fx.model, fx.groups); },
      {"bad.bvh", "Frames count mismatch"});
}

// ---- Joint maps for other skeletons: name conventions and the topology map ----

namespace {

// A humanoid in centimetres, Y up, facing +Z, T-pose (left at +X), pelvis 95 cm above the
// soles; every joint has a role, and a convention names the roles. Roles: "root" (a static
// root above the hips, when named), "hips", "spine0".."spine3" (those named), "neck0",
// "neck1", "head", and per side (prefix l/r) "collar", "shoulder", "elbow", "wrist", "hip",
// "knee", "ankle", "toe".
using Names = std::map<std::string, std::string>;

struct SkeletonJoint {
  std::string role, name;
  int parent = -1;
  Vec3d offset = Vec3d::Zero();
  Vec3d end = Vec3d::Zero();  // End Site offset (leaves only)
};

std::vector<SkeletonJoint> humanoid(const Names& names) {
  std::vector<SkeletonJoint> js;
  auto add = [&](const std::string& role, int parent, Vec3d offset, Vec3d end = Vec3d::Zero()) {
    if (!names.count(role)) return parent;  // absent role: children attach to the parent
    js.push_back({role, names.at(role), parent, offset, end});
    return static_cast<int>(js.size()) - 1;
  };
  const int root = add("root", -1, Vec3d::Zero());
  const int hips = add("hips", root, Vec3d(0, 95, 0));
  int top = hips;
  for (int k = 0; k < 4; ++k)
    top = add("spine" + std::to_string(k), top, Vec3d(0, k == 0 ? 10 : 12, 0));
  for (const char* s : {"l", "r"}) {
    const double x = *s == 'l' ? 1 : -1;
    int j = add(std::string(s) + "collar", top, Vec3d(4 * x, 10, 0));
    j = add(std::string(s) + "shoulder", j, Vec3d(13 * x, 0, 0));
    j = add(std::string(s) + "elbow", j, Vec3d(27 * x, 0, 0));
    add(std::string(s) + "wrist", j, Vec3d(25 * x, 0, 0), Vec3d(18 * x, 0, 0));
  }
  int n = add("neck0", top, Vec3d(0, 14, 0));
  n = add("neck1", n, Vec3d(0, 5, 0));
  add("head", n, Vec3d(0, 8, 0), Vec3d(0, 18, 0));
  for (const char* s : {"l", "r"}) {
    const double x = *s == 'l' ? 1 : -1;
    int j = add(std::string(s) + "hip", hips, Vec3d(9 * x, -5, 0));
    j = add(std::string(s) + "knee", j, Vec3d(0, -42, 0));
    j = add(std::string(s) + "ankle", j, Vec3d(0, -40, 0));
    add(std::string(s) + "toe", j, Vec3d(0, -8, 13), Vec3d(0, 0, 5));
  }
  return js;
}

// BVH text of the skeleton: the hips walk forward 1.5 cm a frame while the left knee bends
// from 0 to 60 degrees (the right leg stays straight). `turn` faces the skeleton -Z instead
// (rest offsets and rotations turned 180 degrees about Y; left at -X).
std::string humanoid_bvh(const std::vector<SkeletonJoint>& js, int frames, bool turn = false) {
  const double t = turn ? -1 : 1;
  auto vec = [&](const Vec3d& v) {
    std::ostringstream os;
    os << t * v.x() << " " << v.y() << " " << t * v.z();
    return os.str();
  };
  std::ostringstream os;
  os << "HIERARCHY\n";
  std::vector<int> order;  // depth-first, as the channels are written
  std::function<void(int, int)> write = [&](int j, int depth) {
    const auto& J = js[static_cast<std::size_t>(j)];
    const std::string ind(static_cast<std::size_t>(depth), '\t');
    os << ind << (J.parent < 0 ? "ROOT " : "JOINT ") << J.name << "\n" << ind << "{\n";
    os << ind << "\tOFFSET " << vec(J.offset) << "\n";
    if (J.role == "root" || J.role == "hips")
      os << ind << "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    else
      os << ind << "\tCHANNELS 3 Zrotation Xrotation Yrotation\n";
    order.push_back(j);
    bool leaf = true;
    for (std::size_t k = 0; k < js.size(); ++k)
      if (js[k].parent == j) {
        leaf = false;
        write(static_cast<int>(k), depth + 1);
      }
    if (leaf)
      os << ind << "\tEnd Site\n"
         << ind << "\t{\n"
         << ind << "\t\tOFFSET " << vec(J.end) << "\n"
         << ind << "\t}\n";
    os << ind << "}\n";
  };
  write(0, 0);
  os << "MOTION\nFrames: " << frames << "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < frames; ++f) {
    const double bend = 60.0 * f / (frames - 1);
    for (int j : order) {
      const auto& J = js[static_cast<std::size_t>(j)];
      if (J.role == "hips")
        os << "0 0 " << t * 1.5 * f << " 0 0 0 ";
      else if (J.role == "root")
        os << "0 0 0 0 0 0 ";
      else if (J.role == "lknee")
        os << "0 " << t * bend << " 0 ";  // +X: the shin swings back (-X when facing -Z)
      else
        os << "0 0 0 ";
    }
    os << "\n";
  }
  return os.str();
}

// role -> name for the sided roles of a convention, e.g. {"hip", "UpLeg"} -> lhip = LeftUpLeg.
Names sided(const std::string& prefix, const std::map<std::string, std::string>& roles,
            const std::string& left, const std::string& right, bool suffix) {
  Names n;
  for (const auto& [role, base] : roles) {
    n["l" + role] = prefix + (suffix ? base + left : left + base);
    n["r" + role] = prefix + (suffix ? base + right : right + base);
  }
  return n;
}

Names mixamo_names(const std::string& prefix) {
  Names n = sided(prefix,
                  {{"collar", "Shoulder"},
                   {"shoulder", "Arm"},
                   {"elbow", "ForeArm"},
                   {"wrist", "Hand"},
                   {"hip", "UpLeg"},
                   {"knee", "Leg"},
                   {"ankle", "Foot"},
                   {"toe", "ToeBase"}},
                  "Left", "Right", false);
  for (const auto& [r, b] : Names{{"hips", "Hips"},
                                  {"spine0", "Spine"},
                                  {"spine1", "Spine1"},
                                  {"spine2", "Spine2"},
                                  {"neck0", "Neck"},
                                  {"head", "Head"}})
    n[r] = prefix + b;
  return n;
}

Names humanik_names() {
  Names n = mixamo_names("");
  n["spine3"] = "Spine3";
  n["neck1"] = "Neck1";
  return n;
}

Names upperleg_names() {
  Names n = sided("",
                  {{"collar", "Shoulder"},
                   {"shoulder", "UpperArm"},
                   {"elbow", "LowerArm"},
                   {"wrist", "Hand"},
                   {"hip", "UpperLeg"},
                   {"knee", "LowerLeg"},
                   {"ankle", "Foot"},
                   {"toe", "Toes"}},
                  "_L", "_R", true);
  for (const auto& [r, b] : Names{{"root", "joint_Root"},
                                  {"hips", "Hips"},
                                  {"spine0", "Spine"},
                                  {"spine1", "Chest"},
                                  {"neck0", "Neck"},
                                  {"head", "Head"}})
    n[r] = b;
  return n;
}

// Names that say nothing: "n<k>" in role order.
Names opaque_names() {
  Names n;
  int k = 0;
  for (const char* r :
       {"hips",   "spine0", "spine1",  "spine2",    "neck0",  "head",   "lcollar", "lshoulder",
        "lelbow", "lwrist", "rcollar", "rshoulder", "relbow", "rwrist", "lhip",    "lknee",
        "lankle", "ltoe",   "rhip",    "rknee",     "rankle", "rtoe"}) {
    std::string name = "n";
    name += std::to_string(k++);
    n[r] = name;
  }
  return n;
}

// The SMPL-X joint each role stands for (spine roles depend on the convention: `spine`).
std::map<std::string, std::string> expected_map(const Names& names, const Names& spine) {
  const Names role_joint = {{"hips", "pelvis"},          {"head", "head"},
                            {"lcollar", "left_collar"},  {"lshoulder", "left_shoulder"},
                            {"lelbow", "left_elbow"},    {"lwrist", "left_wrist"},
                            {"lhip", "left_hip"},        {"lknee", "left_knee"},
                            {"lankle", "left_ankle"},    {"ltoe", "left_foot"},
                            {"rcollar", "right_collar"}, {"rshoulder", "right_shoulder"},
                            {"relbow", "right_elbow"},   {"rwrist", "right_wrist"},
                            {"rhip", "right_hip"},       {"rknee", "right_knee"},
                            {"rankle", "right_ankle"},   {"rtoe", "right_foot"}};
  std::map<std::string, std::string> m;  // BVH name -> SMPL-X
  for (const auto& [role, joint] : role_joint) m[names.at(role)] = joint;
  for (const auto& [role, joint] : spine) m[names.at(role)] = joint;
  return m;
}

std::map<std::string, std::string> as_map(
    const std::vector<std::pair<std::string, std::string>>& pairs) {
  return {pairs.begin(), pairs.end()};
}

io::Bvh humanoid_file(const Names& names, const std::string& source, int frames = 12,
                      bool turn = false) {
  return io::parse_bvh(humanoid_bvh(humanoid(names), frames, turn), source);
}

// Knee flexion (rad) of a fitted frame.
double knee_angle(const ClipFrame& f, int knee) {
  return frame_full_pose(f).rotations[static_cast<std::size_t>(knee)].norm();
}

// The fitted clip bends the left knee as the source does (0 -> 60 deg) and not the right one:
// a map that swaps the sides or misplaces the knee fails.
void expect_left_knee_bend(const Clip& clip) {
  ASSERT_EQ(clip.num_frames(), 12);
  const auto& first = clip.frames.front();
  const auto& last = clip.frames.back();
  std::cout << "knees: frame 0 " << degrees(knee_angle(first, body::kLeftKnee)) << " / "
            << degrees(knee_angle(first, body::kRightKnee)) << " deg, last "
            << degrees(knee_angle(last, body::kLeftKnee)) << " / "
            << degrees(knee_angle(last, body::kRightKnee)) << " deg (left / right)\n";
  EXPECT_LT(knee_angle(first, body::kLeftKnee), radians(10.0));
  EXPECT_LT(knee_angle(first, body::kRightKnee), radians(10.0));
  EXPECT_NEAR(knee_angle(last, body::kLeftKnee), radians(60.0), radians(10.0));
  EXPECT_LT(knee_angle(last, body::kRightKnee), radians(10.0));
  // The bend is a flexion: the left ankle ends behind the left knee.
  const auto fx = frame_full_pose(last);
  const auto j = posed_joints(fixture().model, fx);
  const Vec2d fwd = forward_direction(last);
  const Vec3d shin = j[body::kLeftAnkle] - j[body::kLeftKnee];
  EXPECT_LT(Vec2d(shin.x(), shin.y()).dot(fwd), -0.1);
}

}  // namespace

TEST(BvhClip, NameKeysAndPresetsWithoutFitting) {
  // Mixamo with its prefix, with another namespace and without one; lower-case snake case.
  const Names spine3 = {
      {"spine0", "spine1"}, {"spine1", "spine2"}, {"spine2", "spine3"}, {"neck0", "neck"}};
  for (const std::string prefix : {"mixamorig:", "Character1:", ""}) {
    SCOPED_TRACE(prefix);
    const Names n = mixamo_names(prefix);
    const auto m = map_bvh_joints(humanoid_file(n, "mixamo.bvh"));
    EXPECT_EQ(m.preset, "mixamo");
    EXPECT_EQ(as_map(m.joint_map), expected_map(n, spine3));
    EXPECT_EQ(m.map_choice.rfind("joint map: preset mixamo (auto; ", 0), 0u) << m.map_choice;
  }
  {
    Names n;
    for (const auto& [role, name] : mixamo_names("")) {
      std::string s;  // LeftForeArm -> left_fore_arm
      for (char c : name) {
        if (std::isupper(static_cast<unsigned char>(c)) && !s.empty()) s += '_';
        s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      }
      n[role] = s;
    }
    ASSERT_EQ(n.at("lelbow"), "left_fore_arm");
    const auto m = map_bvh_joints(humanoid_file(n, "snake.bvh"));
    EXPECT_EQ(m.preset, "mixamo");
    EXPECT_EQ(as_map(m.joint_map), expected_map(n, spine3));
  }
  {
    // HumanIK: four spine joints and two neck joints; the arms hang off Spine3, so the mixamo
    // names (Spine2 as spine3) lose to the spread of the chain.
    const Names n = humanik_names();
    const auto m = map_bvh_joints(humanoid_file(n, "humanik.bvh"));
    EXPECT_EQ(m.preset, "humanik");
    EXPECT_EQ(as_map(m.joint_map), expected_map(n, {{"spine0", "spine1"},
                                                    {"spine2", "spine2"},
                                                    {"spine3", "spine3"},
                                                    {"neck0", "neck"}}));
  }
  {
    const Names n = upperleg_names();
    const auto m = map_bvh_joints(humanoid_file(n, "upperleg.bvh"));
    EXPECT_EQ(m.preset, "upperleg");
    EXPECT_EQ(as_map(m.joint_map),
              expected_map(n, {{"spine0", "spine1"}, {"spine1", "spine3"}, {"neck0", "neck"}}));
    // Unity-like names are the same preset: LeftUpperLeg, LeftLowerArm, ...
    Names u = n;
    for (auto& [role, name] : u)
      if (name.size() > 2 && (name.ends_with("_L") || name.ends_with("_R")))
        name = (name.back() == 'L' ? "Left" : "Right") + name.substr(0, name.size() - 2);
    ASSERT_EQ(u.at("lhip"), "LeftUpperLeg");
    const auto mu = map_bvh_joints(humanoid_file(u, "unity.bvh"));
    EXPECT_EQ(mu.preset, "upperleg");
    EXPECT_EQ(as_map(mu.joint_map),
              expected_map(u, {{"spine0", "spine1"}, {"spine1", "spine3"}, {"neck0", "neck"}}));
  }
  {
    // Names that match no preset: the topology map, facing +Z (left +X) and facing -Z (left
    // -X: taken from the toes, so the sides do not swap).
    const Names n = opaque_names();
    for (bool turn : {false, true}) {
      SCOPED_TRACE(turn ? "facing -Z" : "facing +Z");
      const auto m = map_bvh_joints(humanoid_file(n, "opaque.bvh", 12, turn));
      EXPECT_EQ(m.preset, "topology");
      EXPECT_EQ(as_map(m.joint_map), expected_map(n, {{"spine0", "spine1"},
                                                      {"spine1", "spine2"},
                                                      {"spine2", "spine3"},
                                                      {"neck0", "neck"}}));
      EXPECT_EQ(m.map_choice.rfind("joint map: topology (auto: ", 0), 0u) << m.map_choice;
      EXPECT_NE(m.map_choice.find("legs 'n14' (left) and 'n18'"), std::string::npos)
          << m.map_choice;
      std::cout << m.map_choice << "\n";
    }
    // Set explicitly, the topology map also serves names a preset knows.
    BvhClipOptions o;
    o.preset = "topology";
    const Names u = upperleg_names();
    const auto m = map_bvh_joints(humanoid_file(u, "upperleg.bvh"), o);
    EXPECT_EQ(m.preset, "topology");
    EXPECT_EQ(as_map(m.joint_map),
              expected_map(u, {{"spine0", "spine1"}, {"spine1", "spine3"}, {"neck0", "neck"}}));
    EXPECT_NE(m.map_choice.find("pelvis 'Hips'"), std::string::npos) << m.map_choice;
  }
  {
    // Not a humanoid: one chain.
    const std::string chain =
        "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
        "Zrotation Xrotation Yrotation\n JOINT b\n {\n  OFFSET 0 -40 0\n  CHANNELS 3 Zrotation "
        "Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 -40 0\n  }\n }\n}\nMOTION\nFrames: "
        "1\nFrame Time: 0.1\n0 0 0 0 0 0 0 0 0\n";
    mogras::test::expect_input_error([&] { map_bvh_joints(io::parse_bvh(chain, "chain.bvh")); },
                                     {"chain.bvh", "HIERARCHY", "no joint-name preset maps",
                                      "topology map", "no joint has two or more child joints"});
  }
}

TEST(BvhClip, RenamedCmuSkeletonMapsByTopology) {
  MOGRAS_REQUIRE_REAL_FILE(path, "motions/cmu_walk_example.bvh");
  // The CMU walk with every name replaced by "j<index>": the topology map must find the joints
  // the cmu preset maps by name.
  const io::Bvh cmu = io::read_bvh(path);
  const auto by_name = map_bvh_joints(cmu);
  EXPECT_EQ(by_name.preset, "cmu");
  EXPECT_EQ(by_name.joint_map.size(), 19u);
  io::Bvh renamed = cmu;
  std::map<std::string, std::string> to_new;
  for (std::size_t j = 0; j < renamed.joints.size(); ++j) {
    std::string name = "j";
    name += std::to_string(j);
    to_new[renamed.joints[j].name] = name;
    renamed.joints[j].name = name;
  }
  renamed.source = "renamed.bvh";
  const auto by_topology = map_bvh_joints(renamed);
  std::cout << by_topology.map_choice << "\n";
  EXPECT_EQ(by_topology.preset, "topology");
  std::map<std::string, std::string> expected;
  for (const auto& [b, m] : by_name.joint_map) expected[to_new.at(b)] = m;
  EXPECT_EQ(as_map(by_topology.joint_map), expected);
}

TEST(BvhClip, OtherSkeletonsFitLikeTheSource) {
  const auto& fx = fixture();
  {
    SCOPED_TRACE("mixamo");
    RetargetReport r;
    const Clip clip = bvh_to_clip(humanoid_file(mixamo_names("mixamorig:"), "mixamo.bvh"), fx.model,
                                  fx.groups, {}, &r);
    EXPECT_EQ(r.preset, "mixamo");
    EXPECT_EQ(r.mapped_joints, 22);
    EXPECT_EQ(r.up_axis, 'y');
    EXPECT_DOUBLE_EQ(r.unit_scale, 0.01);
    expect_left_knee_bend(clip);
  }
  {
    SCOPED_TRACE("upperleg, from a file");
    const auto dir = mogras::test::scratch_dir();
    { std::ofstream(dir / "upperleg.bvh") << humanoid_bvh(humanoid(upperleg_names()), 12); }
    RetargetReport r;
    const Clip clip = load_bvh_clip((dir / "upperleg.bvh").string(), fx.model, fx.groups, {}, &r);
    EXPECT_EQ(r.preset, "upperleg");
    EXPECT_EQ(r.mapped_joints, 21);
    EXPECT_EQ(r.map_choice.rfind("joint map: preset upperleg (auto; ", 0), 0u) << r.map_choice;
    for (const auto& w : r.warnings) EXPECT_EQ(w.find("joint map"), std::string::npos) << w;
    expect_left_knee_bend(clip);
  }
  {
    SCOPED_TRACE("topology, facing -Z");
    RetargetReport r;
    const Clip clip = bvh_to_clip(humanoid_file(opaque_names(), "opaque.bvh", 12, true), fx.model,
                                  fx.groups, {}, &r);
    EXPECT_EQ(r.preset, "topology");
    EXPECT_EQ(r.mapped_joints, 22);
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_EQ(r.warnings[0], r.map_choice);  // the topology map is reported as a warning
    expect_left_knee_bend(clip);
  }
}
