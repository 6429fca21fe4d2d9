#pragma once
// Biovision BVH motion files: reader (any channel layout), writer and forward kinematics.
// Grammar, accepted spellings, error messages and the conventions in full: docs/motion-bvh.md
// ("Parser"). In short: angles are degrees, in the file and in every function here; a joint's
// local rotation is the product of its rotation channels in the listed order (column vectors:
// intrinsic about the moving axes), its local translation OFFSET + its position channels;
// W_k = W_parent R_k, p_k = p_parent + W_parent t_k (roots: W_parent = I, p_parent = 0), and an
// End Site e of joint k is at p_k + W_k OFFSET_e. The rest pose is every channel at 0.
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
/// gives back the same hierarchy and values exactly. Error for a joint name that no BVH line
/// can carry (empty, a line break, blanks at either end, a final '{'; parse_bvh never
/// returns one).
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
