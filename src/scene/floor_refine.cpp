#include "mogras/scene/floor_refine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "mogras/core/error.hpp"
#include "mogras/core/timer.hpp"

namespace mogras::scene {

namespace {

// ---------------------------------------------------------------------------------------
// Shared scalar math.

/// Minimal rotation taking the unit vector n to e_z (n_z > -1): R = I + [v]x + [v]x^2/(1+c),
/// v = n x e_z = (n_y, -n_x, 0), c = n_z.
Mat3d rotation_to_z(const Vec3d& n) {
  const double vx = n.y(), vy = -n.x(), c = n.z(), k = 1.0 / (1.0 + c);
  Mat3d R;
  R << 1.0 - k * vy * vy, k * vx * vy, vy,  //
      k * vx * vy, 1.0 - k * vx * vx, -vx,  //
      -vy, vx, 1.0 - k * (vx * vx + vy * vy);
  return R;
}

/// Rotation vector (rx, ry, 0) of rotation_to_z(n).
Vec3d rotvec_to_z(const Vec3d& n) {
  const double s = std::hypot(n.x(), n.y());
  if (s == 0.0) return Vec3d::Zero();
  const double angle = std::atan2(s, n.z());
  return Vec3d(angle * n.y() / s, -angle * n.x() / s, 0.0);
}

/// Coefficients of the SO(3)/SE(3) exponential: A = sin t / t, B = (1 - cos t) / t^2,
/// C = (t - sin t) / t^3, by series for small t.
void exp_coefficients(double t, double& A, double& B, double& C) {
  const double t2 = t * t;
  if (t < 0.05) {
    A = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0));
    B = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0));
    C = 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0));
  } else {
    const double s = std::sin(t), c = std::cos(t);
    A = s / t;
    B = (1.0 - c) / t2;
    C = (t - s) / (t2 * t);
  }
}

/// A twist (w, v) in world coordinates: the rigid motion exp([w]x, v).
struct Twist {
  Vec3d w = Vec3d::Zero(), v = Vec3d::Zero();
};

/// log of the rigid motion p -> R p + t where R = exp([w]x): v = V(w)^-1 t.
Twist twist_of(const Vec3d& w, const Vec3d& t) {
  const double th = w.norm();
  double D;  // V^-1 = I - [w]/2 + D [w]^2, D = (1 - A / (2 B)) / t^2
  if (th < 0.05) {
    const double t2 = th * th;
    D = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
  } else {
    double A, B, C;
    exp_coefficients(th, A, B, C);
    D = (1.0 - A / (2.0 * B)) / (th * th);
  }
  const Vec3d wt = w.cross(t);
  return {w, t - 0.5 * wt + D * w.cross(wt)};
}

/// Robust weight of a residual r with loss constant c.
inline double robust_weight(bool tukey, double r, double c) {
  const double a = std::abs(r);
  if (tukey) {
    if (a >= c) return 0.0;
    const double q = 1.0 - (r / c) * (r / c);
    return q * q;
  }
  return a <= c ? 1.0 : c / a;
}

/// splitmix64 finaliser: decides which window points feed the MAD, independently of order.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
/// Points with mix64(id) < threshold are sampled for the robust scale.
std::uint64_t sample_threshold(std::size_t n, std::size_t samples) {
  if (n <= samples) return std::numeric_limits<std::uint64_t>::max();
  const double p = static_cast<double>(samples) / static_cast<double>(n);
  return static_cast<std::uint64_t>(p * 18446744073709551616.0);
}
/// Mixed into vertex ids for the coarse-fit subset, independent of the scale samples.
constexpr std::uint32_t kCoarseSalt = 0x5bd1e995u;
inline bool sampled(std::uint32_t id, std::uint64_t threshold) {
  return threshold == std::numeric_limits<std::uint64_t>::max() || mix64(id) < threshold;
}

/// Median (upper median for an even count); `r` is reordered.
double median_of(std::vector<double>& r) {
  if (r.empty()) return 0.0;
  const std::size_t k = r.size() / 2;
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(k), r.end());
  return r[k];
}

/// Robust sigma of residuals: max(1.4826 MAD, min_sigma); `r` is reordered.
double robust_sigma(std::vector<double>& r, double min_sigma) {
  if (r.empty()) return min_sigma;
  const std::size_t k = r.size() / 2;
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(k), r.end());
  const double med = r[k];
  for (double& x : r) x = std::abs(x - med);
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(k), r.end());
  return std::max(1.4826 * r[k], min_sigma);
}

/// Plane n . (p - c) = dc relative to a window centre c on z = 0; the window transform is
/// p' = R (p - c) + c + tz e_z with R = rotation_to_z(n), tz = -dc.
struct Plane {
  Vec3d n = Vec3d::UnitZ();
  double dc = 0.0;
};

/// The plane after the increment delta = (dtz, drx, dry) composed on the left of the window
/// transform of `p` (see docs: the plane is the preimage of z = 0).
Plane update_plane(const Plane& p, const Mat3d& R, const Vec3d& delta) {
  const double a = delta(1), b = delta(2), th = std::hypot(a, b);
  double A, B, C;
  exp_coefficients(th, A, B, C);
  const Vec3d m(-b * A, a * A, std::cos(th));  // R_delta^T e_z
  Plane q;
  q.n = (R.transpose() * m).normalized();
  q.dc = -delta(0) + p.dc * m.z();  // -dtz - tz m_z with tz = -dc
  return q;
}

