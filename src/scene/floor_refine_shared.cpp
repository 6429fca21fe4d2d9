// Floor refinement: validation, the scaffolding shared by the optimised and the reference
// implementation, and the driver that runs phases 1-4 (floor_refine_shared.hpp).
#include "floor_refine_shared.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/LU>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/timer.hpp"

namespace mogras::scene {

const char* to_string(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::tukey:
      return "tukey";
    case RobustLoss::huber:
      return "huber";
  }
  return "unknown";
}

const char* to_string(FloorBlend blend) {
  switch (blend) {
    case FloorBlend::vertical:
      return "vertical";
    case FloorBlend::rigid:
      return "rigid";
  }
  return "unknown";
}

std::optional<RobustLoss> robust_loss_from_string(std::string_view s) {
  for (const RobustLoss l : {RobustLoss::tukey, RobustLoss::huber})
    if (s == to_string(l)) return l;
  return std::nullopt;
}

std::optional<FloorBlend> floor_blend_from_string(std::string_view s) {
  for (const FloorBlend b : {FloorBlend::vertical, FloorBlend::rigid})
    if (s == to_string(b)) return b;
  return std::nullopt;
}

void validate(const FloorRefineOptions& o) {
  const OptionCheck check("floor refinement");
  check.positive("window_stride", o.window_stride, "m");
  check.require(std::isfinite(o.window_size) && o.window_size >= o.window_stride, "window_size",
                o.window_size, "a number of metres >= window_stride");
  check.at_least("max_iterations", o.max_iterations, 1);
  check.positive("tolerance", o.tolerance);
  check.require(o.robust_loss == RobustLoss::tukey || o.robust_loss == RobustLoss::huber,
                "robust_loss", to_string(o.robust_loss), "\"tukey\" or \"huber\"");
  check.positive("robust_scale", o.robust_scale, "(multiple of the robust sigma)");
  check.positive("min_sigma", o.min_sigma, "m");
  check.at_least("scale_iterations", o.scale_iterations, 1);
  check.at_least("coarse_samples", static_cast<double>(o.coarse_samples), 16);
  check.at_least("scale_samples", static_cast<double>(o.scale_samples), 16);
  check.at_least("min_floor_vertices", static_cast<double>(o.min_floor_vertices), 3);
  check.in_closed("max_window_growth", o.max_window_growth, 1.0, 10.0);
  check.require(std::isfinite(o.max_tilt) && o.max_tilt > 0 && o.max_tilt < 1.5, "max_tilt",
                o.max_tilt, "(0, 1.5) rad");
  check.in_right_open("min_spread", o.min_spread, 0.0, 0.5);
  check.in_right_open("coarse_min_tilt", o.coarse_min_tilt, 0.0, 1.5, "rad");
  check.require(std::isfinite(o.start_quantile) && o.start_quantile > 0 && o.start_quantile < 1,
                "start_quantile", o.start_quantile, "a number in (0, 1)");
  check.non_negative("safeguard_tolerance", o.safeguard_tolerance, "m");
  check.require(o.blend == FloorBlend::vertical || o.blend == FloorBlend::rigid, "blend",
                to_string(o.blend), "\"vertical\" or \"rigid\"");
  check.at_least("threads", o.threads, 0);
}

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

namespace floor_detail {

using geometry::rotation_to_z;
using geometry::rotvec_to_z;
using geometry::se3_apply;
using geometry::se3_coefficients;
using geometry::se3_log;

std::uint64_t sample_threshold(std::size_t n, std::size_t samples) {
  if (n <= samples) return std::numeric_limits<std::uint64_t>::max();
  const double p = static_cast<double>(samples) / static_cast<double>(n);
  return static_cast<std::uint64_t>(p * 18446744073709551616.0);
}

double median_of(std::vector<double>& r) {
  if (r.empty()) return 0.0;
  const std::size_t k = r.size() / 2;
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(k), r.end());
  return r[k];
}

