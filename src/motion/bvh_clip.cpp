#include "mogras/motion/bvh_clip.hpp"

#include <algorithm>
#include <array>
#include <cctype>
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
// 1. Joint map: BVH joint -> SMPL-X body joint (0..21) from a name preset or the topology map,
//    overridden by options.joint_map. Names are compared as keys (name_key): the part after a
//    namespace prefix up to ':', case-insensitive, separators removed, a side marker (Left/
//    Right prefix or suffix, l_/_L, CMU's LHipJoint) split off. The pelvis, both hips, knees
//    and ankles must be mapped.
//      "cmu"         Hips, LeftUpLeg/LeftLeg/LeftFoot/LeftToeBase, Spine -> spine1,
//                    Spine1 -> spine3, Neck1 -> neck, Head, LeftArm/LeftForeArm/LeftHand
//                    (and Right*). LHipJoint, LowerBack, Neck, LeftShoulder, fingers are
//                    unmapped: they sit on other joints' positions (zero offsets).
//      "mixamo"      (alias "static_root") Hips, Spine/Spine1/Spine2 -> spine1/2/3, Neck,
//                    Head, LeftShoulder -> collar, LeftArm, LeftForeArm, LeftHand, LeftUpLeg,
//                    LeftLeg, LeftFoot, LeftToeBase or LeftToe.
//      "humanik"     MotionBuilder/HumanIK: as mixamo, but Spine, Spine1 .. Spine9 spread
//                    over spine1..3 (first, middle, last).
//      "upperleg"    Hips, Spine, Chest (UpperChest), Neck, Head, Shoulder_L, UpperArm_L,
//                    LowerArm_L, Hand_L, UpperLeg_L, LowerLeg_L, Foot_L, Toes_L (and Unity's
//                    LeftUpperLeg ... spelling).
//      "smplx"       SMPL-X's own joint names (pelvis, left_hip, ...).
//      "topology"    from the rest pose (TopologyMap): pelvis = the first joint below the
//                    root with several children; trunk = its branch reaching highest, legs =
//                    the two others reaching lowest; along the chain to each leg's lowest
//                    point hip/knee/ankle where the two longest consecutive segments are, the
//                    foot after; left = up x (toes - ankles) (+X if the feet show no
//                    forward); arms = the chains to the trunk's points farthest left and
//                    right, shoulder/elbow/wrist likewise, the collar before; spine joints up
//                    to the arm branch point (spine3), then neck and head.
//      "auto"        every name preset (smplx, cmu, mixamo, humanik, upperleg) scored by
//                    (required joints mapped, mapped joints at distinct rest positions,
//                    branch points that agree: pelvis where the legs meet, spine3 where the
//                    arms meet), the best taken (ties: the earlier); if it lacks a required
//                    joint, the topology map. RetargetReport::map_choice says which.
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

// ---- 1. Joint map ----

// A joint name reduced for matching: the part after a namespace prefix up to ':'
// ("mixamorig:", "Character1:"), lower case, a side marker taken off (a Left/Right prefix or
// suffix, an l/r prefix or suffix set off by a separator as in "l_hip" or "UpperLeg_L", or a
// capital L/R before another capital as in CMU's "LHipJoint"), and the separators _ - . and
// blanks removed.
struct NameKey {
  char side = 0;  ///< 'l', 'r' or 0
  std::string core;
  bool operator==(const NameKey&) const = default;
};

bool is_separator(char c) {
  return c == '_' || c == '-' || c == '.' || c == ' ' || c == '\t';
}

