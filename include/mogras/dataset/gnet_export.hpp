#pragma once
// `mogras export OUTPUT.h5 -o EXPORT.h5`: the frames of a run's kept sequences in which the
// right hand stably grasps the object and the body does not intersect the scene, with the
// SMPL-X parameters, the object's identity and pose, a bird's-eye-view height image and the
// column-filled occupied voxel grid around the object - the training data of a learned grasp
// model (the MOGRAS paper's GNet++, appendix C.1). The rules are listed at GraspFrameRule and
// CropOptions; the file layout is docs/output-format.md, "Export file"; docs/dataset.md,
// "Export for learned grasp models".
//
// The scenes are not in the output file: each needed scene is rebuilt from the run's stored
// configuration (load, floor refinement, collision fields, as dataset/scene_stage.cpp does) and
// checked against /scenes before use. Ranks share the scenes in contiguous blocks of the scene
// order; the export file is written collectively and is identical for any rank count.
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "mogras/body/vertex_groups.hpp"
#include "mogras/core/error.hpp"
#include "mogras/dataset/scene_rebuild.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/geometry/ray_caster.hpp"
#include "mogras/geometry/voxel_grid.hpp"
#include "mogras/parallel/comm.hpp"
#include "mogras/scene/collision.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::dataset {

/// Which frames of a kept sequence are exported. A frame is exported iff all of:
/// - contact: at least `min_hand_contacts` of the frame's object-contact vertices (the output's
///   /sequence_contacts, within sequences.object_contact_band of the object) are right-hand
///   vertices (body::VertexGroups::hand), and at least `min_fingertips` right fingertips (a
///   vertex of the fingertip group in contact) are touching, or `palm_counts` and a right palm
///   vertex is in contact;
/// - held: the frame is in the grasp segment (segment 2, the held grasp pose), or the largest
///   speed of a right-hand vertex to the previous and to the next frame of the sequence is at
///   most `max_hand_speed` (both neighbours must exist);
/// - scene: the fraction of all body vertices in occupied voxels of the rebuilt scene's
///   collision grid (column-filled when the run's collision.column_fill is on) is at most
///   `max_inside_fraction` (0: no body vertex in an occupied voxel);
/// - distinct (when `distinct_poses`): its SMPL-X parameters differ from those of the previous
///   exported frame of the same sequence (the held grasp's copies are exported once).
struct GraspFrameRule {
  int min_hand_contacts = 10;
  int min_fingertips = 2;
  bool palm_counts = true;
  double max_hand_speed = 0.05;      ///< m/s
  double max_inside_fraction = 0.0;  ///< 1
  bool distinct_poses = true;
};

/// The crops around the object of a sequence (the object does not move during a sequence, so
/// its frames share one crop).
/// - BEV height image: `bev_pixels` x `bev_pixels` float32 pixels of side bev_size / bev_pixels
///   over the square of side `bev_size` centred on the object position (x, y); pixel [i][j]
///   (row i along +y, column j along +x) has its centre at
///   (x0 + (j + 0.5) s, y0 + (i + 0.5) s), x0 = object x - bev_size / 2 (y0 likewise). Its value
///   is the z of the first obstacle face (scene::is_collision_face, the faces the occupancy grid
///   is made of) hit by a ray cast straight down from z = `bev_top` to the floor plane z = 0,
///   0 if none (floor, or outside the scene). Heights are above the refined floor (z = 0).
/// - Voxel crop: nz x ny x nx uint8 (z slowest, x fastest), n = round(voxel_extent / h) per
///   axis with h the run's collision voxel size, on the scene's own voxel lattice: its min
///   corner is the grid node nearest to (object x - extent_x / 2, object y - extent_y / 2) and
///   the node at or below `voxel_z_min`. A crop voxel is 1 iff the scene grid voxel there or
///   any above it in its column is occupied (the paper's column fill, applied whatever the
///   run's collision.column_fill); 0 outside the scene grid in x or y.
struct CropOptions {
  double bev_size = 2.0;  ///< m
  int bev_pixels = 64;
  double bev_top = 2.5;                               ///< m
  std::array<double, 3> voxel_extent{2.0, 2.0, 2.0};  ///< m, x y z
  double voxel_z_min = 0.0;                           ///< m
};

