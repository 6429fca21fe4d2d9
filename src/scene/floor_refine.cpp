// Floor refinement, the optimised implementation: structure-of-arrays window buffers, windows
// bucketed by grid cell, OpenMP over windows and vertices. The reference is
// floor_refine_ref.cpp; the shared scaffolding and the driver floor_refine_shared.cpp.
#include "mogras/scene/floor_refine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "floor_refine_shared.hpp"
#include "mogras/geometry/rotation.hpp"

namespace mogras::scene {

namespace {

using namespace floor_detail;
using geometry::rotation_to_z;

/// A window's floor points relative to the window centre.
struct WindowBuffers {
  std::vector<double> x, y, z, w;     ///< w: the fit weight (FloorPoints::w)
  std::vector<std::uint32_t> sample;  ///< positions (into x, y, z) sampled for the MAD
  std::vector<double> r;
  std::vector<std::pair<double, double>> rw;  ///< (value, weight) of the samples
};

/// The weighted start quantile of the sampled heights.
double start_height(WindowBuffers& wb, double q) {
  wb.rw.resize(wb.sample.size());
  for (std::size_t k = 0; k < wb.sample.size(); ++k)
    wb.rw[k] = {wb.z[wb.sample[k]], wb.w[wb.sample[k]]};
  return weighted_quantile(wb.rw, q);
}

FitResult fit_window(WindowBuffers& wb, const FitParams& fp) {
  FitResult out;
  const std::size_t n = wb.x.size();
  const double* X = wb.x.data();
  const double* Y = wb.y.data();
  const double* Z = wb.z.data();
  const double* W = wb.w.data();
  {
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) s += Z[i] * Z[i];
    out.rms_before = n ? std::sqrt(s / static_cast<double>(n)) : 0.0;
  }
  // Start from the horizontal plane through the start quantile of the heights (robust to a
  // large offset and, below the median, to clutter above the floor).
  Plane pl;
  pl.dc = start_height(wb, fp.start_quantile);
  double cst = fp.scale * fp.min_sigma;
  double s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (int it = 0; it < fp.max_iterations; ++it) {
    const Mat3d R = rotation_to_z(pl.n);
    const double r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1),
                 r12 = R(1, 2), r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2), tz = -pl.dc;
    if (it < fp.scale_iterations) {
      if (fp.lower_scale) {
        wb.rw.resize(wb.sample.size());
        for (std::size_t k = 0; k < wb.sample.size(); ++k) {
          const std::uint32_t i = wb.sample[k];
          wb.rw[k] = {r20 * X[i] + r21 * Y[i] + r22 * Z[i] + tz, W[i]};
        }
        cst = fp.scale * lower_sigma(wb.rw, fp.min_sigma);
      } else {
        wb.r.resize(wb.sample.size());
        for (std::size_t k = 0; k < wb.sample.size(); ++k) {
          const std::uint32_t i = wb.sample[k];
          wb.r[k] = r20 * X[i] + r21 * Y[i] + r22 * Z[i] + tz;
        }
        cst = fp.scale * robust_sigma(wb.r, fp.min_sigma);
      }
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
        const double w = q > 0.0 ? W[i] * q * q : 0.0;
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
        const double w = W[i] * (a <= cst ? 1.0 : cst / a);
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

// 1. Coarse fit.
FitResult coarse_fit(const FloorPoints& fp, const std::vector<std::size_t>& subset, const Vec3d& c0,
                     std::uint64_t thr, const FitParams& cp) {
  WindowBuffers wb;
  for (const std::size_t k : subset) {
    if (sampled(fp.id[k], thr)) wb.sample.push_back(static_cast<std::uint32_t>(wb.x.size()));
    wb.x.push_back(fp.x[k] - c0.x());
    wb.y.push_back(fp.y[k] - c0.y());
    wb.z.push_back(fp.z[k]);
    wb.w.push_back(fp.w[k]);
  }
  return fit_window(wb, cp);
}

// 2. Window fits: the floor points bucketed by grid cell, OpenMP over the windows.
void fit_windows(const FloorPoints& fp, const Grid& g, const FloorRefineOptions& opt,
                 const FitParams& wp, int threads, std::vector<FloorWindow>& windows,
                 std::vector<FitResult>& fits) {
  const std::size_t nw = g.size(), nf = fp.id.size();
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
  // Only the weighted points take part in the fits.
  for (std::size_t m = 0; m < nf; ++m)
    if (fp.w[m] > 0) ++start[cell[m] + 1];
  for (std::size_t k = 0; k < nw; ++k) start[k + 1] += start[k];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t m = 0; m < nf; ++m)
      if (fp.w[m] > 0) order[fill[cell[m]]++] = static_cast<std::uint32_t>(m);
  }
#pragma omp parallel num_threads(threads)
  {
    WindowBuffers wb;
    std::vector<std::uint32_t> ids;
    std::vector<double> steps;
    std::vector<std::size_t> count;
#pragma omp for schedule(dynamic, 1)
    for (std::size_t k = 0; k < nw; ++k) {
      const int i = static_cast<int>(k % g.nx), j = static_cast<int>(k / g.nx);
      const Vec2d c = g.center(i, j);
      // The growth sequence h_0 = half, h_{s+1} = min(1.25 h_s, hmax) (as the reference).
      const double hmax = g.half * opt.max_window_growth;
      steps.assign(1, g.half);
      while (steps.back() < hmax && steps.size() < 64)
        steps.push_back(std::min(1.25 * steps.back(), hmax));
      // Gather at the base size; a window short of floor is gathered once more at hmax and
      // takes the first size of the sequence that holds enough (the Chebyshev distance of
      // each point from the centre decides the sizes it is inside of).
      double h = g.half;
      bool grown = false;
      for (int pass = 0; pass < 2; ++pass) {
        grown = pass == 1;
        const double hg = pass == 0 ? g.half : hmax;
        wb.x.clear();
        wb.y.clear();
        wb.z.clear();
        wb.w.clear();
        wb.sample.clear();
        ids.clear();
        // (Only weighted points are bucketed.)
        for_points_in_square(fp, g, start, order, c, hg, [&](std::uint32_t m) {
          wb.x.push_back(fp.x[m] - c.x());
          wb.y.push_back(fp.y[m] - c.y());
          wb.z.push_back(fp.z[m]);
          wb.w.push_back(fp.w[m]);
          ids.push_back(fp.id[m]);
        });
        if (pass == 1 || wb.x.size() >= opt.min_floor_vertices || steps.size() == 1) break;
      }
      if (grown && wb.x.size() >= opt.min_floor_vertices) {
        // Counts per size of the sequence; then keep the points inside the chosen size.
        count.assign(steps.size(), 0);
        for (std::size_t m = 0; m < wb.x.size(); ++m) {
          const double d = std::max(std::abs(wb.x[m]), std::abs(wb.y[m]));
          std::size_t s = 0;
          while (d > steps[s]) ++s;  // d <= hmax = steps.back() after the second pass
          ++count[s];
        }
        std::size_t sel = 0, acc = count[0];
        while (acc < opt.min_floor_vertices && sel + 1 < steps.size()) acc += count[++sel];
        h = steps[sel];
        if (sel + 1 < steps.size()) {
          std::size_t o = 0;
          for (std::size_t m = 0; m < wb.x.size(); ++m)
            if (std::abs(wb.x[m]) <= h && std::abs(wb.y[m]) <= h) {
              wb.x[o] = wb.x[m];
              wb.y[o] = wb.y[m];
              wb.z[o] = wb.z[m];
              wb.w[o] = wb.w[m];
              ids[o] = ids[m];
              ++o;
            }
          wb.x.resize(o);
          wb.y.resize(o);
          wb.z.resize(o);
          wb.w.resize(o);
          ids.resize(o);
        }
      } else if (grown) {
        h = hmax;  // still short of floor at the largest size
      }
      windows[k].floor_vertices = wb.x.size();
      if (wb.x.size() < opt.min_floor_vertices) continue;
      const std::uint64_t thr = sample_threshold(wb.x.size(), opt.scale_samples);
      for (std::size_t m = 0; m < ids.size(); ++m)
        if (sampled(ids[m], thr)) wb.sample.push_back(static_cast<std::uint32_t>(m));
      fits[k] = fit_window(wb, wp);
      fits[k].half = h;
    }
  }
}

// 4. Vertex update: the four windows around each vertex, OpenMP over the vertices.
void apply(std::vector<Vec3f>& V, const Blend& bl, int threads) {
  const Mat3d& Rc = bl.coarse_rotation;
  const Vec3d& tc = bl.coarse_translation;
  const bool coarse = bl.coarse_applied;
  const std::size_t nv = V.size();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3d p = coarse ? Vec3d(Rc * V[v].cast<double>() + tc) : Vec3d(V[v].cast<double>());
    V[v] = blend_point(bl, p).cast<float>();
  }
}

}  // namespace

FloorRefineResult refine_floor(Scene& scene, const FloorRefineOptions& opt) {
  Phases phases;
  phases.threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  phases.coarse_fit = coarse_fit;
  phases.fit_windows = fit_windows;
  phases.apply = apply;
  return floor_detail::refine(scene, opt, phases);
}

}  // namespace mogras::scene