NameKey name_key(std::string_view name) {
  const auto colon = name.rfind(':');
  if (colon != std::string_view::npos) name = name.substr(colon + 1);
  std::string t;
  for (char c : name) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::string_view s = t;
  auto starts = [&](std::string_view p) { return s.size() > p.size() && s.starts_with(p); };
  auto ends = [&](std::string_view p) { return s.size() > p.size() && s.ends_with(p); };
  NameKey k;
  std::string_view rest = s;
  const std::size_t n = s.size();
  if (starts("left")) {
    k.side = 'l';
    rest = s.substr(4);
  } else if (starts("right")) {
    k.side = 'r';
    rest = s.substr(5);
  } else if (ends("left")) {
    k.side = 'l';
    rest = s.substr(0, n - 4);
  } else if (ends("right")) {
    k.side = 'r';
    rest = s.substr(0, n - 5);
  } else if (n > 2 && (s[0] == 'l' || s[0] == 'r') && is_separator(s[1])) {
    k.side = s[0];
    rest = s.substr(2);
  } else if (n > 2 && (s[n - 1] == 'l' || s[n - 1] == 'r') && is_separator(s[n - 2])) {
    k.side = s[n - 1];
    rest = s.substr(0, n - 2);
  } else if (n > 2 && (name[0] == 'L' || name[0] == 'R') &&
             std::isupper(static_cast<unsigned char>(name[1]))) {
    k.side = s[0];
    rest = s.substr(1);
  }
  for (char c : rest)
    if (!is_separator(c)) k.core += c;
  return k;
}

/// One name of a preset: a BVH joint whose key is (side, core) maps to `target`, which is a
/// full SMPL-X name for an unsided entry and gets "left_"/"right_" for a sided one.
struct PresetEntry {
  std::string_view core;
  std::string_view target;
  bool sided = false;
};
using Preset = std::vector<PresetEntry>;

// Hips, legs, arms and head in HumanIK-style names (CMU, Mixamo, MotionBuilder).
Preset humanik_limbs(std::initializer_list<PresetEntry> extra) {
  Preset p = {{"hips", "pelvis"},        {"upleg", "hip", true},     {"leg", "knee", true},
              {"foot", "ankle", true},   {"toebase", "foot", true},  {"head", "head"},
              {"arm", "shoulder", true}, {"forearm", "elbow", true}, {"hand", "wrist", true}};
  p.insert(p.end(), extra.begin(), extra.end());
  return p;
}

// The presets auto tries, in its tie order; "static_root" is another name of "mixamo".
constexpr std::array<std::string_view, 5> kAutoPresets = {"smplx", "cmu", "mixamo", "humanik",
                                                          "upperleg"};

const Preset& preset_table(std::string_view name) {
  // CMU: two spine joints and Neck1 above a short Neck (LHipJoint, LowerBack, Neck and
  // LeftShoulder sit on other joints' positions and stay unmapped).
  static const Preset cmu =
      humanik_limbs({{"spine", "spine1"}, {"spine1", "spine3"}, {"neck1", "neck"}});
  // Mixamo (and static-root rigs with Mixamo-like names): three spine joints, collars, toes.
  static const Preset mixamo = humanik_limbs({{"toe", "foot", true},
                                              {"spine", "spine1"},
                                              {"spine1", "spine2"},
                                              {"spine2", "spine3"},
                                              {"neck", "neck"},
                                              {"shoulder", "collar", true}});
  // MotionBuilder / HumanIK: Spine, Spine1 .. Spine9 spread over spine1..3 (spine_chain).
  static const Preset humanik =
      humanik_limbs({{"toe", "foot", true}, {"neck", "neck"}, {"shoulder", "collar", true}});
  // UpperLeg_L style (and Unity-like LeftUpperLeg): Spine, Chest (UpperChest), Shoulder_L ...
  static const Preset upperleg = {{"hips", "pelvis"},
                                  {"upperleg", "hip", true},
                                  {"lowerleg", "knee", true},
                                  {"foot", "ankle", true},
                                  {"toes", "foot", true},
                                  {"toe", "foot", true},
                                  {"toebase", "foot", true},
                                  {"spine", "spine1"},
                                  {"upperchest", "spine3"},
                                  {"chest", "spine3"},
                                  {"chest", "spine2"},
                                  {"neck", "neck"},
                                  {"head", "head"},
                                  {"shoulder", "collar", true},
                                  {"upperarm", "shoulder", true},
                                  {"lowerarm", "elbow", true},
                                  {"hand", "wrist", true}};
  // SMPL-X's own names.
  static const Preset smplx = {
      {"pelvis", "pelvis"},     {"hip", "hip", true},       {"knee", "knee", true},
      {"ankle", "ankle", true}, {"foot", "foot", true},     {"spine1", "spine1"},
      {"spine2", "spine2"},     {"spine3", "spine3"},       {"neck", "neck"},
      {"head", "head"},         {"collar", "collar", true}, {"shoulder", "shoulder", true},
      {"elbow", "elbow", true}, {"wrist", "wrist", true}};
  if (name == "cmu") return cmu;
  if (name == "mixamo" || name == "static_root") return mixamo;
  if (name == "humanik") return humanik;
  if (name == "upperleg") return upperleg;
  return smplx;
}

