#pragma once
// Private to the floor refinement: the scaffolding shared by the optimised implementation
// (floor_refine.cpp) and the reference (floor_refine_ref.cpp), and the driver that runs the
// phases numbered in include/mogras/scene/floor_refine.hpp. Each implementation supplies its
// own coarse fit, window fits and vertex update (Phases); everything else is shared.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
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

/// Weighted q-quantile of the values: the smallest value v with the sum of the weights of
/// the values <= v at least q times the total weight (weighted quickselect, expected linear
/// time). With weights that are multiples of 2^-32 (FloorPoints::w) the sums are exact and
/// the result does not depend on the order of the input. `vw` is reordered; 0 when empty.
double weighted_quantile(std::vector<std::pair<double, double>>& vw, double q);
/// One-sided robust sigma of residuals relative to a plane (r = signed height above it):
/// 1.4826 x the weighted median of |r| over the residuals r <= 0 (floor noise below the
/// plane; floor-labelled clutter only lies above the floor). Falls back to robust_sigma of
/// all residuals when fewer than 8 lie below. Never below min_sigma. Reorders `rw`.
double lower_sigma(std::vector<std::pair<double, double>>& rw, double min_sigma);
/// Floor level of weighted heights (the safeguard's measure of a region): the lowest
/// substantial surface - heights binned by band / 3, the lowest bin whose +-3 bins (about
/// +-band) hold at least a quarter of the largest such weight (the floor under clutter, not a
/// few stray points below it) - refined to the weighted mean of the heights within +-band of
/// it, re-centred three times. 0 when empty.
double floor_level(const std::vector<std::pair<double, double>>& vw, double band);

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
  double start_quantile = 0.5;  ///< initial horizontal plane at this weighted height quantile
  bool lower_scale = false;     ///< sigma from the residuals below the plane (lower_sigma)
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

/// Floor vertices in double precision (after the coarse alignment when applied), with their
/// fit weights w: one third of the horizontal projection of the area of the faces around the
/// vertex, normalised to a mean of 1 over the weighted vertices and rounded to a multiple of
/// 2^-32 (area_weights; else all 1).
/// Vertices with w = 0 (only vertical faces, or none) take no part in the fits.
struct FloorPoints {
  std::vector<std::uint32_t> id;
  std::vector<double> x, y, z, w;
};

/// Cell of a regular 1-D partition (origin x0, spacing d, n cells) containing x, clamped.
inline int cell_index(double x, double x0, double d, int n) {
  const double t = std::floor((x - x0) / d);
  return t < 0 ? 0 : (t > n - 1 ? n - 1 : static_cast<int>(t));
}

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

/// Calls f(m) for every floor point m, bucketed by grid cell (CSR: the points of cell cc are
/// order[start[cc] .. start[cc + 1])), inside the closed square of half side h about c. The
/// cell index is monotone in x and y, so every such point is in a cell meeting the square.
template <class F>
void for_points_in_square(const FloorPoints& fp, const Grid& g,
                          const std::vector<std::uint32_t>& start,
                          const std::vector<std::uint32_t>& order, const Vec2d& c, double h,
                          F&& f) {
  const int a0 = cell_index(c.x() - h, g.x0, g.dx, g.nx),
            a1 = cell_index(c.x() + h, g.x0, g.dx, g.nx),
            b0 = cell_index(c.y() - h, g.y0, g.dy, g.ny),
            b1 = cell_index(c.y() + h, g.y0, g.dy, g.ny);
  for (int b = b0; b <= b1; ++b)
    for (int a = a0; a <= a1; ++a) {
      const std::size_t cc = static_cast<std::size_t>(b) * g.nx + a;
      for (std::uint32_t s = start[cc]; s < start[cc + 1]; ++s) {
        const std::uint32_t m = order[s];
        if (std::abs(fp.x[m] - c.x()) <= h && std::abs(fp.y[m] - c.y()) <= h) f(m);
      }
    }
}

/// Grid coordinate of x (clamped) -> lower window index and fraction for the bilinear
/// weights.
inline void grid_coord(double x, double x0, double d, int n, int& i0, double& f) {
  if (n == 1) {
    i0 = 0;
    f = 0;
    return;
  }
  const double g = std::clamp((x - x0) / d - 0.5, 0.0, static_cast<double>(n - 1));
  i0 = std::min(static_cast<int>(g), n - 2);
  f = g - i0;
}

/// The refined position of a point p (after the coarse alignment): the bilinear blend of the
/// four windows around it, of their floor planes (vertical) or twists (rigid).
inline Vec3d blend_point(const Blend& bl, const Vec3d& p) {
  const Grid& g = bl.grid;
  int i0, j0;
  double fx, fy;
  grid_coord(p.x(), g.x0, g.dx, g.nx, i0, fx);
  grid_coord(p.y(), g.y0, g.dy, g.ny, j0, fy);
  const int i1 = std::min(i0 + 1, g.nx - 1), j1 = std::min(j0 + 1, g.ny - 1);
  const std::size_t k00 = static_cast<std::size_t>(j0) * g.nx + i0,
                    k10 = static_cast<std::size_t>(j0) * g.nx + i1,
                    k01 = static_cast<std::size_t>(j1) * g.nx + i0,
                    k11 = static_cast<std::size_t>(j1) * g.nx + i1;
  const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
  if (bl.rigid) {
    const std::vector<Twist>& tw = bl.twists;
    Twist t;
    t.w = w00 * tw[k00].w + w10 * tw[k10].w + w01 * tw[k01].w + w11 * tw[k11].w;
    t.v = w00 * tw[k00].v + w10 * tw[k10].v + w01 * tw[k01].v + w11 * tw[k11].v;
    return geometry::se3_apply(t, p);
  }
  const std::vector<Vec3d>& pl = bl.planes;
  const Vec3d q = w00 * pl[k00] + w10 * pl[k10] + w01 * pl[k01] + w11 * pl[k11];
  return Vec3d(p.x(), p.y(), p.z() - (q.x() * p.x() + q.y() * p.y() + q.z()));
}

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
