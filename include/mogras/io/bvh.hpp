#pragma once
// Biovision BVH motion files: reader, writer and forward kinematics.
//
// Grammar (keywords and channel names case-insensitive, tokens separated by any blanks - spaces,
// tabs, CR, LF; blank lines anywhere; CRLF line endings):
//   HIERARCHY
//   ROOT <name> { OFFSET x y z  CHANNELS n c_1 .. c_n  <children> }
//   children: JOINT <name> { ... same as ROOT ... }  |  End Site { OFFSET x y z }
//   MOTION
//   Frames: N          ("Frames:" and N may also be written "Frames:N")
//   Frame Time: dt     (seconds per frame, > 0)
//   N lines of numbers, one line per frame (blank lines are skipped), each with exactly the
//   total channel count of values, in hierarchy order (depth first, as the joints appear).
// Several ROOTs are accepted (each a separate tree). A joint's CHANNELS line is required (n
// may be 0, at most 64) and must come right after its OFFSET; names are Xposition Yposition
// Zposition Xrotation Yrotation Zrotation in any order; a position channel may appear at most once
// per joint, rotation channels may repeat (e.g. a Z X Z Euler sequence). Joint names may contain
// spaces in some exporters: the name is the rest of the ROOT/JOINT line. End Sites keep their
// offset and have no channels. Values must be finite numbers.
//
// Forward kinematics (angles are degrees, in the file and in every function here):
//   local rotation   R_k = R_{c1}(a_1) R_{c2}(a_2) ... over the joint's rotation channels in
//                    the order listed (column vectors; equivalently intrinsic rotations about
//                    the moving axes in the listed order, or extrinsic in the reverse order);
//                    R_X(a) is the right-handed rotation by a degrees about +X, etc.
//   local translation t_k = OFFSET_k + (Xposition, Yposition, Zposition)  (missing ones 0)
//   world             W_k = W_parent R_k,   p_k = p_parent + W_parent t_k
//                    (for a root: W_parent = I, p_parent = 0).
//   End Site e of joint k: p_e = p_k + W_k OFFSET_e.
// So a joint's position is fixed by its parents' rotations; its own rotation moves its
// children. The rest pose is every channel at 0 (positions = summed offsets).
//
// Errors are mogras::InputError(file, "line L" or "frame F (line L)", what was expected).
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mogras/core/types.hpp"

namespace mogras::io {

enum class BvhChannel : std::uint8_t {
  kXposition = 0,
  kYposition = 1,
  kZposition = 2,
  kXrotation = 3,
  kYrotation = 4,
  kZrotation = 5,
};

/// "Xposition" ... "Zrotation".
std::string_view channel_name(BvhChannel c);
inline bool is_rotation(BvhChannel c) {
  return static_cast<int>(c) >= 3;
}
/// 0, 1, 2 for X, Y, Z.
inline int channel_axis(BvhChannel c) {
  return static_cast<int>(c) % 3;
}

struct BvhJoint {
  std::string name;
  int parent = -1;  ///< index in Bvh::joints; -1 for a ROOT
  Vec3d offset = Vec3d::Zero();
  std::vector<BvhChannel> channels;
  int first_channel = 0;  ///< column of its first channel in a frame's values
  int line = 0;           ///< line of its ROOT/JOINT keyword (1-based)
};

struct BvhEndSite {
  int parent = 0;  ///< joint index
  Vec3d offset = Vec3d::Zero();
};

struct Bvh {
  std::string source;            ///< file name, used in error messages
  std::vector<BvhJoint> joints;  ///< depth-first file order: parents before children
  std::vector<BvhEndSite> end_sites;
  int num_channels = 0;  ///< values per frame
  int num_frames = 0;
  double frame_time = 0.0;     ///< seconds
  std::vector<double> values;  ///< num_frames * num_channels, frame-major

  /// The values of frame f; throws mogras::Error if out of range.
  std::span<const double> frame(int f) const;
  /// Index of a joint by exact name, or -1.
  int find_joint(std::string_view name) const;
};

Bvh read_bvh(const std::filesystem::path& path);
/// Parses BVH text; `source` names it in errors.
Bvh parse_bvh(std::string_view text, const std::string& source);

/// BVH text of `bvh` (tabs, LF line endings, shortest round-trip numbers): parse_bvh of it
/// gives back the same hierarchy and values exactly.
std::string format_bvh(const Bvh& bvh);
/// Writes format_bvh via `<path>.tmp` and a rename.
void write_bvh(const std::filesystem::path& path, const Bvh& bvh);

/// World transforms of one frame.
struct BvhPose {
  std::vector<Vec3d> positions;  ///< per joint
  std::vector<Mat3d> rotations;  ///< W_k per joint
  std::vector<Vec3d> end_sites;  ///< per end site
};

/// Forward kinematics of channel values (num_channels of them) into `out`.
void bvh_forward_kinematics(const Bvh& bvh, std::span<const double> values, BvhPose& out);
/// Frame f (0-based); throws mogras::Error if out of range.
BvhPose bvh_frame_pose(const Bvh& bvh, int f);
/// The rest pose (every channel 0).
BvhPose bvh_rest_pose(const Bvh& bvh);

/// Rotation of a sequence of rotation channels with angles in degrees, R = R_{c1} R_{c2} ...
Mat3d bvh_rotation(std::span<const BvhChannel> rotation_channels, std::span<const double> degrees);
/// Inverse for three distinct rotation axes (Tait-Bryan): angles in degrees with
/// bvh_rotation(channels, angles) == R; the middle angle in [-90, 90].
std::array<double, 3> bvh_euler_degrees(const Mat3d& R, const std::array<BvhChannel, 3>& channels);

}  // namespace mogras::io
