#include "mogras/motion/bvh_clip.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>

#include "mogras/body/skeleton.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/option_check.hpp"

// The rules in full (moved here from mogras/motion/bvh_clip.hpp; docs/ has the
// user-facing description).
//
// A BVH file as a walking clip: parsed by io::read_bvh, converted to a Z-up world in metres,
// and retargeted onto the body model by fitting the model's joints to the BVH joint positions
// frame by frame (motion/retarget.hpp). Any skeleton, units and channel layout.
//
// Steps (docs/motion-bvh.md):
// 1. Joint map: BVH joint name -> SMPL-X body joint (0..21) from a preset, overridden by
//    options.joint_map. Preset names match a BVH joint's name, or its name after a namespace
//    prefix up to ':' (e.g. "mixamorig:Hips"). The pelvis, both hips, knees and ankles must
//    be mapped.
//      "cmu"         Hips, LeftUpLeg/LeftLeg/LeftFoot/LeftToeBase, Spine -> spine1,
//                    Spine1 -> spine3, Neck1 -> neck, Head, LeftArm/LeftForeArm/LeftHand
//                    (and Right*). LHipJoint, LowerBack, Neck, LeftShoulder, fingers are
//                    unmapped: they sit on other joints' positions (zero offsets).
//      "static_root" a Hips joint (under a static root, or itself the root), Spine/Spine1/
//                    Spine2 -> spine1/2/3, Neck, Head, LeftShoulder -> collar, LeftArm,
//                    LeftForeArm, LeftHand, LeftUpLeg, LeftLeg, LeftFoot, LeftToeBase or
//                    LeftToe (Mixamo, LAFAN-like, Truebones-like skeletons).
//      "smplx"       SMPL-X's own joint names (pelvis, left_hip, ...).
//      "auto"        "smplx" if there are joints pelvis and left_hip; else "cmu" if the ROOT
//                    is Hips and LHipJoint or LowerBack exists; else "static_root" if a Hips
//                    joint exists; else a ConfigError.
// 2. World: up axis 'y' maps BVH (x, y, z) to (x, -z, y) (a +90 deg turn about X), 'z' keeps
//    it; then metres = units * unit_scale. "auto" up: the axis of the head (or highest mapped
//    trunk joint) minus the mean ankle in the rest pose (all channels 0), which must be +Y or
//    +Z. unit_scale 0: the rest pelvis height above the lowest rest point h (BVH units) is
//    taken as 0.55 of the stature; the unit is the first of metre, centimetre, millimetre,
//    inch, foot and CMU's ASF unit (1/0.45 inch = 0.056444 m) whose stature 1.2 .. 2.3 m is
//    closest to 1.70 m in ratio, else 1.70 * 0.55 / h. Both detections add a warning.
// 3. A leading reference frame is dropped (options.drop_reference_frame).
// 4. Fit (retarget_joint_track) at the file's rate, floor shift, then resample_by_stride to
//    target_fps. The source rate 1 / frame_time is rounded to an integer when within 1e-4 of
//    one (".0083333" -> 120).

