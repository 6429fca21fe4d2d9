#include "mogras/scene/floor_surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"

namespace mogras::scene {

void validate(const FloorSurfaceOptions& o) {
  const OptionCheck check("floor_surface");
  check.in_left_open("cell_size", o.cell_size, 0.0, 0.5, "m");
  check.non_negative("max_abs_z", o.max_abs_z, "m");
  check.in_closed("min_normal_z", o.min_normal_z, 0.0, 1.0);
  check.non_negative("fill_radius", o.fill_radius, "m");
}

bool is_floor_surface_face(const Scene& scene, std::size_t face, const FloorSurfaceOptions& o) {
  const Face& f = scene.mesh.faces[face];
  int nfloor = 0;
  for (std::uint32_t v : f) nfloor += is_floor(scene.labels[v]) ? 1 : 0;
  if (nfloor < 2) return false;
  const Vec3d a = scene.mesh.vertices[f[0]].cast<double>();
  const Vec3d b = scene.mesh.vertices[f[1]].cast<double>();
  const Vec3d c = scene.mesh.vertices[f[2]].cast<double>();
  if (std::abs(a.z()) > o.max_abs_z || std::abs(b.z()) > o.max_abs_z ||
      std::abs(c.z()) > o.max_abs_z)
    return false;
  const Vec3d n = (b - a).cross(c - a);
  const double nn = n.norm();
  return nn > 0 && std::abs(n.z()) >= o.min_normal_z * nn;
}

namespace {

// Height of the plane of triangle (a, b, c) at (x, y) when its closed x-y projection contains
// the point (barycentric coordinates >= -eps of the projected area); NaN otherwise.
double face_height_at(const Vec3d& a, const Vec3d& b, const Vec3d& c, double x, double y) {
  const double d = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  if (d == 0) return std::numeric_limits<double>::quiet_NaN();
  const double wb = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / d;
  const double wc = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / d;
  const double wa = 1.0 - wb - wc;
  const double eps = 1e-12;
  if (wa < -eps || wb < -eps || wc < -eps) return std::numeric_limits<double>::quiet_NaN();
  return wa * a.z() + wb * b.z() + wc * c.z();
}

void check_labels(const Scene& scene) {
  if (scene.labels.size() != scene.mesh.num_vertices())
    throw InputError(scene.source.empty() ? scene.id : scene.source, "labels",
                     std::to_string(scene.labels.size()) + " labels for " +
                         std::to_string(scene.mesh.num_vertices()) + " vertices");
}

}  // namespace

geometry::HeightMap build_floor_surface(const Scene& scene, const FloorSurfaceOptions& o) {
  validate(o);
  check_labels(scene);
  if (!o.enabled) return {};
  std::vector<std::uint32_t> faces;
  Vec2d lo = Vec2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t f = 0; f < scene.mesh.faces.size(); ++f) {
    if (!is_floor_surface_face(scene, f, o)) continue;
    faces.push_back(std::uint32_t(f));
    for (std::uint32_t v : scene.mesh.faces[f]) {
      const Vec2d p = scene.mesh.vertices[v].head<2>().cast<double>();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (faces.empty()) return {};
  const double h = o.cell_size;
  const Vec2d origin = lo - Vec2d::Constant(o.fill_radius + h);
  const int nx = int(std::ceil((hi.x() - origin.x() + o.fill_radius + h) / h));
  const int ny = int(std::ceil((hi.y() - origin.y() + o.fill_radius + h) / h));
  std::vector<float> s(std::size_t(nx) * std::size_t(ny), std::nanf(""));
  std::vector<double> best(s.size(), -std::numeric_limits<double>::infinity());

  // Measured samples: the highest floor face above each sample point.
  for (std::uint32_t f : faces) {
    const Face& t = scene.mesh.faces[f];
    const Vec3d a = scene.mesh.vertices[t[0]].cast<double>();
    const Vec3d b = scene.mesh.vertices[t[1]].cast<double>();
    const Vec3d c = scene.mesh.vertices[t[2]].cast<double>();
    const double x0 = std::min({a.x(), b.x(), c.x()}), x1 = std::max({a.x(), b.x(), c.x()});
    const double y0 = std::min({a.y(), b.y(), c.y()}), y1 = std::max({a.y(), b.y(), c.y()});
    // Sample points origin + h (i + 1/2) in [x0, x1] (one extra on each side; the test is exact).
    const int i0 = std::max(0, int(std::floor((x0 - origin.x()) / h - 0.5))),
              i1 = std::min(nx - 1, int(std::ceil((x1 - origin.x()) / h - 0.5)));
    const int j0 = std::max(0, int(std::floor((y0 - origin.y()) / h - 0.5))),
              j1 = std::min(ny - 1, int(std::ceil((y1 - origin.y()) / h - 0.5)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double x = origin.x() + h * (i + 0.5), y = origin.y() + h * (j + 0.5);
        const double z = face_height_at(a, b, c, x, y);
        const std::size_t id = std::size_t(i) + std::size_t(nx) * std::size_t(j);
        if (!std::isnan(z) && z > best[id]) best[id] = z;
      }
  }
  for (std::size_t id = 0; id < s.size(); ++id)
    if (std::isfinite(best[id])) s[id] = float(best[id]);

  // Hole filling, one ring per pass from the state before the pass.
  const int passes = int(std::ceil(o.fill_radius / h - 1e-9));
  std::vector<float> next;
  for (int p = 0; p < passes; ++p) {
    next = s;
    bool changed = false;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t id = std::size_t(i) + std::size_t(nx) * std::size_t(j);
        if (!std::isnan(s[id])) continue;
        double sum = 0;
        int n = 0;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int a = i + di, b = j + dj;
            if ((di == 0 && dj == 0) || a < 0 || b < 0 || a >= nx || b >= ny) continue;
            const float v = s[std::size_t(a) + std::size_t(nx) * std::size_t(b)];
            if (!std::isnan(v)) {
              sum += v;
              ++n;
            }
          }
        if (n > 0) {
          next[id] = float(sum / n);
          changed = true;
        }
      }
    s.swap(next);
    if (!changed) break;
  }
  return geometry::HeightMap(origin, h, nx, ny, std::move(s));
}

double floor_surface_height_ref(const Scene& scene, double x, double y,
                                const FloorSurfaceOptions& o) {
  double best = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t f = 0; f < scene.mesh.faces.size(); ++f) {
    if (!is_floor_surface_face(scene, f, o)) continue;
    const Face& t = scene.mesh.faces[f];
    const double z = face_height_at(scene.mesh.vertices[t[0]].cast<double>(),
                                    scene.mesh.vertices[t[1]].cast<double>(),
                                    scene.mesh.vertices[t[2]].cast<double>(), x, y);
    if (!std::isnan(z) && (std::isnan(best) || z > best)) best = z;
  }
  return best;
}

}  // namespace mogras::scene