struct FitResult {
  Plane plane;
  int iterations = 0;
  bool converged = false;
  bool ok = false;  ///< solvable (non-degenerate) and within the tilt and spread limits
  double rms_before = 0, rms_after = 0, inlier_fraction = 0;
  std::uint64_t point_iterations = 0;
};

struct FitParams {
  bool tukey = true;
  double scale = 4.685, min_sigma = 1e-4, tolerance = 1e-6;
  int max_iterations = 20;
  int scale_iterations = 3;
  double max_tilt = 0.15;  ///< rad, <= 0: none
  double min_spread = 0;   ///< m, std along the least-spread horizontal direction
};

FitParams fit_params(const FloorRefineOptions& o, bool window, double extent) {
  FitParams p;
  p.tukey = o.robust_loss == "tukey";
  p.scale = o.robust_scale;
  p.min_sigma = o.min_sigma;
  p.tolerance = o.tolerance;
  p.max_iterations = o.max_iterations;
  p.scale_iterations = o.scale_iterations;
  p.max_tilt = window ? o.max_tilt : 0.0;
  p.min_spread = window ? o.min_spread * std::min(o.window_size, extent) : 0.0;
  return p;
}

/// Solves A delta = -b for the 3x3 ICP normal equations; false when degenerate.
bool solve3(const Mat3d& A, const Vec3d& b, Vec3d& delta) {
  if (!(A(0, 0) > 0.0 && A(1, 1) > 0.0 && A(2, 2) > 0.0) || !A.allFinite() || !b.allFinite())
    return false;
  // Rank check invariant to the units of the parameters: for a symmetric positive
  // semi-definite matrix 0 <= det(A) / (A00 A11 A22) <= 1 (Hadamard), 0 when degenerate.
  const double det = A.determinant();
  if (!(det > 1e-10 * A(0, 0) * A(1, 1) * A(2, 2))) return false;
  delta = -(A.inverse() * b);
  return delta.allFinite();
}

/// Horizontal spread check: weighted covariance of (u_x, u_y).
bool spread_ok(double s1, double sx, double sy, double sxx, double sxy, double syy,
               double min_spread) {
  if (min_spread <= 0) return true;
  const double mx = sx / s1, my = sy / s1;
  const double cxx = sxx / s1 - mx * mx, cyy = syy / s1 - my * my, cxy = sxy / s1 - mx * my;
  const double tr = 0.5 * (cxx + cyy), det = cxx * cyy - cxy * cxy;
  const double lmin = tr - std::sqrt(std::max(0.0, tr * tr - det));
  return lmin >= min_spread * min_spread;
}

bool tilt_ok(const Plane& p, double max_tilt) {
  return max_tilt <= 0 || std::atan2(std::hypot(p.n.x(), p.n.y()), p.n.z()) <= max_tilt;
}

// ---------------------------------------------------------------------------------------
// Optimised window fit: structure-of-arrays coordinates relative to the window centre.

struct WindowBuffers {
  std::vector<double> x, y, z;
  std::vector<std::uint32_t> sample;  ///< positions (into x, y, z) sampled for the MAD
  std::vector<double> r;
};