constexpr std::size_t kMapSize = body::kNumBodyJoints + 1;  // pelvis and the 21 body joints
using ModelToBvh = std::array<int, kMapSize>;               // model joint -> BVH joint or -1

ModelToBvh unmapped() {
  ModelToBvh m;
  m.fill(-1);
  return m;
}

// The map of a name preset: every entry takes the first BVH joint (file order) with its key
// that is not mapped yet, unless its SMPL-X joint already has one (earlier entries win).
ModelToBvh preset_map(const io::Bvh& bvh, const std::vector<NameKey>& keys,
                      std::string_view preset) {
  ModelToBvh bvh_of = unmapped();
  std::vector<bool> used(bvh.joints.size(), false);
  auto take = [&](const NameKey& key, const std::string& target) {
    const int m = body::joint_index(target);
    if (bvh_of[static_cast<std::size_t>(m)] >= 0) return;
    for (std::size_t b = 0; b < keys.size(); ++b)
      if (!used[b] && keys[b] == key) {
        bvh_of[static_cast<std::size_t>(m)] = static_cast<int>(b);
        used[b] = true;
        return;
      }
  };
  for (const PresetEntry& e : preset_table(preset)) {
    if (!e.sided) {
      take({0, std::string(e.core)}, std::string(e.target));
      continue;
    }
    take({'l', std::string(e.core)}, "left_" + std::string(e.target));
    take({'r', std::string(e.core)}, "right_" + std::string(e.target));
  }
  if (preset == "humanik") {
    // Spine, Spine1 .. Spine9 in number order: the first is spine1, the last spine3, the
    // middle one spine2.
    std::vector<int> chain;
    for (int n = 0; n <= 9; ++n) {
      const NameKey key{0, n == 0 ? std::string("spine") : "spine" + std::to_string(n)};
      for (std::size_t b = 0; b < keys.size(); ++b)
        if (!used[b] && keys[b] == key) {
          chain.push_back(static_cast<int>(b));
          break;
        }
    }
    const std::size_t k = chain.size();
    if (k >= 1) bvh_of[body::kSpine1] = chain.front();
    if (k >= 2) bvh_of[body::kSpine3] = chain.back();
    if (k >= 3) bvh_of[body::kSpine2] = chain[k / 2];
  }
  return bvh_of;
}

// The joints every map needs: pelvis, hips, knees, ankles.
constexpr std::array<int, 7> kRequired = {body::kPelvis,    body::kLeftHip,   body::kRightHip,
                                          body::kLeftKnee,  body::kRightKnee, body::kLeftAnkle,
                                          body::kRightAnkle};

int required_mapped(const ModelToBvh& bvh_of) {
  int n = 0;
  for (int m : kRequired) n += bvh_of[static_cast<std::size_t>(m)] >= 0;
  return n;
}

/// Tolerance for "the same rest position": 1e-6 of the rest pose's extent.
double position_tolerance(const io::BvhPose& rest) {
  Vec3d lo = Vec3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3d& p : rest.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (const Vec3d& p : rest.end_sites) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double d = rest.positions.empty() ? 0.0 : (hi - lo).norm();
  return 1e-6 * (d > 0 ? d : 1.0);
}

