// Floor refinement, the reference implementation: one Eigen vector per point, plain loops,
// every window scans every floor vertex, every vertex visits every window, no OpenMP. The
// optimised implementation is floor_refine.cpp; the shared scaffolding and the driver
// floor_refine_shared.cpp.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "floor_refine_shared.hpp"
#include "mogras/geometry/rotation.hpp"
#include "mogras/scene/floor_refine.hpp"

namespace mogras::scene {

namespace {

using namespace floor_detail;
using geometry::rotation_to_z;

/// Robust weight of a residual r with loss constant c.
double robust_weight(bool tukey, double r, double c) {
  const double a = std::abs(r);
  if (tukey) {
    if (a >= c) return 0.0;
    const double q = 1.0 - (r / c) * (r / c);
    return q * q;
  }
  return a <= c ? 1.0 : c / a;
}

FitResult fit_window_ref(const std::vector<Vec3d>& pts, const std::vector<double>& wt,
                         const std::vector<bool>& is_sample, const FitParams& fp) {
  FitResult out;
  const std::size_t n = pts.size();
  double s = 0;
  for (const Vec3d& p : pts) s += p.z() * p.z();
  out.rms_before = std::sqrt(s / static_cast<double>(n));
  Plane pl;
  {
    std::vector<std::pair<double, double>> zs;
    for (std::size_t i = 0; i < n; ++i)
      if (is_sample[i]) zs.emplace_back(pts[i].z(), wt[i]);
    pl.dc = weighted_quantile(zs, fp.start_quantile);
  }
  double cst = fp.scale * fp.min_sigma;
  Mat3d A = Mat3d::Zero();
  Mat3d cov = Mat3d::Zero();  // weighted moments of (1, u_x, u_y)
  for (int it = 0; it < fp.max_iterations; ++it) {
    const Mat3d R = rotation_to_z(pl.n);
    const double tz = -pl.dc;
    if (it < fp.scale_iterations) {
      std::vector<std::pair<double, double>> rs;
      for (std::size_t i = 0; i < n; ++i)
        if (is_sample[i]) rs.emplace_back((R * pts[i]).z() + tz, wt[i]);
      if (fp.lower_scale) {
        cst = fp.scale * lower_sigma(rs, fp.min_sigma);
      } else {
        std::vector<double> r;
        for (const auto& e : rs) r.push_back(e.first);
        cst = fp.scale * robust_sigma(r, fp.min_sigma);
      }
    }
    A.setZero();
    cov.setZero();
    Vec3d b = Vec3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3d u = R * pts[i];
      const double r = u.z() + tz;
      const double w = wt[i] * robust_weight(fp.tukey, r, cst);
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

// 1. Coarse fit.
FitResult coarse_fit_ref(const FloorPoints& fp, const std::vector<std::size_t>& subset,
                         const Vec3d& c0, std::uint64_t thr, const FitParams& cp) {
  std::vector<Vec3d> pts;
  std::vector<double> wt;
  std::vector<bool> smp;
  for (const std::size_t k : subset) {
    pts.push_back(Vec3d(fp.x[k], fp.y[k], fp.z[k]) - c0);
    wt.push_back(fp.w[k]);
    smp.push_back(sampled(fp.id[k], thr));
  }
  return fit_window_ref(pts, wt, smp, cp);
}

// 2. Window fits: every window scans every floor vertex.
void fit_windows_ref(const FloorPoints& fp, const Grid& g, const FloorRefineOptions& opt,
                     const FitParams& wp, int /*threads*/, std::vector<FloorWindow>& windows,
                     std::vector<FitResult>& fits) {
  const std::size_t nw = g.size(), nf = fp.id.size();
  for (std::size_t k = 0; k < nw; ++k) {
    const int i = static_cast<int>(k % g.nx), j = static_cast<int>(k / g.nx);
    const Vec2d c = g.center(i, j);
    std::vector<Vec3d> pts;
    std::vector<double> wt;
    std::vector<std::uint32_t> ids;
    double half = g.half;
    // Grown by 1.25 per step up to max_window_growth while it holds too few floor vertices.
    for (double h = g.half;; h = std::min(1.25 * h, g.half * opt.max_window_growth)) {
      pts.clear();
      wt.clear();
      ids.clear();
      for (std::size_t m = 0; m < nf; ++m)
        if (std::abs(fp.x[m] - c.x()) <= h && std::abs(fp.y[m] - c.y()) <= h && fp.w[m] > 0) {
          pts.emplace_back(fp.x[m] - c.x(), fp.y[m] - c.y(), fp.z[m]);
          wt.push_back(fp.w[m]);
          ids.push_back(fp.id[m]);
        }
      if (pts.size() >= opt.min_floor_vertices || h >= g.half * opt.max_window_growth) {
        half = h;
        break;
      }
    }
    windows[k].floor_vertices = pts.size();
    if (pts.size() < opt.min_floor_vertices) continue;
    const std::uint64_t thr = sample_threshold(pts.size(), opt.scale_samples);
    std::vector<bool> smp(pts.size());
    for (std::size_t m = 0; m < pts.size(); ++m) smp[m] = sampled(ids[m], thr);
    fits[k] = fit_window_ref(pts, wt, smp, wp);
    fits[k].half = half;
  }
}

// 4. Vertex update: every vertex visits every window (bilinear hat weights).
void apply_ref(std::vector<Vec3f>& V, const Blend& bl, int /*threads*/) {
  const Grid& g = bl.grid;
  const std::vector<Twist>& tw = bl.twists;
  const std::vector<Vec3d>& planes = bl.planes;
  const std::size_t nw = g.size();
  for (std::size_t v = 0; v < V.size(); ++v) {
    const Vec3d p = bl.coarse_rotation * V[v].cast<double>() + bl.coarse_translation;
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
    if (bl.rigid) {
      const geometry::RigidMotion m = geometry::se3_exp(t);
      q = m.R * p + m.t;
    } else {
      q = Vec3d(p.x(), p.y(), p.z() - dz);
    }
    V[v] = q.cast<float>();
  }
}

}  // namespace

FloorRefineResult refine_floor_ref(Scene& scene, const FloorRefineOptions& opt) {
  Phases phases;
  phases.threads = 1;
  phases.coarse_fit = coarse_fit_ref;
  phases.fit_windows = fit_windows_ref;
  phases.apply = apply_ref;
  return floor_detail::refine(scene, opt, phases);
}

}  // namespace mogras::scene