double robust_sigma(std::vector<double>& r, double min_sigma) {
  if (r.empty()) return min_sigma;
  const std::size_t k = r.size() / 2;
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(k), r.end());
  const double med = r[k];
  for (double& x : r) x = std::abs(x - med);
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(k), r.end());
  return std::max(1.4826 * r[k], min_sigma);
}

double weighted_quantile(std::vector<std::pair<double, double>>& vw, double q) {
  if (vw.empty()) return 0.0;
  double total = 0;
  for (const auto& e : vw) total += e.second;
  const double target = q * total;
  // Weighted quickselect: the smallest value v whose weight at or below it reaches target.
  // The weights are multiples of 2^-32 (FloorPoints::w), so every partial sum is exact and
  // the answer does not depend on the order of vw.
  std::size_t lo = 0, hi = vw.size();
  double below = 0;  // weight of the values left of lo (all smaller than those in [lo, hi))
  while (hi - lo > 1) {
    // Pivot: the median of three values.
    double a = vw[lo].first, b = vw[lo + (hi - lo) / 2].first, c = vw[hi - 1].first;
    if (a > b) std::swap(a, b);
    if (b > c) std::swap(b, c);
    if (a > b) std::swap(a, b);
    const double pivot = b;
    // Three-way partition of [lo, hi): < pivot, == pivot, > pivot.
    std::size_t lt = lo, i = lo, gt = hi;
    double wl = 0, we = 0;
    while (i < gt) {
      if (vw[i].first < pivot) {
        wl += vw[i].second;
        std::swap(vw[lt++], vw[i++]);
      } else if (vw[i].first > pivot) {
        std::swap(vw[i], vw[--gt]);
      } else {
        we += vw[i].second;
        ++i;
      }
    }
    if (lt > lo && below + wl >= target) {
      hi = lt;
    } else if (below + wl + we >= target) {
      return pivot;
    } else {
      below += wl + we;
      lo = gt;
      if (lo >= hi) return vw[hi - 1].first;  // (rounding of q * total: the largest value)
    }
  }
  return vw[lo].first;
}

double lower_sigma(std::vector<std::pair<double, double>>& rw, double min_sigma) {
  thread_local std::vector<std::pair<double, double>> below;
  below.clear();
  for (const auto& e : rw)
    if (e.first <= 0.0) below.emplace_back(-e.first, e.second);
  if (below.size() < 8) {
    std::vector<double> r(rw.size());
    for (std::size_t k = 0; k < rw.size(); ++k) r[k] = rw[k].first;
    return robust_sigma(r, min_sigma);
  }
  return std::max(1.4826 * weighted_quantile(below, 0.5), min_sigma);
}

double floor_level(const std::vector<std::pair<double, double>>& vw, double band) {
  if (vw.empty()) return 0.0;
  double zmin = vw[0].first, zmax = zmin;
  for (const auto& e : vw) zmin = std::min(zmin, e.first), zmax = std::max(zmax, e.first);
  // The weight of every +-band: bins of band / 3, summed over 7 bins (+-3) about each.
  constexpr int kPerBand = 3;
  const double bin = band / kPerBand;
  const double span = (zmax - zmin) / bin;
  if (!(span < 1e6)) return zmin;  // heights kilometres apart: nothing to measure
  const int nb = static_cast<int>(span) + 1;
  std::vector<double> w(static_cast<std::size_t>(nb), 0.0);
  for (const auto& e : vw)
    w[static_cast<std::size_t>(std::min(nb - 1, static_cast<int>((e.first - zmin) / bin)))] +=
        e.second;
  std::vector<double> mass(static_cast<std::size_t>(nb), 0.0);
  double best = 0;
  for (int i = 0; i < nb; ++i) {
    double m = 0;
    for (int d = std::max(0, i - kPerBand); d <= std::min(nb - 1, i + kPerBand); ++d)
      m += w[static_cast<std::size_t>(d)];
    mass[static_cast<std::size_t>(i)] = m;
    best = std::max(best, m);
  }
  int i0 = 0;
  while (i0 + 1 < nb && mass[static_cast<std::size_t>(i0)] < 0.25 * best) ++i0;
  // The weighted mean within +-band of that bin's centre, re-centred three times.
  double m = zmin + (i0 + 0.5) * bin;
  for (int it = 0; it < 3; ++it) {
    double sw = 0, swz = 0;
    for (const auto& e : vw)
      if (std::abs(e.first - m) <= band) sw += e.second, swz += e.second * e.first;
    if (!(sw > 0)) break;
    m = swz / sw;
  }
  return m;
}