// Lowest common ancestor of two BVH joints.
int common_ancestor(const io::Bvh& bvh, int a, int b) {
  std::vector<bool> up(bvh.joints.size(), false);
  for (int j = a; j >= 0; j = bvh.joints[static_cast<std::size_t>(j)].parent)
    up[static_cast<std::size_t>(j)] = true;
  for (int j = b; j >= 0; j = bvh.joints[static_cast<std::size_t>(j)].parent)
    if (up[static_cast<std::size_t>(j)]) return j;
  return -1;
}

/// How well a map fits a skeleton, compared lexicographically: required joints mapped, mapped
/// joints at distinct rest positions (a joint sitting on another mapped joint gives a
/// zero-length segment and does not count), and branch points that agree (the pelvis where
/// the legs meet, spine3 where the arms meet).
std::array<int, 3> map_score(const io::Bvh& bvh, const io::BvhPose& rest, double tol,
                             const ModelToBvh& bvh_of) {
  auto pos = [&](int b) { return rest.positions[static_cast<std::size_t>(b)]; };
  int distinct = 0;
  for (std::size_t m = 0; m < kMapSize; ++m) {
    if (bvh_of[m] < 0) continue;
    bool alone = true;
    for (std::size_t n = 0; n < kMapSize && alone; ++n)
      alone = n == m || bvh_of[n] < 0 || (pos(bvh_of[n]) - pos(bvh_of[m])).norm() > tol;
    distinct += alone;
  }
  int branches = 0;
  auto agrees = [&](int at, int a, int b) {
    const int x = bvh_of[static_cast<std::size_t>(at)], ja = bvh_of[static_cast<std::size_t>(a)],
              jb = bvh_of[static_cast<std::size_t>(b)];
    if (x < 0 || ja < 0 || jb < 0) return false;
    const int c = common_ancestor(bvh, ja, jb);
    return c >= 0 && (pos(c) - pos(x)).norm() <= tol;
  };
  branches += agrees(body::kPelvis, body::kLeftHip, body::kRightHip);
  branches += agrees(body::kSpine3, body::kLeftShoulder, body::kRightShoulder);
  return {required_mapped(bvh_of), distinct, branches};
}

// ---- The topology map (docs/motion-bvh.md, "Topology") ----

class TopologyMap {
 public:
  TopologyMap(const io::Bvh& bvh, const io::BvhPose& rest, double tol)
      : bvh_(bvh), rest_(rest), tol_(tol), children_(bvh.joints.size()) {
    for (std::size_t j = 0; j < bvh.joints.size(); ++j)
      if (bvh.joints[j].parent >= 0)
        children_[static_cast<std::size_t>(bvh.joints[j].parent)].push_back(static_cast<int>(j));
    for (std::size_t j = 0; j < bvh.joints.size(); ++j)
      points_.push_back({rest.positions[j], static_cast<int>(j)});
    for (std::size_t e = 0; e < bvh.end_sites.size(); ++e)
      points_.push_back({rest.end_sites[e], bvh.end_sites[e].parent});
  }