namespace mogras::motion {

namespace {

using Preset = std::vector<std::pair<std::string_view, std::string_view>>;

// Joint names both presets share: hips, legs, arms, head (the spine and neck differ).
Preset with_limbs(std::initializer_list<std::pair<std::string_view, std::string_view>> extra) {
  Preset p = {
      {"Hips", "pelvis"},
      {"LeftUpLeg", "left_hip"},
      {"RightUpLeg", "right_hip"},
      {"LeftLeg", "left_knee"},
      {"RightLeg", "right_knee"},
      {"LeftFoot", "left_ankle"},
      {"RightFoot", "right_ankle"},
      {"LeftToeBase", "left_foot"},
      {"RightToeBase", "right_foot"},
      {"Head", "head"},
      {"LeftArm", "left_shoulder"},
      {"RightArm", "right_shoulder"},
      {"LeftForeArm", "left_elbow"},
      {"RightForeArm", "right_elbow"},
      {"LeftHand", "left_wrist"},
      {"RightHand", "right_wrist"},
  };
  p.insert(p.end(), extra.begin(), extra.end());
  return p;
}

// CMU (cmu-mocap BVH conversions): two spine joints and Neck1 above a short Neck.
const Preset& cmu_preset() {
  static const Preset p =
      with_limbs({{"Spine", "spine1"}, {"Spine1", "spine3"}, {"Neck1", "neck"}});
  return p;
}

// Static-root rigs (Mixamo-like names): three spine joints, collars, optional toe ends.
const Preset& static_root_preset() {
  static const Preset p = with_limbs({{"LeftToe", "left_foot"},
                                      {"RightToe", "right_foot"},
                                      {"Spine", "spine1"},
                                      {"Spine1", "spine2"},
                                      {"Spine2", "spine3"},
                                      {"Neck", "neck"},
                                      {"LeftShoulder", "left_collar"},
                                      {"RightShoulder", "right_collar"}});
  return p;
}

// The name after a namespace prefix ("mixamorig:Hips" -> "Hips").
std::string_view base_name(std::string_view n) {
  const auto c = n.rfind(':');
  return c == std::string_view::npos ? n : n.substr(c + 1);
}

int find_by_base(const io::Bvh& bvh, std::string_view name) {
  const int exact = bvh.find_joint(name);
  if (exact >= 0) return exact;
  for (std::size_t i = 0; i < bvh.joints.size(); ++i)
    if (base_name(bvh.joints[i].name) == name) return static_cast<int>(i);
  return -1;
}

std::string choose_preset(const io::Bvh& bvh) {
  if (find_by_base(bvh, "pelvis") >= 0 && find_by_base(bvh, "left_hip") >= 0) return "smplx";
  const int hips = find_by_base(bvh, "Hips");
  if (hips >= 0 && bvh.joints[static_cast<std::size_t>(hips)].parent < 0 &&
      (find_by_base(bvh, "LHipJoint") >= 0 || find_by_base(bvh, "LowerBack") >= 0))
    return "cmu";
  if (hips >= 0) return "static_root";
  std::string names;
  for (std::size_t i = 0; i < bvh.joints.size() && i < 6; ++i)
    names += (i ? ", " : "") + bvh.joints[i].name;
  throw ConfigError("bvh preset 'auto': cannot choose a joint-name preset for " + bvh.source +
                    " (no joint named pelvis or Hips; first joints: " + names +
                    "); set the preset and joint_map");
}

std::string fmt(double x, int precision = 4) {
  std::ostringstream os;
  os.precision(precision);
  os << x;
  return os.str();
}

struct Unit {
  double scale;
  const char* name;
};

/// The joint map of phase 1.
struct JointMap {
  std::string preset;             ///< used
  std::vector<int> bvh_of;        ///< model joint (0..21) -> BVH joint or -1
  std::vector<int> track_joints;  ///< mapped model joints, ascending (the pelvis first)
  /// The position of model joint m's BVH joint in a pose.
  const Vec3d& at(const io::BvhPose& p, int m) const {
    return p.positions[static_cast<std::size_t>(bvh_of[static_cast<std::size_t>(m)])];
  }
};

/// The world of phase 2: the up axis and metres per BVH unit.
struct World {
  char up = 'y';
  double unit_scale = 1.0;
  Vec3d to_zup(const Vec3d& p) const { return up == 'y' ? Vec3d(p.x(), -p.z(), p.y()) : p; }
};

// 1. Joint map: the preset's names, then options.joint_map's overrides.
JointMap map_joints(const io::Bvh& bvh, const BvhClipOptions& options, RetargetReport& report) {
  const std::string& file = bvh.source;
  std::string preset = options.preset;
  if (preset == "auto") preset = choose_preset(bvh);
  std::vector<int> bvh_of(body::kNumBodyJoints + 1, -1);  // model joint -> BVH joint
  std::vector<int> model_of(bvh.joints.size(), -1);
  auto assign = [&](int b, int m, const std::string& origin) {
    if (bvh_of[static_cast<std::size_t>(m)] >= 0 && bvh_of[static_cast<std::size_t>(m)] != b)
      throw ConfigError(
          "bvh joint map (" + origin + "): SMPL-X joint '" + std::string(body::joint_name(m)) +
          "' is mapped from two BVH joints, '" +
          bvh.joints[static_cast<std::size_t>(bvh_of[static_cast<std::size_t>(m)])].name +
          "' and '" + bvh.joints[static_cast<std::size_t>(b)].name + "'");
    bvh_of[static_cast<std::size_t>(m)] = b;
    model_of[static_cast<std::size_t>(b)] = m;
  };
  if (preset == "smplx") {
    for (int m = 0; m <= body::kNumBodyJoints; ++m) {
      const int b = find_by_base(bvh, body::joint_name(m));
      if (b >= 0) assign(b, m, "preset smplx");
    }
  } else {  // "cmu" or "static_root" (validate admits no other preset)
    for (const auto& [bn, sn] : preset == "cmu" ? cmu_preset() : static_root_preset()) {
      const int b = find_by_base(bvh, bn);
      if (b < 0 || model_of[static_cast<std::size_t>(b)] >= 0) continue;
      const int m = body::joint_index(sn);
      if (bvh_of[static_cast<std::size_t>(m)] >= 0) continue;  // e.g. LeftToeBase before LeftToe
      assign(b, m, "preset " + preset);
    }
  }
  std::vector<bool> from_map(bvh.joints.size(), false);
  for (const auto& [bn, sn] : options.joint_map) {
    const int b = bvh.find_joint(bn);
    if (b < 0) throw ConfigError("bvh joint_map: '" + bn + "' is not a joint of " + file);
    const int old = model_of[static_cast<std::size_t>(b)];
    if (old >= 0) {
      bvh_of[static_cast<std::size_t>(old)] = -1;
      model_of[static_cast<std::size_t>(b)] = -1;
    }
    if (sn.empty() || sn == "none") continue;
    const auto m = body::find_joint(sn);
    if (!m || *m > body::kNumBodyJoints)
      throw ConfigError("bvh joint_map: '" + bn + "' -> '" + sn +
                        "': not an SMPL-X body joint (pelvis and the 21 body joints, e.g. "
                        "left_knee)");
    const int prev = bvh_of[static_cast<std::size_t>(*m)];
    if (prev >= 0 && prev != b && !from_map[static_cast<std::size_t>(prev)]) {
      // The override wins over the preset (two overrides of one joint: assign() throws).
      model_of[static_cast<std::size_t>(prev)] = -1;
      bvh_of[static_cast<std::size_t>(*m)] = -1;
    }
    assign(b, *m, "joint_map");
    from_map[static_cast<std::size_t>(b)] = true;
  }
  for (int m : {0, 1, 2, 4, 5, 7, 8}) {
    if (bvh_of[static_cast<std::size_t>(m)] < 0)
      throw InputError(file, "HIERARCHY",
                       "no BVH joint is mapped to SMPL-X '" + std::string(body::joint_name(m)) +
                           "' (preset " + preset +
                           "; the pelvis, hips, knees and ankles are needed): map one with "
                           "joint_map");
  }
  report.preset = preset;
  JointMap map;
  for (int m = 0; m <= body::kNumBodyJoints; ++m)
    if (bvh_of[static_cast<std::size_t>(m)] >= 0) {
      map.track_joints.push_back(m);
      report.joint_map.emplace_back(
          bvh.joints[static_cast<std::size_t>(bvh_of[static_cast<std::size_t>(m)])].name,
          std::string(body::joint_name(m)));
    }
  report.mapped_joints = static_cast<int>(map.track_joints.size());
  map.preset = std::move(preset);
  map.bvh_of = std::move(bvh_of);
  return map;
}

// 2a. Up axis: options.up_axis, or the axis of the head (or highest mapped trunk joint) above
// the ankles in the rest pose.
char up_axis(const io::Bvh& bvh, const JointMap& map, const io::BvhPose& rest,
             const BvhClipOptions& options, RetargetReport& report) {
  if (options.up_axis != "auto") return options.up_axis[0];
  int top = -1;
  for (int m : {body::kHead, body::kNeck, body::kSpine3, body::kSpine2, body::kSpine1})
    if (map.bvh_of[static_cast<std::size_t>(m)] >= 0) {
      top = m;
      break;
    }
  const Vec3d feet = 0.5 * (map.at(rest, body::kLeftAnkle) + map.at(rest, body::kRightAnkle));
  Vec3d v = (top >= 0 ? map.at(rest, top) : map.at(rest, 0)) - feet;
  if (v.norm() < 1e-9)
    v = (top >= 0 ? map.at(io::bvh_frame_pose(bvh, 0), top) : Vec3d::Zero()) - feet;
  int axis = 0;
  v.cwiseAbs().maxCoeff(&axis);
  if ((axis != 1 && axis != 2) || v[axis] <= 0)
    throw InputError(bvh.source, "HIERARCHY",
                     "cannot detect the up axis: in the rest pose the head is above the ankles "
                     "along (" +
                         fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) +
                         "), not +Y or +Z; set up_axis");
  const char up = axis == 1 ? 'y' : 'z';
  report.warnings.push_back(std::string("up axis detected as +") + (up == 'y' ? "Y" : "Z") +
                            " (rest pose, head above the ankles)");
  return up;
}

// 2b. Units: options.unit_scale, or the unit whose stature (rest pelvis height / 0.55) is
// plausible and closest to 1.70 m.
double unit_scale(const io::Bvh& bvh, const JointMap& map, const io::BvhPose& rest, char up,
                  const BvhClipOptions& options, RetargetReport& report) {
  const std::string& file = bvh.source;
  const int ua = up == 'y' ? 1 : 2;
  double lo = std::numeric_limits<double>::infinity();
  for (const Vec3d& p : rest.positions) lo = std::min(lo, p[ua]);
  for (const Vec3d& p : rest.end_sites) lo = std::min(lo, p[ua]);
  const double h = map.at(rest, 0)[ua] - lo;  // pelvis height, BVH units
  constexpr double kPelvisFraction = 0.55, kStature = 1.70;
  double scale = options.unit_scale;
  if (scale == 0) {
    if (!(h > 0))
      throw InputError(file, "HIERARCHY",
                       "cannot detect the unit: the rest pelvis is not above the feet; set "
                       "unit_scale");
    static const Unit units[] = {
        {1.0, "metres"},    {0.01, "centimetres"}, {0.001, "millimetres"},
        {0.0254, "inches"}, {0.3048, "feet"},      {0.0254 / 0.45, "CMU ASF units (1/0.45 inch)"}};
    const Unit* best = nullptr;
    double best_d = std::numeric_limits<double>::infinity();
    for (const Unit& u : units) {
      const double H = h * u.scale / kPelvisFraction;
      if (H < 1.2 || H > 2.3) continue;
      const double d = std::abs(std::log(H / kStature));
      if (d < best_d) {
        best_d = d;
        best = &u;
      }
    }
    if (best) {
      scale = best->scale;
      report.warnings.push_back("unit detected as " + std::string(best->name) + " (" +
                                fmt(scale, 6) + " m per unit) from the rest pelvis height of " +
                                fmt(h) + " units (stature ~" + fmt(h * scale / kPelvisFraction, 3) +
                                " m)");
    } else {
      scale = kStature * kPelvisFraction / h;
      report.warnings.push_back("unit not recognised: scaled to a 1.70 m stature (" +
                                fmt(scale, 6) + " m per unit; rest pelvis height " + fmt(h) +
                                " units)");
    }
  }
  report.stature_estimate = h * scale / kPelvisFraction;
  return scale;
}

// 3. A leading reference frame (cgspeed's CMU conversions start with a T-pose at frame 1's
// root position): a pose jump from frame 0 to 1 far above the typical frame-to-frame change.
void drop_reference_frame(JointTrack& track, RetargetReport& report) {
  if (track.frames.size() < 4) return;
  const std::size_t i0 = 0;  // the pelvis is track.joints[0]
  auto change = [&](std::size_t f) {
    double sum = 0;
    for (std::size_t i = 1; i < track.joints.size(); ++i)
      sum += ((track.frames[f + 1][i] - track.frames[f + 1][i0]) -
              (track.frames[f][i] - track.frames[f][i0]))
                 .norm();
    return sum / static_cast<double>(track.joints.size() - 1);
  };
  std::vector<double> later;
  for (std::size_t f = 1; f + 1 < track.frames.size(); ++f) later.push_back(change(f));
  std::nth_element(later.begin(), later.begin() + static_cast<std::ptrdiff_t>(later.size() / 2),
                   later.end());
  const double median = later[later.size() / 2], first = change(0);
  if (first > 5 * median && first > 0.02) {
    track.frames.erase(track.frames.begin());
    report.dropped_first_frame = true;
    report.warnings.push_back("frame 0 dropped: a reference pose (mean joint jump " +
                              fmt(first * 100, 3) + " cm to frame 1, typical " +
                              fmt(median * 100, 3) + " cm)");
  }
}

// 3. The joint track in the Z-up world in metres, at the file's rate (rounded to an integer
// rate when within 1e-4 of one).
JointTrack joint_track(const io::Bvh& bvh, const JointMap& map, const io::BvhPose& rest,
                       const World& world, const BvhClipOptions& options, RetargetReport& report) {
  JointTrack track;
  track.joints = map.track_joints;
  double fps = 1.0 / bvh.frame_time;
  if (std::abs(fps - std::round(fps)) < 1e-4 * fps) fps = std::round(fps);
  track.fps = fps;
  report.source_fps = fps;
  track.frames.resize(static_cast<std::size_t>(bvh.num_frames));
  io::BvhPose pose;
  for (int f = 0; f < bvh.num_frames; ++f) {
    io::bvh_forward_kinematics(bvh, bvh.frame(f), pose);
    auto& tf = track.frames[static_cast<std::size_t>(f)];
    tf.reserve(map.track_joints.size());
    for (int m : map.track_joints) tf.push_back(world.unit_scale * world.to_zup(map.at(pose, m)));
  }
  if (options.drop_reference_frame) drop_reference_frame(track, report);
  for (int m : map.track_joints)
    track.rest.push_back(world.unit_scale * world.to_zup(map.at(rest, m)));
  return track;
}

// 4. The fit's figures in the report.
void report_fit(RetargetResult& fit, int frames, RetargetReport& report) {
  report.frames = frames;
  report.body_scale = fit.body_scale;
  report.floor_shift = fit.floor_shift;
  report.floor_tilt = fit.floor_tilt;
  report.mean_error = fit.mean_error;
  report.max_error = fit.max_error;
  report.mean_direction_error = fit.mean_direction_error;
  report.max_direction_error = fit.max_direction_error;
  report.mean_iterations = fit.mean_iterations;
  report.planted_frames = fit.planted_frames;
  report.sole_height = std::move(fit.sole_height);
  report.planted = std::move(fit.planted);
  for (auto& w : fit.warnings) report.warnings.push_back(std::move(w));
}

}  // namespace

