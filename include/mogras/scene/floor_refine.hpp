#pragma once
// Floor refinement (paper section 3.2): windowed piecewise-rigid ICP of the floor-labelled
// vertices (labels 2, 20) against the plane z = 0, blended smoothly over the whole scene.
// Phases: 1. optional coarse alignment (one robust plane fit of the whole floor, removed by an
// exact rigid motion when tilted); 2. one 3-DOF robust ICP per window of a regular grid
// (Tukey or Huber weights, area-weighted, started at the lower surface); 3. harmonic
// interpolation of the windows that cannot be fitted, and the never-worse safeguard;
// 4. every vertex moved by the bilinear blend of the window transforms (floor heights, or the
// twists in the Lie algebra).
// refine_floor is the optimised implementation (src/scene/floor_refine.cpp), refine_floor_ref
// the reference (floor_refine_ref.cpp); both share floor_refine_shared.cpp.
// See docs/scenes.md, "Floor refinement".
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mogras/core/types.hpp"
#include "mogras/scene/scene.hpp"

namespace mogras::scene {

/// Robust weights of the ICP residuals.
enum class RobustLoss { tukey, huber };
/// How the window transforms are applied between window centres: `vertical` subtracts the
/// blended window floor planes from z; `rigid` applies the exponential of the blended twists.
enum class FloorBlend { vertical, rigid };

/// "tukey" / "huber", "vertical" / "rigid" (the configuration's spelling).
const char* to_string(RobustLoss loss);
const char* to_string(FloorBlend blend);
/// The inverse of to_string; nullopt for any other string.
std::optional<RobustLoss> robust_loss_from_string(std::string_view s);
std::optional<FloorBlend> floor_blend_from_string(std::string_view s);

struct FloorRefineOptions {
  double window_size = 0.5;             ///< side of a square window, m (>= window_stride)
  double window_stride = 0.35;          ///< maximal spacing of window centres, m
  std::size_t min_floor_vertices = 50;  ///< per window, else the window is interpolated
  /// A window with fewer than min_floor_vertices grows (its side x 1.25 per step, about its
  /// centre) up to this factor of window_size before it is interpolated: decimated scans
  /// carry flat floor with 100-300 vertices per m^2, 25-75 in a 0.5 m window.
  double max_window_growth = 4.0;
  /// Weight each floor vertex by one third of the horizontal projection of the area of its
  /// faces: decimated scans carry flat floor with few large triangles and clutter, furniture
  /// edges and wall junctions with many small or vertical ones, so counting vertices lets
  /// them outvote the floor. Vertices with no horizontal area take no part in the fits. A
  /// mesh without faces is fitted with equal weights.
  bool area_weights = true;
  /// Floor-labelled clutter, rugs and furniture bottoms lie above the floor, never below it:
  /// each window fit starts at this weighted quantile of its heights (0.5: the median) ...
  double start_quantile = 0.25;
  /// ... and takes its robust sigma from the residuals below the plane (floor noise only)
  /// instead of the MAD of all of them.
  bool lower_scale = true;
  /// Never worse than before: a window region (its square as fitted) whose floor level (the
  /// lowest substantial surface of its heights, >= 10 weighted vertices; docs/scenes.md)
  /// ends farther from z = 0 than it started (by more than safeguard_tolerance) has its
  /// window interpolated from its neighbours, then, if still worse, left uncorrected (and
  /// then the windows around it), until no region is worse.
  bool safeguard = true;
  double safeguard_tolerance = 0.005;  ///< m
  int max_iterations = 20;             ///< ICP iterations per window
  double tolerance = 1e-6;             ///< converged when every parameter change is below (m, rad)
  RobustLoss robust_loss = RobustLoss::tukey;
  double robust_scale = 4.685;      ///< loss constant, multiple of sigma (Huber: 1.345)
  double min_sigma = 1e-4;          ///< lower bound of the robust sigma, m (noiseless floors)
  std::size_t scale_samples = 128;  ///< residuals sampled per window for the MAD
  int scale_iterations = 2;  ///< the scale is re-estimated in the first iterations, then fixed
  double max_tilt = 0.15;    ///< rad; a window fitted more tilted than this is interpolated
  double min_spread = 0.15;  ///< min std of its floor points along any horizontal direction, as
                             ///< a fraction of min(window_size, the floor's smaller side),
                             ///< else the window is interpolated
  std::size_t coarse_samples = 20000;  ///< floor vertices (a fixed subset) for the global fit
  bool coarse_alignment = true;        ///< global robust plane fit first (1 m off, 10 deg tilt)
  double coarse_min_tilt = 0.035;      ///< rad; the coarse rotation is applied only when the
                                       ///< global floor tilt exceeds this (a rigid misalignment)
  FloorBlend blend = FloorBlend::vertical;  ///< floor-height field or twist blend
  int threads = 0;                          ///< OpenMP threads, 0 = the OpenMP default
};

/// One window: its fitted (or interpolated) transform about its centre (cx, cy, 0):
/// p' = R(rx, ry) (p - c) + c + tz e_z, R = exp of the rotation vector (rx, ry, 0).
struct FloorWindow {
  Vec2d center = Vec2d::Zero();
  double half_size = 0;
  std::size_t floor_vertices = 0;  ///< floor vertices inside the window
  double tz = 0, rx = 0, ry = 0;   ///< m, rad, rad
  int iterations = 0;
  bool converged = false;
  bool interpolated = false;   ///< parameters from the neighbours (not enough floor, ...)
  bool uncorrected = false;    ///< the safeguard left it without correction
  double rms_before = 0;       ///< RMS of the floor z in the window before (after coarse), m
  double rms_after = 0;        ///< RMS of the residuals after the fit, m (outliers included)
  double inlier_fraction = 0;  ///< fraction of window floor vertices with a non-zero weight
                               ///< (Tukey) or within the loss constant (Huber)
};

/// Statistics of the z of floor-labelled vertices (labels 2, 20).
struct FloorStats {
  std::size_t n = 0;
  double mean_z = 0, std_z = 0, mean_abs_z = 0;  ///< std: population standard deviation
};

struct FloorRefineResult {
  bool applied = false;              ///< false: the scene is unchanged, see skip_reason
  std::string skip_reason;           ///< e.g. "no floor vertices (labels 2, 20)"
  std::vector<FloorWindow> windows;  ///< row-major: index = iy * grid_nx + ix
  int grid_nx = 0, grid_ny = 0;
  std::size_t interpolated_windows = 0;
  std::size_t safeguard_interpolated = 0;  ///< fitted windows interpolated by the safeguard
  std::size_t safeguard_uncorrected = 0;   ///< windows left uncorrected by the safeguard
  int safeguard_rounds = 0;                ///< rounds that changed window states
  std::size_t checked_regions = 0;         ///< window regions the safeguard could measure
  double worst_region_change = 0;          ///< m, max over them of |level after| - |level before|
  FloorStats before, after;
  bool coarse_applied = false;
  Mat3d coarse_rotation = Mat3d::Identity();  ///< coarse step: p' = R p + t
  Vec3d coarse_translation = Vec3d::Zero();
  double coarse_tilt = 0;    ///< rad, tilt of the global floor plane (before)
  double coarse_offset = 0;  ///< m, height of the global floor plane at the floor centroid
  int coarse_iterations = 0;
  std::uint64_t point_iterations = 0;  ///< floor-vertex visits over all windows and iterations
  double seconds = 0;                  ///< the whole refinement
  double seconds_windows = 0;          ///< the window fits (gather + ICP) only
};

/// Throws ConfigError "floor refinement option <key> = <value>: expected <what>" unless every
/// option is within its bounds: window_stride > 0, window_size >= window_stride,
/// max_iterations >= 1, tolerance > 0, robust_scale > 0, min_sigma > 0, scale_iterations >= 1,
/// coarse_samples >= 16, scale_samples >= 16, min_floor_vertices >= 3, max_tilt in (0, 1.5),
/// min_spread in [0, 0.5), coarse_min_tilt in [0, 1.5), start_quantile in (0, 1),
/// safeguard_tolerance >= 0, threads >= 0.
void validate(const FloorRefineOptions& opt);

/// Optimised: bucketed windows, OpenMP over windows and vertices. Moves every vertex of
/// scene.mesh when applied. Results do not depend on the number of threads.
/// Throws ConfigError on invalid options.
FloorRefineResult refine_floor(Scene& scene, const FloorRefineOptions& opt);
/// Reference: plain loops (every window scans every floor vertex), no OpenMP; the same
/// results as refine_floor up to rounding (1e-12).
FloorRefineResult refine_floor_ref(Scene& scene, const FloorRefineOptions& opt);
/// z statistics of the floor-labelled vertices.
FloorStats floor_stats(const Scene& scene);

}  // namespace mogras::scene