  /// Throws InputError when the skeleton is not an ordinary humanoid.
  ModelToBvh map(const std::string& up_option, std::string& note) {
    ModelToBvh bvh_of = unmapped();
    if (bvh_.joints.empty()) fail("the file has no joints");
    // Pelvis: the first joint below the root with more than one child joint.
    int pelvis = 0;
    while (children_[static_cast<std::size_t>(pelvis)].size() == 1)
      pelvis = children_[static_cast<std::size_t>(pelvis)][0];
    const auto& kids = children_[static_cast<std::size_t>(pelvis)];
    if (kids.empty())
      fail("no joint has two or more child joints (a pelvis needs two legs and a trunk)");
    if (kids.size() < 3)
      fail("the first joint with several child joints, '" + name(pelvis) + "', has " +
           std::to_string(kids.size()) + " (a pelvis needs two legs and a trunk)");
    const Vec3d P = pos(pelvis);
    // Branch of every joint: the pelvis child above it, or -1.
    std::vector<int> branch(bvh_.joints.size(), -1);
    for (std::size_t j = 0; j < bvh_.joints.size(); ++j) {
      const int p = bvh_.joints[j].parent;
      if (p == pelvis)
        branch[j] = static_cast<int>(j);
      else if (p >= 0)
        branch[j] = branch[static_cast<std::size_t>(p)];
    }
    auto reach = [&](int kid, const Vec3d& dir) {  // farthest point of a branch along dir
      double r = -std::numeric_limits<double>::infinity();
      for (const auto& pt : points_)
        if (branch[static_cast<std::size_t>(pt.owner)] == kid) r = std::max(r, (pt.p - P).dot(dir));
      return r;
    };
    // Up axis: as set, or the one of Y, Z along which the second-deepest branch (a leg) reaches
    // farthest below the pelvis.
    int ua = up_option == "z" ? 2 : 1;
    if (up_option == "auto") {
      double best = -std::numeric_limits<double>::infinity();
      for (int a : {1, 2}) {
        double first = -std::numeric_limits<double>::infinity(), second = first;
        for (int kid : kids) {
          const double r = reach(kid, -Vec3d::Unit(a));
          second = std::max(second, std::min(first, r));
          first = std::max(first, r);
        }
        if (second > best) {
          best = second;
          ua = a;
        }
      }
    }
    const Vec3d U = Vec3d::Unit(ua);
    // Trunk: the branch reaching highest; legs: the two others reaching lowest.
    int trunk = kids[0];
    for (int kid : kids)
      if (reach(kid, U) > reach(trunk, U)) trunk = kid;
    std::vector<int> legs;
    for (int kid : kids)
      if (kid != trunk) legs.push_back(kid);
    std::stable_sort(legs.begin(), legs.end(),
                     [&](int a, int b) { return reach(a, -U) > reach(b, -U); });
    legs.resize(2);
    if (!(reach(legs[1], -U) > tol_))
      fail("'" + name(pelvis) + "' has no two branches going down (legs)");
    // Each leg: the chain from the pelvis to its lowest point; hip, knee, ankle where the two
    // longest consecutive segments are (thigh and shin), the foot after the ankle.
    struct Leg {
      int hip = -1, knee = -1, ankle = -1, foot = -1;
      Vec3d end;
    };
    std::array<Leg, 2> leg;
    double leg_length = 0;
    for (std::size_t s = 0; s < 2; ++s) {
      const Point* low = nullptr;
      for (const auto& pt : points_)
        if (branch[static_cast<std::size_t>(pt.owner)] == legs[s] &&
            (!low || pt.p.dot(U) < low->p.dot(U) - tol_))
          low = &pt;
      const std::vector<int> c = distinct(path(pelvis, low->owner));
      const int i = longest_pair(c);
      if (i < 0)
        fail("the leg chain from '" + name(pelvis) + "' to '" + name(low->owner) +
             "' has fewer than three joints (hip, knee, ankle)");
      leg[s] = {
          c[static_cast<std::size_t>(i - 1)], c[static_cast<std::size_t>(i)],
          c[static_cast<std::size_t>(i + 1)],
          static_cast<std::size_t>(i + 2) < c.size() ? c[static_cast<std::size_t>(i + 2)] : -1,
          low->p};
      if (leg[s].foot >= 0) leg[s].end = pos(leg[s].foot);
      leg_length = std::max(leg_length, (pos(leg[s].hip) - pos(leg[s].knee)).norm() +
                                            (pos(leg[s].knee) - pos(leg[s].ankle)).norm());
    }
    // Left: up x forward, forward from the ankles to the toes; +X if the feet show none.
    Vec3d F = Vec3d::Zero();
    for (const Leg& l : leg) {
      const Vec3d v = l.end - pos(l.ankle);
      F += v - v.dot(U) * U;
    }
    Vec3d L = Vec3d::UnitX();
    std::string left_from = "left +X (the feet show no forward direction)";
    if (F.norm() > 1e-3 * leg_length) {
      L = U.cross(F).normalized();
      left_from = "left = up x toes";
    }
    const double side = (pos(leg[0].hip) - pos(leg[1].hip)).dot(L);
    if (std::abs(side) <= tol_) fail("the two hips are not apart sideways in the rest pose");
    const Leg& lleg = side > 0 ? leg[0] : leg[1];
    const Leg& rleg = side > 0 ? leg[1] : leg[0];
    auto set = [&](int m, int b) {
      if (b >= 0) bvh_of[static_cast<std::size_t>(m)] = b;
    };
    set(body::kPelvis, pelvis);
    set(body::kLeftHip, lleg.hip);
    set(body::kLeftKnee, lleg.knee);
    set(body::kLeftAnkle, lleg.ankle);
    set(body::kLeftFoot, lleg.foot);
    set(body::kRightHip, rleg.hip);
    set(body::kRightKnee, rleg.knee);
    set(body::kRightAnkle, rleg.ankle);
    set(body::kRightFoot, rleg.foot);
    // Trunk: the chain to its highest point (the head); arms: the chains to its points farthest
    // left and right (the hands), branching off the trunk chain.
    const Point* top = nullptr;
    const Point* lhand = nullptr;
    const Point* rhand = nullptr;
    for (const auto& pt : points_) {
      if (branch[static_cast<std::size_t>(pt.owner)] != trunk) continue;
      if (!top || pt.p.dot(U) > top->p.dot(U) + tol_) top = &pt;
      if (!lhand || (pt.p - P).dot(L) > (lhand->p - P).dot(L) + tol_) lhand = &pt;
      if (!rhand || (pt.p - P).dot(L) < (rhand->p - P).dot(L) - tol_) rhand = &pt;
    }
    const std::vector<int> spine_path = path(pelvis, top->owner);
    std::vector<int> kept;  // spine_path index -> index of its representative in `spine`
    const std::vector<int> spine = distinct(spine_path, &kept);
    int arms_at = -1, arms = 0;  // index in `spine` of the (highest) arm branch point
    for (int s = 0; s < 2; ++s) {
      const Point* hand = s == 0 ? lhand : rhand;
      if ((s == 0 ? 1 : -1) * (hand->p - P).dot(L) < 0.2 * leg_length) continue;
      const std::vector<int> arm_path = path(pelvis, hand->owner);
      std::size_t c = 0;
      while (c < arm_path.size() && c < spine_path.size() && arm_path[c] == spine_path[c]) ++c;
      if (c == arm_path.size()) continue;  // the hand is on the trunk chain
      std::vector<int> chain = {spine_path[c - 1]};
      chain.insert(chain.end(), arm_path.begin() + static_cast<std::ptrdiff_t>(c), arm_path.end());
      const std::vector<int> a = distinct(chain);
      const int i = longest_pair(a);
      if (i < 0) continue;
      const bool l = s == 0;
      set(l ? body::kLeftShoulder : body::kRightShoulder, a[static_cast<std::size_t>(i - 1)]);
      set(l ? body::kLeftElbow : body::kRightElbow, a[static_cast<std::size_t>(i)]);
      set(l ? body::kLeftWrist : body::kRightWrist, a[static_cast<std::size_t>(i + 1)]);
      if (i >= 3)
        set(l ? body::kLeftCollar : body::kRightCollar, a[static_cast<std::size_t>(i - 2)]);
      arms_at = std::max(arms_at, kept[c - 1]);
      ++arms;
    }
    // Spine joints: those above the pelvis up to the arm branch point (one: spine3; two or more:
    // the first spine1, the last spine3, the middle one spine2); the next two are neck and head.
    // Without arms the last two joints of the trunk chain are neck and head.
    const int k = static_cast<int>(spine.size());
    const int b = arms_at >= 0 ? arms_at : k - 3;
    auto at = [&](int i) { return spine[static_cast<std::size_t>(i)]; };
    if (b >= 1) set(body::kSpine3, at(b));
    if (b >= 2) set(body::kSpine1, at(1));
    if (b >= 3) set(body::kSpine2, at(1 + (b - 1) / 2));
    if (b >= 0 && b + 1 < k) set(body::kNeck, at(b + 1));
    if (b >= 0 && b + 2 < k) set(body::kHead, at(b + 2));
    note = "pelvis '" + name(pelvis) + "', legs '" + name(lleg.hip) + "' (left) and '" +
           name(rleg.hip) + "', " + std::to_string(arms) + " arms, up +" + (ua == 1 ? "Y" : "Z") +
           ", " + left_from;
    return bvh_of;
  }