FitResult fit_window(WindowBuffers& wb, const FitParams& fp) {
  FitResult out;
  const std::size_t n = wb.x.size();
  const double* X = wb.x.data();
  const double* Y = wb.y.data();
  const double* Z = wb.z.data();
  {
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) s += Z[i] * Z[i];
    out.rms_before = n ? std::sqrt(s / static_cast<double>(n)) : 0.0;
  }
  // Start from the horizontal plane through the median height (robust to a large offset).
  Plane pl;
  wb.r.resize(wb.sample.size());
  for (std::size_t k = 0; k < wb.sample.size(); ++k) wb.r[k] = Z[wb.sample[k]];
  pl.dc = median_of(wb.r);
  double cst = fp.scale * fp.min_sigma;
  double s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (int it = 0; it < fp.max_iterations; ++it) {
    const Mat3d R = rotation_to_z(pl.n);
    const double r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1),
                 r12 = R(1, 2), r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2), tz = -pl.dc;
    if (it < fp.scale_iterations) {
      wb.r.resize(wb.sample.size());
      for (std::size_t k = 0; k < wb.sample.size(); ++k) {
        const std::uint32_t i = wb.sample[k];
        wb.r[k] = r20 * X[i] + r21 * Y[i] + r22 * Z[i] + tz;
      }
      cst = fp.scale * robust_sigma(wb.r, fp.min_sigma);
    }
    const double inv_c = 1.0 / cst;
    s1 = sx = sy = sxx = sxy = syy = 0;
    double b0 = 0, bx = 0, by = 0;
    if (fp.tukey) {
#pragma omp simd reduction(+ : s1, sx, sy, sxx, sxy, syy, b0, bx, by)
      for (std::size_t i = 0; i < n; ++i) {
        const double ux = r00 * X[i] + r01 * Y[i] + r02 * Z[i];
        const double uy = r10 * X[i] + r11 * Y[i] + r12 * Z[i];
        const double r = r20 * X[i] + r21 * Y[i] + r22 * Z[i] + tz;
        const double t = r * inv_c, q = 1.0 - t * t;
        const double w = q > 0.0 ? q * q : 0.0;
        s1 += w;
        sx += w * ux;
        sy += w * uy;
        sxx += w * ux * ux;
        sxy += w * ux * uy;
        syy += w * uy * uy;
        b0 += w * r;
        bx += w * ux * r;
        by += w * uy * r;
      }
    } else {
#pragma omp simd reduction(+ : s1, sx, sy, sxx, sxy, syy, b0, bx, by)
      for (std::size_t i = 0; i < n; ++i) {
        const double ux = r00 * X[i] + r01 * Y[i] + r02 * Z[i];
        const double uy = r10 * X[i] + r11 * Y[i] + r12 * Z[i];
        const double r = r20 * X[i] + r21 * Y[i] + r22 * Z[i] + tz;
        const double a = std::abs(r);
        const double w = a <= cst ? 1.0 : cst / a;
        s1 += w;
        sx += w * ux;
        sy += w * uy;
        sxx += w * ux * ux;
        sxy += w * ux * uy;
        syy += w * uy * uy;
        b0 += w * r;
        bx += w * ux * r;
        by += w * uy * r;
      }
    }
    out.point_iterations += n;
    // J = (1, u_y, -u_x): residual after the increment ~ r + dtz + drx u_y - dry u_x.
    Mat3d A;
    A << s1, sy, -sx, sy, syy, -sxy, -sx, -sxy, sxx;
    const Vec3d b(b0, by, -bx);
    Vec3d delta;
    out.iterations = it + 1;
    if (!solve3(A, b, delta)) return out;  // ok = false
    pl = update_plane(pl, R, delta);
    if (delta.cwiseAbs().maxCoeff() < fp.tolerance) {
      out.converged = true;
      break;
    }
  }
  // Final residuals with the final plane.
  const Vec3d& nn = pl.n;
  double s = 0;
  std::size_t inl = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = nn.x() * X[i] + nn.y() * Y[i] + nn.z() * Z[i] - pl.dc;
    s += r * r;
    inl += std::abs(r) < cst ? 1u : 0u;
  }
  out.rms_after = std::sqrt(s / static_cast<double>(n));
  out.inlier_fraction = static_cast<double>(inl) / static_cast<double>(n);
  out.plane = pl;
  out.ok = tilt_ok(pl, fp.max_tilt) && spread_ok(s1, sx, sy, sxx, sxy, syy, fp.min_spread);
  return out;
}

// ---------------------------------------------------------------------------------------
// Reference window fit: one Eigen vector per point, plain loops.

FitResult fit_window_ref(const std::vector<Vec3d>& pts, const std::vector<bool>& is_sample,
                         const FitParams& fp) {
  FitResult out;
  const std::size_t n = pts.size();
  double s = 0;
  for (const Vec3d& p : pts) s += p.z() * p.z();
  out.rms_before = std::sqrt(s / static_cast<double>(n));
  Plane pl;
  {
    std::vector<double> zs;
    for (std::size_t i = 0; i < n; ++i)
      if (is_sample[i]) zs.push_back(pts[i].z());
    pl.dc = median_of(zs);
  }
  double cst = fp.scale * fp.min_sigma;
  Mat3d A = Mat3d::Zero();
  Mat3d cov = Mat3d::Zero();  // weighted moments of (1, u_x, u_y)
  for (int it = 0; it < fp.max_iterations; ++it) {
    const Mat3d R = rotation_to_z(pl.n);
    const double tz = -pl.dc;
    if (it < fp.scale_iterations) {
      std::vector<double> rs;
      for (std::size_t i = 0; i < n; ++i)
        if (is_sample[i]) rs.push_back((R * pts[i]).z() + tz);
      cst = fp.scale * robust_sigma(rs, fp.min_sigma);
    }
    A.setZero();
    cov.setZero();
    Vec3d b = Vec3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3d u = R * pts[i];
      const double r = u.z() + tz;
      const double w = robust_weight(fp.tukey, r, cst);
      const Vec3d J(1.0, u.y(), -u.x());
      A += w * J * J.transpose();
      b += w * r * J;
      const Vec3d m(1.0, u.x(), u.y());
      cov += w * m * m.transpose();
    }
    out.point_iterations += n;
    Vec3d delta;
    out.iterations = it + 1;
    if (!solve3(A, b, delta)) return out;
    pl = update_plane(pl, R, delta);
    if (delta.cwiseAbs().maxCoeff() < fp.tolerance) {
      out.converged = true;
      break;
    }
  }
  s = 0;
  std::size_t inl = 0;
  for (const Vec3d& p : pts) {
    const double r = pl.n.dot(p) - pl.dc;
    s += r * r;
    if (std::abs(r) < cst) ++inl;
  }
  out.rms_after = std::sqrt(s / static_cast<double>(n));
  out.inlier_fraction = static_cast<double>(inl) / static_cast<double>(n);
  out.plane = pl;
  out.ok = tilt_ok(pl, fp.max_tilt) && spread_ok(cov(0, 0), cov(0, 1), cov(0, 2), cov(1, 1),
                                                 cov(1, 2), cov(2, 2), fp.min_spread);
  return out;
}