Plane update_plane(const Plane& p, const Mat3d& R, const Vec3d& delta) {
  const double a = delta(1), b = delta(2), th = std::hypot(a, b);
  const double A = se3_coefficients(th).a;
  const Vec3d m(-b * A, a * A, std::cos(th));  // R_delta^T e_z
  Plane q;
  q.n = (R.transpose() * m).normalized();
  q.dc = -delta(0) + p.dc * m.z();  // -dtz - tz m_z with tz = -dc
  return q;
}

FitParams fit_params(const FloorRefineOptions& o, bool window, double extent) {
  FitParams p;
  p.tukey = o.robust_loss == RobustLoss::tukey;
  p.start_quantile = o.start_quantile;
  p.lower_scale = o.lower_scale;
  p.scale = o.robust_scale;
  p.min_sigma = o.min_sigma;
  p.tolerance = o.tolerance;
  p.max_iterations = o.max_iterations;
  p.scale_iterations = o.scale_iterations;
  p.max_tilt = window ? o.max_tilt : 0.0;
  p.min_spread = window ? o.min_spread * std::min(o.window_size, extent) : 0.0;
  return p;
}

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

namespace {

/// The floor vertices in index order: counts per fixed chunk, prefix sums, parallel copy.
/// Throws InputError for a vertex with a non-finite coordinate.
FloorPoints gather_floor(const Scene& scene, int threads, bool area_weights) {
  FloorPoints fp;
  const std::size_t nv = scene.mesh.num_vertices();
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
  fp.w.assign(count, 1.0);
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
  if (area_weights && !scene.mesh.faces.empty()) {
    // One third of each face's horizontal projected area to each of its floor vertices
    // (serial over the faces: a fixed summation order).
    std::vector<std::uint32_t> slot(nv, std::numeric_limits<std::uint32_t>::max());
    for (std::size_t k = 0; k < count; ++k) slot[fp.id[k]] = static_cast<std::uint32_t>(k);
    std::fill(fp.w.begin(), fp.w.end(), 0.0);
    const auto& V = scene.mesh.vertices;
    for (const Face& f : scene.mesh.faces) {
      if (f[0] >= nv || f[1] >= nv || f[2] >= nv) continue;  // the loaders reject these
      const Vec3d a = V[f[0]].cast<double>(), b = V[f[1]].cast<double>(),
                  c = V[f[2]].cast<double>();
      const double area =
          std::abs((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x())) /
          6.0;  // half the cross product, a third to each vertex
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t k = slot[f[e]];
        if (k != std::numeric_limits<std::uint32_t>::max()) fp.w[k] += area;
      }
    }
    double sum = 0;
    std::size_t n = 0;
    for (const double w : fp.w)
      if (w > 0) sum += w, ++n;
    if (n > 0) {
      // Mean 1, then rounded to a multiple of 2^-32 (at most 2^20): every sum of them below
      // 2^21 is then exact in double, whatever the order (weighted_quantile).
      const double inv = static_cast<double>(n) / sum;
      for (double& w : fp.w)
        w = std::min(std::ldexp(std::round(std::ldexp(w * inv, 32)), -32), 1048576.0);
    } else {
      std::fill(fp.w.begin(), fp.w.end(), 1.0);  // a floor without horizontal area
    }
  }
  return fp;
}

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
  return se3_log(rotvec_to_z(n), Vec3d(anchor.x(), anchor.y(), 0.0) - R * q);
}