 private:
  struct Point {
    Vec3d p;
    int owner;  ///< the joint, or an end site's joint
  };
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(bvh_.source, "HIERARCHY", "topology map: " + what);
  }
  const std::string& name(int j) const { return bvh_.joints[static_cast<std::size_t>(j)].name; }
  const Vec3d& pos(int j) const { return rest_.positions[static_cast<std::size_t>(j)]; }
  // Joints from `from` down to `to` (inclusive).
  std::vector<int> path(int from, int to) const {
    std::vector<int> p;
    for (int j = to; j >= 0; j = bvh_.joints[static_cast<std::size_t>(j)].parent) {
      p.push_back(j);
      if (j == from) break;
    }
    std::reverse(p.begin(), p.end());
    return p;
  }
  // The chain without joints on the previous kept joint's rest position (zero offsets).
  std::vector<int> distinct(const std::vector<int>& chain, std::vector<int>* kept = nullptr) const {
    std::vector<int> out;
    for (int j : chain) {
      if (out.empty() || (pos(j) - pos(out.back())).norm() > tol_) out.push_back(j);
      if (kept) kept->push_back(static_cast<int>(out.size()) - 1);
    }
    return out;
  }
  // The index i (2 <= i <= size - 2) where segments i-1 -> i and i -> i+1 are longest together
  // (the first on ties), or -1: the knee or elbow, with c[0] the chain's start.
  int longest_pair(const std::vector<int>& c) const {
    int best = -1;
    double best_len = -1;
    for (std::size_t i = 2; i + 1 < c.size(); ++i) {
      const double len = (pos(c[i]) - pos(c[i - 1])).norm() + (pos(c[i + 1]) - pos(c[i])).norm();
      if (len > best_len + tol_) {
        best_len = len;
        best = static_cast<int>(i);
      }
    }
    return best;
  }

  const io::Bvh& bvh_;
  const io::BvhPose& rest_;
  double tol_;
  std::vector<std::vector<int>> children_;
  std::vector<Point> points_;
};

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