void validate(const BvhClipOptions& o) {
  const OptionCheck check("bvh");
  check.require(
      o.preset == "auto" || o.preset == "cmu" || o.preset == "static_root" || o.preset == "smplx",
      "preset", o.preset, "\"cmu\", \"static_root\", \"smplx\" or \"auto\"");
  check.non_negative("unit_scale", o.unit_scale, "m per unit (0: detect)");
  check.require(o.up_axis == "auto" || o.up_axis == "y" || o.up_axis == "z", "up_axis", o.up_axis,
                "\"y\", \"z\" or \"auto\"");
  check.positive("target_fps", o.target_fps, "frames/s");
  check.at_least("max_iterations", o.max_iterations, 1);
  check.non_negative("pose_prior", o.pose_prior);
  check.non_negative("body_scale", o.body_scale, "(0: measured)");
  check.positive("planted_speed", o.planted_speed, "m/s");
}

Clip bvh_to_clip(const io::Bvh& bvh, const body::BodyModel& model, const body::VertexGroups& groups,
                 const BvhClipOptions& options, RetargetReport* report_out) {
  RetargetReport report;
  const std::string& file = bvh.source;
  validate(options);
  if (bvh.num_frames < 1) throw InputError(file, "MOTION", "the file has no frames");

  // 1. Joint map.
  const JointMap map = map_joints(bvh, options, report);
  // 2. Up axis and units from the rest pose.
  const io::BvhPose rest = io::bvh_rest_pose(bvh);
  World world;
  world.up = up_axis(bvh, map, rest, options, report);
  report.up_axis = world.up;
  world.unit_scale = unit_scale(bvh, map, rest, world.up, options, report);
  report.unit_scale = world.unit_scale;
  // 3. Joint track; 4. fit, clip.
  const JointTrack track = joint_track(bvh, map, rest, world, options, report);
  RetargetOptions ro;
  ro.max_iterations = options.max_iterations;
  ro.pose_prior = options.pose_prior;
  ro.body_scale = options.body_scale;
  ro.floor = options.floor;
  ro.planted_speed = options.planted_speed;
  ro.level_floor = options.level_floor;
  RetargetResult fit = retarget_joint_track(model, options.betas, track, groups.soles, ro);
  report_fit(fit, static_cast<int>(track.frames.size()), report);

  Clip clip;
  clip.id = "bvh/" + std::filesystem::path(file).stem().string();
  clip.source = "bvh";
  clip.file = file;
  clip.fps = track.fps;
  clip.betas = options.betas;
  clip.frames = std::move(fit.frames);
  clip = resample_by_stride(clip, options.target_fps);
  validate(clip);
  for (const auto& w : report.warnings) log::warn(file, ": ", w);
  if (report_out) *report_out = std::move(report);
  return clip;
}

Clip load_bvh_clip(const std::string& path, const body::BodyModel& model,
                   const body::VertexGroups& groups, const BvhClipOptions& options,
                   RetargetReport* report) {
  return bvh_to_clip(io::read_bvh(path), model, groups, options, report);
}

Clip load_bvh_clip(const std::string& path, const body::BodyModel& model,
                   const BvhClipOptions& options, RetargetReport* report) {
  const io::Bvh bvh = io::read_bvh(path);  // parse errors before the vertex groups
  return bvh_to_clip(bvh, model, body::make_vertex_groups(model), options, report);
}

}  // namespace mogras::motion