/// Harmonic fill of the twists of the windows that are not fixed: the discrete Laplace
/// equation (each equals the mean of its 4-neighbours) with the fixed windows as boundary
/// values, solved directly (sparse Cholesky of the graph Laplacian; SPD because the window
/// grid is connected and at least one window is fixed). Returns the number of filled windows.
std::size_t fill_harmonic(const Grid& g, const std::vector<char>& fixed, std::vector<Twist>& tw) {
  const std::size_t nw = g.size();
  std::vector<int> unknown(nw, -1);
  int nu = 0;
  for (std::size_t k = 0; k < nw; ++k)
    if (!fixed[k]) unknown[k] = nu++;
  if (nu == 0) return 0;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<std::size_t>(nu) * 5);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nu, 6);
  const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
      const int r = unknown[k];
      if (r < 0) continue;
      int deg = 0;
      for (int e = 0; e < 4; ++e) {
        const int a = i + di[e], b = j + dj[e];
        if (a < 0 || b < 0 || a >= g.nx || b >= g.ny) continue;
        ++deg;
        const std::size_t kk = static_cast<std::size_t>(b) * g.nx + a;
        if (unknown[kk] >= 0) {
          trip.emplace_back(r, unknown[kk], -1.0);
        } else {
          rhs.block<1, 3>(r, 0) += tw[kk].w.transpose();
          rhs.block<1, 3>(r, 3) += tw[kk].v.transpose();
        }
      }
      trip.emplace_back(r, r, static_cast<double>(deg));
    }
  Eigen::SparseMatrix<double> L(nu, nu);
  L.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
  MOGRAS_CHECK(solver.info() == Eigen::Success,
               "floor refinement: the window interpolation system is singular");
  const Eigen::MatrixXd x = solver.solve(rhs);
  for (std::size_t k = 0; k < nw; ++k)
    if (unknown[k] >= 0) {
      tw[k].w = x.block<1, 3>(unknown[k], 0).transpose();
      tw[k].v = x.block<1, 3>(unknown[k], 3).transpose();
    }
  return static_cast<std::size_t>(nu);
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

}  // namespace