// options.joint_map's overrides on a map: exact BVH names; "" or "none" unmaps; an override
// replaces the map's source of its SMPL-X joint; two overrides onto one joint are an error.
void apply_overrides(const io::Bvh& bvh, const BvhClipOptions& options, ModelToBvh& bvh_of) {
  const std::string& file = bvh.source;
  std::vector<int> model_of(bvh.joints.size(), -1);
  for (std::size_t m = 0; m < kMapSize; ++m)
    if (bvh_of[m] >= 0) model_of[static_cast<std::size_t>(bvh_of[m])] = static_cast<int>(m);
  auto assign = [&](int b, int m) {
    if (bvh_of[static_cast<std::size_t>(m)] >= 0 && bvh_of[static_cast<std::size_t>(m)] != b)
      throw ConfigError(
          "bvh joint map (joint_map): SMPL-X joint '" + std::string(body::joint_name(m)) +
          "' is mapped from two BVH joints, '" +
          bvh.joints[static_cast<std::size_t>(bvh_of[static_cast<std::size_t>(m)])].name +
          "' and '" + bvh.joints[static_cast<std::size_t>(b)].name + "'");
    bvh_of[static_cast<std::size_t>(m)] = b;
    model_of[static_cast<std::size_t>(b)] = m;
  };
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
    assign(b, *m);
    from_map[static_cast<std::size_t>(b)] = true;
  }
}

