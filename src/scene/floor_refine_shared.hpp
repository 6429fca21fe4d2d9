#pragma once
// Private to the floor refinement: the scaffolding shared by the optimised implementation
// (floor_refine.cpp) and the reference (floor_refine_ref.cpp), and the driver that runs the
// phases numbered in include/mogras/scene/floor_refine.hpp. Each implementation supplies its
// own coarse fit, window fits and vertex update (Phases); everything else is shared.
#include <cstdint>
#include <limits>
#include <vector>

#include "mogras/core/rng.hpp"
#include "mogras/core/types.hpp"
#include "mogras/geometry/rotation.hpp"
#include "mogras/scene/floor_refine.hpp"

namespace mogras::scene::floor_detail {

using geometry::Twist;

// ---------------------------------------------------------------------------------------
// Sampling and robust statistics.

/// splitmix64 of a vertex id: decides which window points feed the MAD, independently of
/// order.
inline std::uint64_t mix64(std::uint64_t x) {
  return splitmix64(x);
}
/// Points with mix64(id) < threshold are sampled for the robust scale.
std::uint64_t sample_threshold(std::size_t n, std::size_t samples);
/// Mixed into vertex ids for the coarse-fit subset, independent of the scale samples.
constexpr std::uint32_t kCoarseSalt = 0x5bd1e995u;
inline bool sampled(std::uint32_t id, std::uint64_t threshold) {
  return threshold == std::numeric_limits<std::uint64_t>::max() || mix64(id) < threshold;
}

/// Median (upper median for an even count); `r` is reordered.
double median_of(std::vector<double>& r);
/// Robust sigma of residuals: max(1.4826 MAD, min_sigma); `r` is reordered.
double robust_sigma(std::vector<double>& r, double min_sigma);

// ---------------------------------------------------------------------------------------
// One window fit: the plane, its update and the acceptance checks.

/// Plane n . (p - c) = dc relative to a window centre c on z = 0; the window transform is
/// p' = R (p - c) + c + tz e_z with R = rotation_to_z(n), tz = -dc.
struct Plane {
  Vec3d n = Vec3d::UnitZ();
  double dc = 0.0;
};

/// The plane after the increment delta = (dtz, drx, dry) composed on the left of the window
/// transform of `p` (see docs: the plane is the preimage of z = 0).
Plane update_plane(const Plane& p, const Mat3d& R, const Vec3d& delta);

struct FitResult {
  Plane plane;
  int iterations = 0;
  bool converged = false;
  bool ok = false;  ///< solvable (non-degenerate) and within the tilt and spread limits
  double rms_before = 0, rms_after = 0, inlier_fraction = 0;
  std::uint64_t point_iterations = 0;
  double half = 0;  ///< m, half side of the window as fitted (grown; 0: not fitted)
};

struct FitParams {
  bool tukey = true;
  double scale = 4.685, min_sigma = 1e-4, tolerance = 1e-6;
  int max_iterations = 20;
  int scale_iterations = 3;
  double max_tilt = 0.15;  ///< rad, <= 0: none
  double min_spread = 0;   ///< m, std along the least-spread horizontal direction
};

/// The fit parameters of a window (window = true, extent = the floor's smaller side) or of
/// the coarse fit (no tilt or spread limit).
FitParams fit_params(const FloorRefineOptions& o, bool window, double extent);

/// Solves A delta = -b for the 3x3 ICP normal equations; false when degenerate.
bool solve3(const Mat3d& A, const Vec3d& b, Vec3d& delta);

/// Horizontal spread check from the weighted moments of (u_x, u_y).
bool spread_ok(double s1, double sx, double sy, double sxx, double sxy, double syy,
               double min_spread);

bool tilt_ok(const Plane& p, double max_tilt);

// ---------------------------------------------------------------------------------------
// Floor points, the window grid, window transforms.

/// Floor vertices in double precision (after the coarse alignment when applied).
struct FloorPoints {
  std::vector<std::uint32_t> id;
  std::vector<double> x, y, z;
};

/// The window grid over the floor's x-y extent.
struct Grid {
  int nx = 1, ny = 1;
  double x0 = 0, y0 = 0, dx = 1, dy = 1, half = 0.5;
  Vec2d anchor = Vec2d::Zero();  ///< common rotation anchor of the window transforms
  double extent = 0;             ///< the smaller side of the floor's x-y extent
  Vec2d center(int i, int j) const { return {x0 + (i + 0.5) * dx, y0 + (j + 0.5) * dy}; }
  std::size_t size() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
};

/// Everything the vertex update (phase 4) needs.
struct Blend {
  Grid grid;
  std::vector<Twist> twists;  ///< per window, world coordinates
  std::vector<Vec3d> planes;  ///< per window: floor z = a x + b y + e as (a, b, e)
  Mat3d coarse_rotation = Mat3d::Identity();
  Vec3d coarse_translation = Vec3d::Zero();
  bool coarse_applied = false;
  bool rigid = false;
};

// ---------------------------------------------------------------------------------------
// The driver.

/// The phases that differ between the implementations.
struct Phases {
  int threads = 1;  ///< OpenMP threads of the shared phases (1: the reference)
  /// Phase 1: the robust plane fit of the floor points `subset` (indices into fp), relative
  /// to the floor centroid c0; points with sampled(id, thr) feed the robust scale.
  FitResult (*coarse_fit)(const FloorPoints& fp, const std::vector<std::size_t>& subset,
                          const Vec3d& c0, std::uint64_t thr, const FitParams& cp);
  /// Phase 2: the window fits; sets windows[k].floor_vertices and fits[k] (windows with fewer
  /// than min_floor_vertices keep a default FitResult).
  void (*fit_windows)(const FloorPoints& fp, const Grid& g, const FloorRefineOptions& opt,
                      const FitParams& wp, int threads, std::vector<FloorWindow>& windows,
                      std::vector<FitResult>& fits);
  /// Phase 4: moves every vertex.
  void (*apply)(std::vector<Vec3f>& vertices, const Blend& blend, int threads);
};

/// Validates, gathers the floor, runs the phases, fills the result.
FloorRefineResult refine(Scene& scene, const FloorRefineOptions& opt, const Phases& phases);

}  // namespace mogras::scene::floor_detail