namespace {

/// Phase 1: the robust plane fit of the floor and, when its tilt exceeds coarse_min_tilt, the
/// rigid motion removing it, applied to the floor points. Sets res.coarse_*; false when the
/// fit fails (a degenerate floor).
bool coarse_alignment(FloorPoints& fp, const FloorRefineOptions& opt, const Phases& phases,
                      FloorRefineResult& res) {
  const std::size_t nf = fp.id.size();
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
    coarse_fit = phases.coarse_fit(fp, subset, c0, thr, cp);
    const FitResult& fr = coarse_fit;
    res.coarse_iterations = fr.iterations;
    if (!fr.ok) return false;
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
  return true;
}

/// Window states of the interpolation and the safeguard.
constexpr std::uint8_t kFitted = 0, kInterpolated = 1, kUncorrected = 2;
/// A window's region needs this many weighted floor vertices for the safeguard to judge it.
constexpr std::size_t kMinRegionVertices = 10;
/// Dense stride cells are measured on a sample of about this many weighted floor vertices.
constexpr std::size_t kCellSamples = 64;
/// Mixed into vertex ids for those samples.
constexpr std::uint32_t kRegionSalt = 0x27d4eb2fu;
/// m: the band of floor_level (the floor surface of a region and its noise).
constexpr double kLevelBand = 0.015;

/// Phase 3: the fitted windows' transforms as world twists (and their statistics in
/// res.windows); `valid` marks the fitted windows. Returns their number.
std::size_t fitted_twists(const Grid& g, const std::vector<FitResult>& fits, FloorRefineResult& res,
                          std::vector<Twist>& tw, std::vector<char>& valid) {
  const std::size_t nw = g.size();
  tw.assign(nw, Twist{});
  valid.assign(nw, 0);
  std::size_t nvalid = 0;
  for (std::size_t k = 0; k < nw; ++k) {
    const int i = static_cast<int>(k % g.nx), j = static_cast<int>(k / g.nx);
    FloorWindow& w = res.windows[k];
    const FitResult& f = fits[k];
    w.center = g.center(i, j);
    w.half_size = f.half > 0 ? f.half : g.half;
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
  return nvalid;
}

/// Phase 3, after the interpolation: every window's parameters from its twist.
void window_parameters(const std::vector<Twist>& tw, const std::vector<std::uint8_t>& state,
                       std::vector<FloorWindow>& windows) {
  for (std::size_t k = 0; k < windows.size(); ++k) {
    FloorWindow& w = windows[k];
    w.interpolated = state[k] == kInterpolated;
    w.uncorrected = state[k] == kUncorrected;
    w.rx = tw[k].w.x();
    w.ry = tw[k].w.y();
    // Vertical motion of the window centre on z = 0 (= -dc for fitted windows).
    w.tz = se3_apply(tw[k], Vec3d(w.center.x(), w.center.y(), 0.0)).z();
  }
}

/// For the vertical blend: the floor plane of each window, z = a x + b y + e as (a, b, e)
/// (the preimage of z = 0).
std::vector<Vec3d> window_planes(const std::vector<Twist>& tw) {
  std::vector<Vec3d> planes(tw.size());
  for (std::size_t k = 0; k < tw.size(); ++k) {
    const Vec3d o = se3_apply(tw[k], Vec3d::Zero());
    const Vec3d ex = se3_apply(tw[k], Vec3d::UnitX()) - o;
    const Vec3d ey = se3_apply(tw[k], Vec3d::UnitY()) - o;
    const Vec3d ez = se3_apply(tw[k], Vec3d::UnitZ()) - o;
    // n = R^T e_z = third row of R; n . p + t_z = 0.
    const Vec3d n(ex.z(), ey.z(), ez.z());
    planes[k] = Vec3d(-n.x() / n.z(), -n.y() / n.z(), -o.z() / n.z());
  }
  return planes;
}

/// Phase 3: the harmonic fill of the windows without a fit and, with opt.safeguard, the
/// never-worse rule (floor_refine.hpp): per window region (its square as fitted, or at the
/// largest growth) with at least kMinRegionVertices weighted floor vertices, its floor_level
/// before and after; a region farther from z = 0 after than before by more than
/// safeguard_tolerance moves its window one state up (fitted -> interpolated ->
/// uncorrected), or, when it is already uncorrected, every window whose blend reaches the
/// region. States only grow, and a region whose windows are all uncorrected is unchanged, so
/// this ends. Leaves the final twists and planes in `blend`; returns the window states.
std::vector<std::uint8_t> interpolate_with_safeguard(const FloorPoints& fp, const Grid& g,
                                                     const std::vector<FitResult>& fits,
                                                     const std::vector<Twist>& fitted,
                                                     const std::vector<char>& valid,
                                                     const FloorRefineOptions& opt, int threads,
                                                     Blend& blend, FloorRefineResult& res) {
  const std::size_t nw = g.size(), nf = fp.id.size();
  std::vector<std::uint8_t> state(nw);
  for (std::size_t k = 0; k < nw; ++k) state[k] = valid[k] ? kFitted : kInterpolated;
  std::size_t checked = 0;
  // The weighted floor points of every window's region: its square as fitted (grown), or
  // at the largest growth for windows without a fit (points bucketed by grid cell first).
  std::vector<std::vector<std::uint32_t>> region(nw);
  std::vector<double> region_half(nw);
  std::vector<double> before(nw, std::numeric_limits<double>::quiet_NaN());
  if (opt.safeguard) {
    // Weighted points bucketed by grid cell; a dense cell keeps a fixed hash-selected sample
    // of about kCellSamples (order independent), so a region costs what its sample does.
    std::vector<std::uint32_t> start(nw + 1, 0), cell(nf), count(nw, 0), order;
    for (std::size_t m = 0; m < nf; ++m) {
      cell[m] = static_cast<std::uint32_t>(cell_index(fp.y[m], g.y0, g.dy, g.ny)) *
                    static_cast<std::uint32_t>(g.nx) +
                static_cast<std::uint32_t>(cell_index(fp.x[m], g.x0, g.dx, g.nx));
      if (fp.w[m] > 0) ++count[cell[m]];
    }
    std::vector<std::uint64_t> thr(nw);
    for (std::size_t k = 0; k < nw; ++k) thr[k] = sample_threshold(count[k], kCellSamples);
    std::vector<char> keep(nf, 0);
    for (std::size_t m = 0; m < nf; ++m)
      if (fp.w[m] > 0 && sampled(fp.id[m] ^ kRegionSalt, thr[cell[m]])) {
        keep[m] = 1;
        ++start[cell[m] + 1];
      }
    for (std::size_t k = 0; k < nw; ++k) start[k + 1] += start[k];
    order.resize(start[nw]);
    {
      std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
      for (std::size_t m = 0; m < nf; ++m)
        if (keep[m]) order[fill[cell[m]]++] = static_cast<std::uint32_t>(m);
    }
#pragma omp parallel num_threads(threads)
    {
      std::vector<std::pair<double, double>> vw;
#pragma omp for schedule(dynamic, 16) reduction(+ : checked)
      for (std::size_t k = 0; k < nw; ++k) {
        const int i = static_cast<int>(k % g.nx), j = static_cast<int>(k / g.nx);
        const Vec2d c = g.center(i, j);
        // Fitted: the window as fitted; else grown like a window (x 1.25 per step, up to
        // max_window_growth) until it holds kMinRegionVertices.
        const bool fitted_window = fits[k].half > 0;
        const double hmax = g.half * opt.max_window_growth;
        double h = fitted_window ? fits[k].half : g.half;
        std::vector<std::uint32_t>& rg = region[k];
        while (true) {
          rg.clear();
          for_points_in_square(fp, g, start, order, c, h,
                               [&](std::uint32_t m) { rg.push_back(m); });
          if (fitted_window || rg.size() >= kMinRegionVertices || h >= hmax) break;
          h = std::min(1.25 * h, hmax);
        }
        region_half[k] = h;
        if (rg.size() < kMinRegionVertices) {
          rg.clear();
          continue;
        }
        vw.clear();
        for (const std::uint32_t m : rg) vw.emplace_back(fp.z[m], fp.w[m]);
        before[k] = floor_level(vw, kLevelBand);
        ++checked;
      }
    }
    res.checked_regions = checked;
  }
  std::vector<Twist>& tw = blend.twists;
  std::vector<double> change(nw, 0.0);
  for (;;) {
    std::vector<char> fixed(nw);
    tw.assign(nw, Twist{});
    for (std::size_t k = 0; k < nw; ++k) {
      fixed[k] = state[k] != kInterpolated;
      if (state[k] == kFitted) tw[k] = fitted[k];
    }
    fill_harmonic(g, fixed, tw);
    blend.planes = window_planes(tw);
    if (!opt.safeguard) break;
#pragma omp parallel num_threads(threads)
    {
      std::vector<std::pair<double, double>> vw;
#pragma omp for schedule(dynamic, 16)
      for (std::size_t k = 0; k < nw; ++k) {
        if (std::isnan(before[k])) continue;
        vw.clear();
        for (const std::uint32_t m : region[k])
          vw.emplace_back(blend_point(blend, Vec3d(fp.x[m], fp.y[m], fp.z[m])).z(), fp.w[m]);
        change[k] = std::abs(floor_level(vw, kLevelBand)) - std::abs(before[k]);
      }
    }
    std::vector<std::uint8_t> next = state;
    bool worse = false;
    for (std::size_t k = 0; k < nw; ++k) {
      if (std::isnan(before[k]) || !(change[k] > opt.safeguard_tolerance)) continue;
      worse = true;
      if (state[k] != kUncorrected) {
        next[k] = std::max<std::uint8_t>(next[k], state[k] + 1);
        continue;
      }
      // Already uncorrected: every window whose blend reaches a point of the region.
      const int i = static_cast<int>(k % g.nx), j = static_cast<int>(k / g.nx);
      const Vec2d c = g.center(i, j);
      const double h = region_half[k];
      const int a0 = std::max(0, cell_index(c.x() - h, g.x0, g.dx, g.nx) - 1),
                a1 = std::min(g.nx - 1, cell_index(c.x() + h, g.x0, g.dx, g.nx) + 1),
                b0 = std::max(0, cell_index(c.y() - h, g.y0, g.dy, g.ny) - 1),
                b1 = std::min(g.ny - 1, cell_index(c.y() + h, g.y0, g.dy, g.ny) + 1);
      for (int b = b0; b <= b1; ++b)
        for (int a = a0; a <= a1; ++a) {
          const std::size_t kk = static_cast<std::size_t>(b) * g.nx + a;
          if (state[kk] != kUncorrected) next[kk] = std::max<std::uint8_t>(next[kk], state[kk] + 1);
        }
    }
    // A worse region whose windows are all uncorrected cannot occur (its points are then
    // unchanged); stop rather than loop should rounding ever say otherwise.
    if (!worse || next == state) break;
    state.swap(next);
    ++res.safeguard_rounds;
  }
  res.worst_region_change = checked > 0 ? -std::numeric_limits<double>::infinity() : 0.0;
  for (std::size_t k = 0; k < nw; ++k) {
    if (!std::isnan(before[k]))
      res.worst_region_change = std::max(res.worst_region_change, change[k]);
    res.interpolated_windows += state[k] == kInterpolated ? 1u : 0u;
    res.safeguard_interpolated += valid[k] && state[k] == kInterpolated ? 1u : 0u;
    res.safeguard_uncorrected += state[k] == kUncorrected ? 1u : 0u;
  }
  return state;
}

}  // namespace

FloorRefineResult refine(Scene& scene, const FloorRefineOptions& opt, const Phases& phases) {
  validate(opt);
  Stopwatch clock;
  FloorRefineResult res;
  const std::size_t nv = scene.mesh.num_vertices();
  MOGRAS_CHECK(scene.labels.size() == nv, "scene " << scene.id << ": " << scene.labels.size()
                                                   << " labels for " << nv << " vertices");
  MOGRAS_CHECK(nv < std::numeric_limits<std::uint32_t>::max(), "scene too large");
  FloorPoints fp = gather_floor(scene, phases.threads, opt.area_weights);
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
  if (!coarse_alignment(fp, opt, phases, res))
    return skip("degenerate floor: the global robust plane fit of " + std::to_string(nf) +
                " floor vertices failed (collinear or coincident points)");

  // 2. Windows.
  const Grid g = make_grid(fp, opt);
  res.grid_nx = g.nx;
  res.grid_ny = g.ny;
  const std::size_t nw = g.size();
  res.windows.resize(nw);
  std::vector<FitResult> fits(nw);
  const FitParams wp = fit_params(opt, true, g.extent);
  Stopwatch window_clock;
  phases.fit_windows(fp, g, opt, wp, phases.threads, res.windows, fits);
  res.seconds_windows = window_clock.seconds();

  // 3. Window transforms as world twists; interpolation of the invalid windows; the
  // safeguard.
  Blend blend;
  blend.grid = g;
  blend.coarse_rotation = res.coarse_rotation;
  blend.coarse_translation = res.coarse_translation;
  blend.coarse_applied = res.coarse_applied;
  blend.rigid = opt.blend == FloorBlend::rigid;
  std::vector<Twist> fitted;
  std::vector<char> valid;
  if (fitted_twists(g, fits, res, fitted, valid) == 0)
    return skip("no usable window: none of the " + std::to_string(nw) + " windows has " +
                std::to_string(opt.min_floor_vertices) +
                " floor vertices spread over it with a tilt below max_tilt");
  std::vector<std::uint8_t> state =
      interpolate_with_safeguard(fp, g, fits, fitted, valid, opt, phases.threads, blend, res);
  window_parameters(blend.twists, state, res.windows);

  // 4. Apply to every vertex.
  phases.apply(scene.mesh.vertices, blend, phases.threads);
  res.applied = true;
  res.after = floor_stats(scene);
  res.seconds = clock.seconds();
  return res;
}

}  // namespace floor_detail

}  // namespace mogras::scene