// ---------------------------------------------------------------------------------------
// Stage scaffolding shared by both implementations.

void validate_options(const FloorRefineOptions& o) {
  auto bad = [](const std::string& key, double v, const std::string& what) {
    throw ConfigError("floor refinement " + key + " = " + std::to_string(v) + ": " + what);
  };
  if (!(std::isfinite(o.window_stride) && o.window_stride > 0))
    bad("window_stride", o.window_stride, "must be a positive number of metres");
  if (!(std::isfinite(o.window_size) && o.window_size >= o.window_stride))
    bad("window_size", o.window_size, "must be a number of metres >= window_stride");
  if (o.max_iterations < 1) bad("max_iterations", o.max_iterations, "must be >= 1");
  if (!(std::isfinite(o.tolerance) && o.tolerance > 0))
    bad("tolerance", o.tolerance, "must be a positive number");
  if (o.robust_loss != "tukey" && o.robust_loss != "huber")
    throw ConfigError("floor refinement robust_loss = \"" + o.robust_loss +
                      "\": must be \"tukey\" or \"huber\"");
  if (!(std::isfinite(o.robust_scale) && o.robust_scale > 0))
    bad("robust_scale", o.robust_scale, "must be a positive multiple of the robust sigma");
  if (!(std::isfinite(o.min_sigma) && o.min_sigma > 0))
    bad("min_sigma", o.min_sigma, "must be a positive number of metres");
  if (o.scale_iterations < 1) bad("scale_iterations", o.scale_iterations, "must be >= 1");
  if (o.coarse_samples < 16)
    bad("coarse_samples", static_cast<double>(o.coarse_samples), "must be >= 16");
  if (o.scale_samples < 16)
    bad("scale_samples", static_cast<double>(o.scale_samples), "must be >= 16");
  if (o.min_floor_vertices < 3)
    bad("min_floor_vertices", static_cast<double>(o.min_floor_vertices), "must be >= 3");
  if (!(std::isfinite(o.max_tilt) && o.max_tilt > 0 && o.max_tilt < 1.5))
    bad("max_tilt", o.max_tilt, "must be in (0, 1.5) rad");
  if (!(std::isfinite(o.min_spread) && o.min_spread >= 0 && o.min_spread < 0.5))
    bad("min_spread", o.min_spread, "must be in [0, 0.5)");
  if (!(std::isfinite(o.coarse_min_tilt) && o.coarse_min_tilt >= 0 && o.coarse_min_tilt < 1.5))
    bad("coarse_min_tilt", o.coarse_min_tilt, "must be in [0, 1.5) rad");
  if (o.blend != "rigid" && o.blend != "vertical")
    throw ConfigError("floor refinement blend = \"" + o.blend +
                      "\": must be \"rigid\" or \"vertical\"");
  if (o.threads < 0) bad("threads", o.threads, "must be >= 0");
}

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

Grid make_grid(const FloorPoints& fp, const FloorRefineOptions& o) {
  double xmin = fp.x[0], xmax = fp.x[0], ymin = fp.y[0], ymax = fp.y[0];
  for (std::size_t i = 1; i < fp.x.size(); ++i) {
    xmin = std::min(xmin, fp.x[i]);
    xmax = std::max(xmax, fp.x[i]);
    ymin = std::min(ymin, fp.y[i]);
    ymax = std::max(ymax, fp.y[i]);
  }
  Grid g;
  const double ex = std::max(xmax - xmin, 1e-9), ey = std::max(ymax - ymin, 1e-9);
  g.nx = std::max(1, static_cast<int>(std::ceil(ex / o.window_stride - 1e-9)));
  g.ny = std::max(1, static_cast<int>(std::ceil(ey / o.window_stride - 1e-9)));
  MOGRAS_CHECK(g.size() <= 4000000, "floor refinement: " << g.nx << " x " << g.ny
                                                         << " windows, window_stride too small");
  g.x0 = xmin;
  g.y0 = ymin;
  g.dx = ex / g.nx;
  g.dy = ey / g.ny;
  g.half = 0.5 * o.window_size;
  g.anchor = {0.5 * (xmin + xmax), 0.5 * (ymin + ymax)};
  g.extent = std::min(ex, ey);
  return g;
}

/// The window transform of a fitted plane (relative to centre c) anchored at the grid anchor:
/// rotation about the plane's point above the anchor, which then goes to z = 0. Every window
/// of one plane gets the same transform, so blending a planar floor is exact.
Twist window_twist(const Plane& pl, const Vec2d& c, const Vec2d& anchor) {
  const Vec3d& n = pl.n;
  const double d = pl.dc + n.x() * c.x() + n.y() * c.y();  // world plane n . p = d
  const Vec3d q(anchor.x(), anchor.y(), (d - n.x() * anchor.x() - n.y() * anchor.y()) / n.z());
  const Mat3d R = rotation_to_z(n);
  return twist_of(rotvec_to_z(n), Vec3d(anchor.x(), anchor.y(), 0.0) - R * q);
}