struct ExportOptions {
  GraspFrameRule rule;
  CropOptions crop;
  std::string split = "all";  ///< "train", "val", "test" or "all"
  int deflate = 4;            ///< 0..9, the image and voxel datasets
  bool overwrite = false;
};

/// OptionCheck("export"): counts >= 0, speed and fraction finite and >= 0 (fraction <= 1),
/// sizes > 0, 1 <= bev_pixels <= 4096, deflate 0..9, split one of the four names.
void validate(const ExportOptions& options);

/// The export refuses its input (not a mogras output, no sequences, a scene that does not
/// rebuild as stored, a split without frames).
class ExportError : public mogras::Error {
 public:
  using mogras::Error::Error;
};

/// Right-hand contact of one frame (GraspFrameRule, contact).
struct HandContact {
  int hand_contacts = 0;  ///< right-hand vertices among the object contacts
  int fingertips = 0;     ///< right fingertips with a vertex in contact (0..5)
  bool palm = false;      ///< a right palm vertex in contact
};
/// `object_contacts` ascending (as stored); the groups' lists are sorted.
HandContact right_hand_contact(std::span<const std::uint32_t> object_contacts,
                               const body::VertexGroups& groups);
bool stable_contact(const HandContact& c, const GraspFrameRule& rule);

/// BEV height image around (cx, cy): bev_pixels^2 values, row-major (row i along +y).
std::vector<float> bev_height_image(const geometry::RayCaster& obstacles, double cx, double cy,
                                    const CropOptions& options);
/// x0, y0 of the BEV image (see CropOptions).
std::array<double, 2> bev_origin(double cx, double cy, const CropOptions& options);

struct VoxelCrop {
  std::array<int, 3> dims{0, 0, 0};   ///< nx, ny, nz
  std::array<int, 3> first{0, 0, 0};  ///< scene-grid index of crop voxel (0, 0, 0)
  Vec3d origin = Vec3d::Zero();       ///< min corner, m
  double voxel_size = 0;
  std::vector<std::uint8_t> data;  ///< nz x ny x nx, x fastest
};
/// The crop dims for voxel size h (at least 1 per axis).
std::array<int, 3> voxel_crop_dims(double h, const CropOptions& options);
/// The column-filled crop of `grid` around `object_position` (CropOptions).
VoxelCrop voxel_crop(const geometry::VoxelGrid& grid, const Vec3d& object_position,
                     const CropOptions& options);

struct ExportSummary {
  std::array<std::int64_t, 3> frames{0, 0, 0};     ///< exported, per split
  std::array<std::int64_t, 3> sequences{0, 0, 0};  ///< kept sequences with a frame, per split
  std::int64_t candidate_sequences = 0;            ///< kept sequences of the chosen split(s)
  std::int64_t scenes = 0;                         ///< scenes rebuilt
  /// Frames of the candidate sequences, and those failing each condition (in order: contact,
  /// held, scene, distinct; a frame counts under the first it fails).
  std::int64_t frames_seen = 0;
  std::array<std::int64_t, 4> rejected{0, 0, 0, 0};
  /// Wall seconds: all; reading the input, the catalogue and the body model; rebuilding the
  /// scenes, and selecting the frames and cutting the crops (both the maximum over ranks);
  /// writing the file.
  double seconds = 0, setup_seconds = 0, scene_seconds = 0, frame_seconds = 0, write_seconds = 0;
};

/// Reads `input` (a `mogras run` output), writes `output` (collective over `comm`; under a
/// temporary name, renamed when complete). Throws dataset::NotOutputError (output_info.hpp)
/// when `input` is not a mogras output, ExportError for the refusals above, ConfigError when
/// `output` exists and not options.overwrite. Every rank throws the same error class.
ExportSummary export_grasp_frames(const std::filesystem::path& input,
                                  const std::filesystem::path& output, const ExportOptions& options,
                                  const parallel::Comm& comm);

}  // namespace mogras::dataset