// 1. Joint map: a name preset (or the best one for "auto") or the topology map, then
// options.joint_map's overrides; report.map_choice says which in one line.
JointMap map_joints(const io::Bvh& bvh, const io::BvhPose& rest, const BvhClipOptions& options,
                    RetargetReport& report) {
  const std::string& file = bvh.source;
  std::vector<NameKey> keys;
  for (const auto& j : bvh.joints) keys.push_back(name_key(j.name));
  const double tol = position_tolerance(rest);
  std::string preset = options.preset, choice;
  ModelToBvh bvh_of = unmapped();
  auto topology = [&](std::string& note) {
    ModelToBvh m = TopologyMap(bvh, rest, tol).map(options.up_axis, note);
    apply_overrides(bvh, options, m);
    return m;
  };
  if (preset == "topology") {
    std::string note;
    bvh_of = topology(note);
    choice = "topology (as set: " + note + ")";
  } else if (preset != "auto") {
    bvh_of = preset_map(bvh, keys, preset);
    apply_overrides(bvh, options, bvh_of);
    choice = "preset " + preset + " (as set)";
  } else {
    // The best name preset: most required joints, then most joints at distinct positions,
    // then most agreeing branch points; ties go to the earlier in kAutoPresets.
    std::array<int, 3> best_score = {-1, -1, -1};
    std::string scores;
    for (std::string_view name : kAutoPresets) {
      ModelToBvh m = preset_map(bvh, keys, name);
      apply_overrides(bvh, options, m);
      const auto score = map_score(bvh, rest, tol, m);
      scores += (scores.empty() ? "" : ", ") + std::string(name) + " " + std::to_string(score[0]) +
                "/" + std::to_string(score[1]);
      if (score > best_score) {
        best_score = score;
        preset = name;
        bvh_of = m;
      }
    }
    if (best_score[0] == static_cast<int>(kRequired.size())) {
      choice = "preset " + preset + " (auto; required/distinct joints: " + scores + ")";
    } else {
      std::string note;
      try {
        bvh_of = topology(note);
      } catch (const InputError& e) {
        throw InputError(file, "HIERARCHY",
                         "no joint-name preset maps the pelvis, hips, knees and ankles (best " +
                             preset + " with " + std::to_string(best_score[0]) + " of them), and " +
                             e.reason() + "; set the preset or map the joints with joint_map");
      }
      choice =
          "topology (auto: no joint-name preset maps the pelvis, hips, knees and ankles, "
          "best " +
          preset + " with " + std::to_string(best_score[0]) + " of 7; " + note + ")";
      preset = "topology";
    }
  }
  for (int m : kRequired) {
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
  const std::size_t overrides = options.joint_map.size();
  report.map_choice = "joint map: " + choice + ", " + std::to_string(report.mapped_joints) +
                      " joints mapped" +
                      (overrides ? " (" + std::to_string(overrides) + " joint_map entries)" : "");
  map.preset = std::move(preset);
  map.bvh_of.assign(bvh_of.begin(), bvh_of.end());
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
      o.preset == "auto" || o.preset == "topology" || o.preset == "static_root" ||
          std::find(kAutoPresets.begin(), kAutoPresets.end(), o.preset) != kAutoPresets.end(),
      "preset", o.preset,
      "\"cmu\", \"mixamo\", \"static_root\", \"humanik\", \"upperleg\", "
      "\"smplx\", \"topology\" or \"auto\"");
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

  // 1. Joint map (from the names, or the rest pose's topology).
  const io::BvhPose rest = io::bvh_rest_pose(bvh);
  const JointMap map = map_joints(bvh, rest, options, report);
  if (map.preset == "topology")
    report.warnings.insert(report.warnings.begin(), report.map_choice);
  else
    log::info(file, ": ", report.map_choice);
  // 2. Up axis and units from the rest pose.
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

BvhJointMap map_bvh_joints(const io::Bvh& bvh, const BvhClipOptions& options) {
  validate(options);
  RetargetReport report;
  map_joints(bvh, io::bvh_rest_pose(bvh), options, report);  // fills report
  return {std::move(report.preset), std::move(report.map_choice), std::move(report.joint_map)};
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