/// exp of a twist applied to p (optimised, no matrices).
inline Vec3d apply_twist(const Twist& t, const Vec3d& p) {
  const double th = t.w.norm();
  double A, B, C;
  exp_coefficients(th, A, B, C);
  const Vec3d wp = t.w.cross(p), wv = t.w.cross(t.v);
  return p + A * wp + B * t.w.cross(wp) + t.v + B * wv + C * t.w.cross(wv);
}

/// Harmonic fill of the twists of invalid windows (Gauss-Seidel, fixed order, started from
/// the mean of the valid windows). Returns the number of filled windows.
std::size_t fill_invalid(const Grid& g, const std::vector<char>& valid, std::vector<Twist>& tw) {
  const std::size_t nw = g.size();
  Twist mean;
  std::size_t nv = 0;
  for (std::size_t k = 0; k < nw; ++k)
    if (valid[k]) {
      mean.w += tw[k].w;
      mean.v += tw[k].v;
      ++nv;
    }
  if (nv == nw) return 0;
  mean.w /= static_cast<double>(nv);
  mean.v /= static_cast<double>(nv);
  for (std::size_t k = 0; k < nw; ++k)
    if (!valid[k]) tw[k] = mean;
  for (int sweep = 0; sweep < 100000; ++sweep) {
    double change = 0;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
        if (valid[k]) continue;
        Twist s;
        int cnt = 0;
        const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
        for (int e = 0; e < 4; ++e) {
          const int a = i + di[e], b = j + dj[e];
          if (a < 0 || b < 0 || a >= g.nx || b >= g.ny) continue;
          const std::size_t kk = static_cast<std::size_t>(b) * g.nx + a;
          s.w += tw[kk].w;
          s.v += tw[kk].v;
          ++cnt;
        }
        s.w /= static_cast<double>(cnt);
        s.v /= static_cast<double>(cnt);
        change = std::max(change, (s.w - tw[k].w).cwiseAbs().maxCoeff());
        change = std::max(change, (s.v - tw[k].v).cwiseAbs().maxCoeff());
        tw[k] = s;
      }
    if (change < 1e-14) break;
  }
  return nw - nv;
}

/// Cell of the window grid containing coordinate x (clamped to the grid).
inline int cell_index(double x, double x0, double d, int n) {
  const double t = std::floor((x - x0) / d);
  return t < 0 ? 0 : (t > n - 1 ? n - 1 : static_cast<int>(t));
}

/// Grid coordinate of x (clamped) -> lower index and fraction for the bilinear weights.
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

FloorStats stats_of(const std::vector<double>& z) {
  FloorStats s;
  s.n = z.size();
  if (s.n == 0) return s;
  double sum = 0, sabs = 0;
  for (double v : z) {
    sum += v;
    sabs += std::abs(v);
  }
  s.mean_z = sum / static_cast<double>(s.n);
  s.mean_abs_z = sabs / static_cast<double>(s.n);
  double ss = 0;
  for (double v : z) ss += (v - s.mean_z) * (v - s.mean_z);
  s.std_z = std::sqrt(ss / static_cast<double>(s.n));
  return s;
}

enum class Impl { optimised, reference };

