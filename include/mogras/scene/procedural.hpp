#pragma once
// Built-in procedural indoor scenes: a rectangular room (tessellated floor, walls with doors
// and windows, optional ceiling and floor mats) furnished with tables, chairs, desks,
// counters, shelves, cabinets, dressers, nightstands, beds, sofas and small clutter, all built
// from boxes and cylinders. Floors are warped like real scans (tilt, low-frequency waves, an
// occasional step or ramp, sensor noise) and the warp is kept as ground truth.
//
// Everything is a pure function of (options, seed, index): a `RoomSpec` is drawn cheaply
// (no geometry, for load balancing), then `build_scene` tessellates it.
// See docs/scenes.md, "Procedural rooms".
#include <cstdint>
#include <string>
#include <vector>

#include "mogras/core/types.hpp"
#include "mogras/scene/floor_warp.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::scene {

struct Range {
  double lo = 0, hi = 0;
};

struct ProceduralOptions {
  Range room_x{3.0, 9.0};           ///< room extent along x, m
  Range room_y{3.0, 8.0};           ///< room extent along y, m
  Range room_height{2.4, 3.0};      ///< wall height, m
  double floor_spacing = 0.05;      ///< floor (and floor mat) grid spacing, m
  double wall_spacing = 0.08;       ///< wall and ceiling grid spacing, m
  double furniture_spacing = 0.04;  ///< box face / cylinder tessellation spacing, m
  double ceiling_probability = 0.3;
  double door_probability = 0.8;
  int max_windows = 2;
  double floor_mat_probability = 0.4;
  int min_furniture = 4;  ///< pieces or groups (a table with its chairs is one group)
  int max_furniture = 10;
  double max_coverage = 0.35;        ///< furniture footprint area / floor area
  double clearance = 0.5;            ///< free gap between furniture footprints, m
  double clutter_probability = 0.7;  ///< per top surface
  // Floor warp (z += height(x, y) on every vertex).
  Range offset{-0.1, 0.1};           ///< constant height, m
  double max_tilt_deg = 1.0;         ///< slope magnitude up to tan(max_tilt)
  int min_waves = 1, max_waves = 2;  ///< sinusoidal undulations
  Range wave_amplitude{0.01, 0.03};  ///< m
  Range wave_length{2.0, 6.0};       ///< m
  double step_probability = 0.3;     ///< rooms with a step or ramp
  Range step_height{0.01, 0.03};     ///< |height|, m (sign random)
  double ramp_probability = 0.5;     ///< a step is a ramp (smooth) rather than sharp
  Range ramp_width{0.2, 1.0};        ///< m
  Range noise_sigma{0.003, 0.005};   ///< Gaussian noise on every vertex z, m
  // Scan-like rooms (ScanNet v2 *_vh_clean_2 properties; off: the clean rooms, unchanged).
  bool scan_like = false;
  double scan_floor_spacing = 0.08;    ///< m: a decimated floor, ~160 vertices per m^2
  double unlabelled_fraction = 0.22;   ///< vertices relabelled 0 (in patches), at least
  Range floor_clutter{3, 8};           ///< floor-labelled boxes (cables, rugs, clutter) per room
  double mislabel_probability = 0.3;   ///< per furniture piece: its bottom labelled floor
  double mislabel_height = 0.3;        ///< m, up to which a mislabelled bottom is floor
  double door_hole_probability = 0.7;  ///< unscanned floor at the door
  double edge_hole_probability = 0.5;  ///< an unscanned band along one wall's floor
  double partial_probability = 0.3;    ///< a room cut by a vertical plane (55-85 % kept)
};

/// A box or a cylinder, in world coordinates before the floor warp. Its local frame has the
/// origin at the centre of the bottom face; it is rotated by `yaw` about +Z and placed at
/// `base`. Boxes span [-size/2, size/2] in x and y and [0, size.z] in z; cylinders have
/// radius size.x and height size.z.
struct Primitive {
  enum class Kind : std::uint8_t { box, cylinder };
  Kind kind = Kind::box;
  Vec3d base = Vec3d::Zero();
  double yaw = 0.0;
  Vec3d size = Vec3d::Zero();
  bool bottom_face = true;  ///< false for parts resting on the floor (scans do not see it)
  Label label = nyu40::otherprop;
  int instance = -1;  ///< index into RoomSpec::instances
};

/// A rectangular region of a wall relabelled as door or window. Walls are numbered 0: y = 0,
/// 1: x = size.x, 2: y = size.y, 3: x = 0; `u` runs along the wall counter-clockwise.
struct WallOpening {
  int wall = 0;
  double u0 = 0, u1 = 0, z0 = 0, z1 = 0;
  Label label = nyu40::door;
  int instance = -1;
};

/// An axis-aligned floor region labelled floor mat.
struct FloorMat {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int instance = -1;
};

/// A scan-like room's drawn defects (RoomSpec::scan), in room coordinates before the warp.
struct ScanDefects {
  bool enabled = false;
  struct Rect {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };
  std::vector<Rect> floor_holes;   ///< floor faces with their centroid inside are removed
  double unlabelled_fraction = 0;  ///< vertices relabelled 0, in patches of patch_radius
  double patch_radius = 0.3;       ///< m
  std::vector<int> mislabelled;    ///< instances whose bottom is labelled floor
  double mislabel_height = 0.3;    ///< m
  int cut_axis = -1;               ///< -1: complete; 0 / 1: faces with x / y beyond cut go
  double cut = 0;                  ///< m
  bool cut_high = true;            ///< remove the side above `cut` (else below)
};

struct RoomSpec {
  std::string id;  ///< "proc%04d_00"
  std::uint64_t seed = 0;
  int index = 0;
  Vec3d size = Vec3d::Zero();  ///< room x, y extents and wall height; floor spans [0, x] x [0, y]
  double floor_spacing = 0.05, wall_spacing = 0.08, furniture_spacing = 0.04;
  bool ceiling = false;
  std::vector<WallOpening> openings;
  std::vector<FloorMat> mats;
  std::vector<Primitive> primitives;
  std::vector<Instance> instances;  ///< raw label and NYU40 class of each object
  FloorWarp warp;                   ///< applied to every vertex; noise_sigma on every z
  ScanDefects scan;                 ///< scan_like rooms: holes, cut, label noise
};

/// Throws ConfigError "procedural scenes option <key> = <value>: expected <what>" unless:
/// room_x, room_y lo >= 2.5 m, room_height lo >= 2.2 m (every Range: lo <= hi, hi finite);
/// floor/wall/furniture_spacing in [0.005, 1] m; 0 <= min_furniture <= max_furniture;
/// 0 <= min_waves <= max_waves; max_windows >= 0; wave_amplitude, step_height, ramp_width,
/// noise_sigma lo >= 0; wave_length lo >= 0.1 m; offset lo >= -1000 m; max_tilt_deg in
/// [0, 45); max_coverage in (0, 1]; clearance >= 0 (finite); every probability in [0, 1].
void validate(const ProceduralOptions& opt);

/// Draws the room layout (no geometry). Throws ConfigError on invalid options (validate).
RoomSpec make_room_spec(const ProceduralOptions& opt, std::uint64_t seed, int index);
/// The number of vertices `build_scene(spec)` produces (exact; for a scan-like room the count
/// before holes and the cut remove faces, an upper bound), without building it.
std::size_t estimated_vertex_count(const RoomSpec& spec);
/// Tessellates the room: labels, instances, colours, warp and noise applied,
/// floor_truth = spec.warp, source "procedural".
Scene build_scene(const RoomSpec& spec);

}  // namespace mogras::scene