FloorRefineResult refine(Scene& scene, const FloorRefineOptions& opt, Impl impl) {
  validate_options(opt);
  Stopwatch clock;
  FloorRefineResult res;
  const std::size_t nv = scene.mesh.num_vertices();
  MOGRAS_CHECK(scene.labels.size() == nv, "scene " << scene.id << ": " << scene.labels.size()
                                                   << " labels for " << nv << " vertices");
  MOGRAS_CHECK(nv < std::numeric_limits<std::uint32_t>::max(), "scene too large");
  const bool ref = impl == Impl::reference;
  const int threads = ref ? 1 : (opt.threads > 0 ? opt.threads : omp_get_max_threads());
  FloorPoints fp;
  {
    // Floor vertices in index order: counts per fixed chunk, prefix sums, parallel copy.
    constexpr std::size_t kChunks = 64;
    const std::size_t chunk = (nv + kChunks - 1) / kChunks;
    std::vector<std::size_t> offset(kChunks + 1, 0);
    std::size_t bad = nv;  // the first vertex with a non-finite coordinate
#pragma omp parallel for schedule(static) reduction(min : bad) num_threads(threads)
    for (std::size_t c = 0; c < kChunks; ++c) {
      std::size_t n = 0;
      for (std::size_t i = c * chunk; i < std::min(nv, (c + 1) * chunk); ++i) {
        n += is_floor(scene.labels[i]) ? 1u : 0u;
        if (!scene.mesh.vertices[i].allFinite()) bad = std::min(bad, i);
      }
      offset[c + 1] = n;
    }
    if (bad < nv)
      throw InputError(scene.source.empty() ? scene.id : scene.source,
                       "vertex " + std::to_string(bad), "finite coordinates");
    for (std::size_t c = 0; c < kChunks; ++c) offset[c + 1] += offset[c];
    const std::size_t count = offset[kChunks];
    fp.id.resize(count);
    fp.x.resize(count);
    fp.y.resize(count);
    fp.z.resize(count);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t c = 0; c < kChunks; ++c) {
      std::size_t k = offset[c];
      for (std::size_t i = c * chunk; i < std::min(nv, (c + 1) * chunk); ++i)
        if (is_floor(scene.labels[i])) {
          const Vec3f& p = scene.mesh.vertices[i];
          fp.id[k] = static_cast<std::uint32_t>(i);
          fp.x[k] = p.x();
          fp.y[k] = p.y();
          fp.z[k] = p.z();
          ++k;
        }
    }
  }
  const std::size_t nf = fp.id.size();
  res.before = stats_of(fp.z);
  res.after = res.before;
  auto skip = [&](std::string why) {
    res.applied = false;
    res.skip_reason = std::move(why);
    res.seconds = clock.seconds();
    return res;
  };
  if (nf == 0) return skip("no floor vertices (labels 2, 20)");
  if (nf < opt.min_floor_vertices)
    return skip("only " + std::to_string(nf) + " floor vertices, fewer than min_floor_vertices = " +
                std::to_string(opt.min_floor_vertices));

  // 1. Coarse alignment: one robust plane fit of all floor vertices about their centroid.
  Mat3d Rc = Mat3d::Identity();
  Vec3d tc = Vec3d::Zero();
  FitResult coarse_fit;
  Vec3d c0 = Vec3d::Zero();  // floor centroid on z = 0
  if (opt.coarse_alignment) {
    double mx = 0, my = 0;
    for (std::size_t k = 0; k < nf; ++k) {
      mx += fp.x[k];
      my += fp.y[k];
    }
    c0 = Vec3d(mx / static_cast<double>(nf), my / static_cast<double>(nf), 0.0);
    const FitParams cp = fit_params(opt, false, 0.0);
    // The global plane from a deterministic subset of the floor (order independent).
    const std::uint64_t sub = sample_threshold(nf, opt.coarse_samples);
    std::vector<std::size_t> subset;
    for (std::size_t k = 0; k < nf; ++k)
      if (sampled(fp.id[k] ^ kCoarseSalt, sub)) subset.push_back(k);
    const std::uint64_t thr = sample_threshold(subset.size(), opt.scale_samples);
    FitResult& fr = coarse_fit;
    if (ref) {
      std::vector<Vec3d> pts;
      std::vector<bool> smp;
      for (std::size_t k = 0; k < nf; ++k)
        if (sampled(fp.id[k] ^ kCoarseSalt, sub)) {
          pts.push_back(Vec3d(fp.x[k], fp.y[k], fp.z[k]) - c0);
          smp.push_back(sampled(fp.id[k], thr));
        }
      fr = fit_window_ref(pts, smp, cp);
    } else {
      WindowBuffers wb;
      for (const std::size_t k : subset) {
        if (sampled(fp.id[k], thr)) wb.sample.push_back(static_cast<std::uint32_t>(wb.x.size()));
        wb.x.push_back(fp.x[k] - c0.x());
        wb.y.push_back(fp.y[k] - c0.y());
        wb.z.push_back(fp.z[k]);
      }
      fr = fit_window(wb, cp);
    }
    res.coarse_iterations = fr.iterations;
    if (!fr.ok)
      return skip("degenerate floor: the global robust plane fit of " + std::to_string(nf) +
                  " floor vertices failed (collinear or coincident points)");
    res.coarse_tilt = std::atan2(std::hypot(fr.plane.n.x(), fr.plane.n.y()), fr.plane.n.z());
    res.coarse_offset = fr.plane.dc / fr.plane.n.z();
  }
  if (opt.coarse_alignment && res.coarse_tilt > opt.coarse_min_tilt) {
    const FitResult& fr = coarse_fit;
    // p' = R (p - c) + c + tz e_z.
    Rc = rotation_to_z(fr.plane.n);
    tc = c0 - Rc * c0 + Vec3d(0, 0, -fr.plane.dc);
    res.coarse_applied = true;
    for (std::size_t k = 0; k < nf; ++k) {
      const Vec3d q = Rc * Vec3d(fp.x[k], fp.y[k], fp.z[k]) + tc;
      fp.x[k] = q.x();
      fp.y[k] = q.y();
      fp.z[k] = q.z();
    }
  }
  res.coarse_rotation = Rc;
  res.coarse_translation = tc;

  // 2. Windows.
  const Grid g = make_grid(fp, opt);
  res.grid_nx = g.nx;
  res.grid_ny = g.ny;
  const std::size_t nw = g.size();
  res.windows.resize(nw);
  std::vector<FitResult> fits(nw);
  const FitParams wp = fit_params(opt, true, g.extent);

  Stopwatch window_clock;
  if (ref) {
    for (std::size_t k = 0; k < nw; ++k) {
      const int i = static_cast<int>(k % g.nx), j = static_cast<int>(k / g.nx);
      const Vec2d c = g.center(i, j);
      std::vector<Vec3d> pts;
      std::vector<std::uint32_t> ids;
      for (std::size_t m = 0; m < nf; ++m)
        if (std::abs(fp.x[m] - c.x()) <= g.half && std::abs(fp.y[m] - c.y()) <= g.half) {
          pts.emplace_back(fp.x[m] - c.x(), fp.y[m] - c.y(), fp.z[m]);
          ids.push_back(fp.id[m]);
        }
      res.windows[k].floor_vertices = pts.size();
      if (pts.size() < opt.min_floor_vertices) continue;
      const std::uint64_t thr = sample_threshold(pts.size(), opt.scale_samples);
      std::vector<bool> smp(pts.size());
      for (std::size_t m = 0; m < pts.size(); ++m) smp[m] = sampled(ids[m], thr);
      fits[k] = fit_window_ref(pts, smp, wp);
    }
  } else {
    // Bucket the floor points by grid cell (counting sort, index order within a cell).
    std::vector<std::uint32_t> start(nw + 1, 0), order(nf);
    std::vector<std::uint32_t> cell(nf);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t m = 0; m < nf; ++m) {
      const int ci = cell_index(fp.x[m], g.x0, g.dx, g.nx);
      const int cj = cell_index(fp.y[m], g.y0, g.dy, g.ny);
      cell[m] = static_cast<std::uint32_t>(cj) * static_cast<std::uint32_t>(g.nx) +
                static_cast<std::uint32_t>(ci);
    }
    for (std::size_t m = 0; m < nf; ++m) ++start[cell[m] + 1];
    for (std::size_t k = 0; k < nw; ++k) start[k + 1] += start[k];
    {
      std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
      for (std::size_t m = 0; m < nf; ++m) order[fill[cell[m]]++] = static_cast<std::uint32_t>(m);
    }
#pragma omp parallel num_threads(threads)
    {
      WindowBuffers wb;
      std::vector<std::uint32_t> ids;
#pragma omp for schedule(dynamic, 1)
      for (std::size_t k = 0; k < nw; ++k) {
        const int i = static_cast<int>(k % g.nx), j = static_cast<int>(k / g.nx);
        const Vec2d c = g.center(i, j);
        wb.x.clear();
        wb.y.clear();
        wb.z.clear();
        wb.sample.clear();
        ids.clear();
        // The cells meeting the window (the cell index is monotone in x, so every point
        // inside the window is in one of them).
        const int a0 = cell_index(c.x() - g.half, g.x0, g.dx, g.nx),
                  a1 = cell_index(c.x() + g.half, g.x0, g.dx, g.nx),
                  b0 = cell_index(c.y() - g.half, g.y0, g.dy, g.ny),
                  b1 = cell_index(c.y() + g.half, g.y0, g.dy, g.ny);
        for (int b = b0; b <= b1; ++b)
          for (int a = a0; a <= a1; ++a) {
            const std::size_t cc = static_cast<std::size_t>(b) * g.nx + a;
            for (std::uint32_t s = start[cc]; s < start[cc + 1]; ++s) {
              const std::uint32_t m = order[s];
              const double x = fp.x[m] - c.x(), y = fp.y[m] - c.y();
              if (std::abs(x) <= g.half && std::abs(y) <= g.half) {
                wb.x.push_back(x);
                wb.y.push_back(y);
                wb.z.push_back(fp.z[m]);
                ids.push_back(fp.id[m]);
              }
            }
          }
        res.windows[k].floor_vertices = wb.x.size();
        if (wb.x.size() < opt.min_floor_vertices) continue;
        const std::uint64_t thr = sample_threshold(wb.x.size(), opt.scale_samples);
        for (std::size_t m = 0; m < ids.size(); ++m)
          if (sampled(ids[m], thr)) wb.sample.push_back(static_cast<std::uint32_t>(m));
        fits[k] = fit_window(wb, wp);
      }
    }
  }

  res.seconds_windows = window_clock.seconds();

  // 3. Window transforms as world twists; interpolation of the invalid windows.
  std::vector<Twist> tw(nw);
  std::vector<char> valid(nw, 0);
  std::size_t nvalid = 0;
  for (std::size_t k = 0; k < nw; ++k) {
    const int i = static_cast<int>(k % g.nx), j = static_cast<int>(k / g.nx);
    FloorWindow& w = res.windows[k];
    const FitResult& f = fits[k];
    w.center = g.center(i, j);
    w.half_size = g.half;
    w.iterations = f.iterations;
    w.converged = f.converged;
    w.rms_before = f.rms_before;
    w.rms_after = f.rms_after;
    w.inlier_fraction = f.inlier_fraction;
    res.point_iterations += f.point_iterations;
    if (f.ok) {
      valid[k] = 1;
      ++nvalid;
      tw[k] = window_twist(f.plane, w.center, g.anchor);
    }
  }
  if (nvalid == 0)
    return skip("no usable window: none of the " + std::to_string(nw) + " windows has " +
                std::to_string(opt.min_floor_vertices) +
                " floor vertices spread over it with a tilt below max_tilt");
  res.interpolated_windows = fill_invalid(g, valid, tw);
  for (std::size_t k = 0; k < nw; ++k) {
    FloorWindow& w = res.windows[k];
    w.interpolated = !valid[k];
    w.rx = tw[k].w.x();
    w.ry = tw[k].w.y();
    // Vertical motion of the window centre on z = 0 (= -dc for fitted windows).
    w.tz = apply_twist(tw[k], Vec3d(w.center.x(), w.center.y(), 0.0)).z();
  }

  // Vertical mode: the floor plane of each window (z = a x + b y + e, preimage of z = 0).
  std::vector<Vec3d> planes(nw);
  for (std::size_t k = 0; k < nw; ++k) {
    const Vec3d o = apply_twist(tw[k], Vec3d::Zero());
    const Vec3d ex = apply_twist(tw[k], Vec3d::UnitX()) - o;
    const Vec3d ey = apply_twist(tw[k], Vec3d::UnitY()) - o;
    const Vec3d ez = apply_twist(tw[k], Vec3d::UnitZ()) - o;
    // n = R^T e_z = third row of R; n . p + t_z = 0.
    const Vec3d n(ex.z(), ey.z(), ez.z());
    planes[k] = Vec3d(-n.x() / n.z(), -n.y() / n.z(), -o.z() / n.z());
  }

  // 4. Apply to every vertex.
  const bool rigid = opt.blend == "rigid";
  auto& V = scene.mesh.vertices;
  if (ref) {
    for (std::size_t v = 0; v < nv; ++v) {
      const Vec3d p = Rc * V[v].cast<double>() + tc;
      const double gx = g.nx == 1 ? 0.0 : std::clamp((p.x() - g.x0) / g.dx - 0.5, 0.0, g.nx - 1.0);
      const double gy = g.ny == 1 ? 0.0 : std::clamp((p.y() - g.y0) / g.dy - 0.5, 0.0, g.ny - 1.0);
      Twist t;
      double dz = 0;
      for (std::size_t k = 0; k < nw; ++k) {
        const int i = static_cast<int>(k % g.nx), j = static_cast<int>(k / g.nx);
        const double w =
            std::max(0.0, 1.0 - std::abs(gx - i)) * std::max(0.0, 1.0 - std::abs(gy - j));
        if (w == 0.0) continue;
        t.w += w * tw[k].w;
        t.v += w * tw[k].v;
        dz += w * (planes[k].x() * p.x() + planes[k].y() * p.y() + planes[k].z());
      }
      Vec3d q;
      if (rigid) {
        const double th = t.w.norm();
        double A, B, C;
        exp_coefficients(th, A, B, C);
        const Mat3d Rw =
            th > 0 ? Eigen::AngleAxisd(th, t.w / th).toRotationMatrix() : Mat3d::Identity();
        Mat3d W;
        W << 0, -t.w.z(), t.w.y(), t.w.z(), 0, -t.w.x(), -t.w.y(), t.w.x(), 0;
        const Mat3d Vm = Mat3d::Identity() + B * W + C * W * W;
        q = Rw * p + Vm * t.v;
      } else {
        q = Vec3d(p.x(), p.y(), p.z() - dz);
      }
      V[v] = q.cast<float>();
    }
  } else {
    const bool coarse = res.coarse_applied;
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t v = 0; v < nv; ++v) {
      const Vec3d p = coarse ? Vec3d(Rc * V[v].cast<double>() + tc) : Vec3d(V[v].cast<double>());
      int i0, j0;
      double fx, fy;
      grid_coord(p.x(), g.x0, g.dx, g.nx, i0, fx);
      grid_coord(p.y(), g.y0, g.dy, g.ny, j0, fy);
      const int i1 = std::min(i0 + 1, g.nx - 1), j1 = std::min(j0 + 1, g.ny - 1);
      const std::size_t k00 = static_cast<std::size_t>(j0) * g.nx + i0,
                        k10 = static_cast<std::size_t>(j0) * g.nx + i1,
                        k01 = static_cast<std::size_t>(j1) * g.nx + i0,
                        k11 = static_cast<std::size_t>(j1) * g.nx + i1;
      const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy,
                   w11 = fx * fy;
      Vec3d q;
      if (rigid) {
        Twist t;
        t.w = w00 * tw[k00].w + w10 * tw[k10].w + w01 * tw[k01].w + w11 * tw[k11].w;
        t.v = w00 * tw[k00].v + w10 * tw[k10].v + w01 * tw[k01].v + w11 * tw[k11].v;
        q = apply_twist(t, p);
      } else {
        const Vec3d pl =
            w00 * planes[k00] + w10 * planes[k10] + w01 * planes[k01] + w11 * planes[k11];
        q = Vec3d(p.x(), p.y(), p.z() - (pl.x() * p.x() + pl.y() * p.y() + pl.z()));
      }
      V[v] = q.cast<float>();
    }
  }
  res.applied = true;
  res.after = floor_stats(scene);
  res.seconds = clock.seconds();
  return res;
}

}  // namespace

FloorStats floor_stats(const Scene& scene) {
  FloorStats s;
  const std::size_t n = std::min(scene.labels.size(), scene.mesh.num_vertices());
  double sum = 0, sabs = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (is_floor(scene.labels[i])) {
      const double z = scene.mesh.vertices[i].z();
      sum += z;
      sabs += std::abs(z);
      ++s.n;
    }
  if (s.n == 0) return s;
  s.mean_z = sum / static_cast<double>(s.n);
  s.mean_abs_z = sabs / static_cast<double>(s.n);
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (is_floor(scene.labels[i])) {
      const double d = scene.mesh.vertices[i].z() - s.mean_z;
      ss += d * d;
    }
  s.std_z = std::sqrt(ss / static_cast<double>(s.n));
  return s;
}

FloorRefineResult refine_floor(Scene& scene, const FloorRefineOptions& opt) {
  return refine(scene, opt, Impl::optimised);
}

FloorRefineResult refine_floor_ref(Scene& scene, const FloorRefineOptions& opt) {
  return refine(scene, opt, Impl::reference);
}

}  // namespace mogras::scene
