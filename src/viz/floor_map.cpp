#include "mogras/viz/floor_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "mogras/core/error.hpp"
#include "mogras/viz/colormap.hpp"

namespace mogras::viz {

namespace {

bool floor_face(const Face& f, const std::vector<scene::Label>& labels) {
  return scene::is_floor(labels[f[0]]) && scene::is_floor(labels[f[1]]) &&
         scene::is_floor(labels[f[2]]);
}

std::string mm_label(double metres, bool sign) {
  char buf[32];
  const long v = std::lround(1e3 * metres);
  std::snprintf(buf, sizeof buf, sign && v > 0 ? "+%ld" : "%ld", v);
  return buf;
}

std::string metres_label(double m) {
  char buf[32];
  if (m >= 1.0)
    std::snprintf(buf, sizeof buf, "%g M", m);
  else
    std::snprintf(buf, sizeof buf, "%g CM", 100.0 * m);
  return buf;
}

constexpr Rgb kWindow{110, 110, 110};
constexpr Rgb kInterpolated{200, 0, 200};

}  // namespace

std::vector<float> floor_heights(const geometry::TriMesh& mesh,
                                 const std::vector<scene::Label>& labels, double x0, double y1,
                                 double ppm, int w, int h) {
  MOGRAS_CHECK(labels.size() == mesh.num_vertices(), "floor_heights: one label per vertex");
  std::vector<float> z(static_cast<std::size_t>(w) * static_cast<std::size_t>(h),
                       std::numeric_limits<float>::quiet_NaN());
  for (const Face& f : mesh.faces) {
    if (!floor_face(f, labels)) continue;
    // Pixel coordinates (continuous; pixel centres at +0.5).
    double px[3], py[3], pz[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3f& v = mesh.vertices[f[static_cast<std::size_t>(k)]];
      px[k] = (double(v.x()) - x0) * ppm;
      py[k] = (y1 - double(v.y())) * ppm;
      pz[k] = v.z();
    }
    const double area = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
    if (std::abs(area) < 1e-12) continue;
    const int xa = std::max(0, static_cast<int>(std::floor(std::min({px[0], px[1], px[2]}))));
    const int xb = std::min(w - 1, static_cast<int>(std::floor(std::max({px[0], px[1], px[2]}))));
    const int ya = std::max(0, static_cast<int>(std::floor(std::min({py[0], py[1], py[2]}))));
    const int yb = std::min(h - 1, static_cast<int>(std::floor(std::max({py[0], py[1], py[2]}))));
    for (int y = ya; y <= yb; ++y)
      for (int x = xa; x <= xb; ++x) {
        const double cx = x + 0.5, cy = y + 0.5;
        const double w0 = ((px[1] - cx) * (py[2] - cy) - (px[2] - cx) * (py[1] - cy)) / area;
        const double w1 = ((px[2] - cx) * (py[0] - cy) - (px[0] - cx) * (py[2] - cy)) / area;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const auto v = static_cast<float>(w0 * pz[0] + w1 * pz[1] + w2 * pz[2]);
        float& out = z[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                       static_cast<std::size_t>(x)];
        if (std::isnan(out) || v > out) out = v;
      }
  }
  return z;
}

Image floor_map(const geometry::TriMesh& before, const geometry::TriMesh& after,
                const std::vector<scene::Label>& labels, const scene::FloorRefineResult& result,
                const FloorMapOptions& options, FloorMapLayout* layout_out) {
  MOGRAS_CHECK(before.num_vertices() == after.num_vertices() &&
                   before.faces.size() == after.faces.size() &&
                   labels.size() == before.num_vertices(),
               "floor_map: before and after must be the same mesh with one label per vertex");
  // The floor's extent (both states) and the colour range (before).
  double lo_x = 1e300, lo_y = 1e300, hi_x = -1e300, hi_y = -1e300;
  std::vector<double> abs_z;
  for (const geometry::TriMesh* m : {&before, &after})
    for (std::size_t i = 0; i < m->num_vertices(); ++i) {
      if (!scene::is_floor(labels[i])) continue;
      const Vec3f& v = m->vertices[i];
      lo_x = std::min(lo_x, double(v.x()));
      hi_x = std::max(hi_x, double(v.x()));
      lo_y = std::min(lo_y, double(v.y()));
      hi_y = std::max(hi_y, double(v.y()));
      if (m == &before) abs_z.push_back(std::abs(double(v.z())));
    }
  bool any_face = false;
  for (const Face& f : before.faces) any_face = any_face || floor_face(f, labels);
  if (!any_face || !(hi_x > lo_x) || !(hi_y > lo_y))
    throw Error("floor map: the scene has no floor faces (labels 2, 20) to draw");
  FloorMapLayout L;
  const double side = std::max(hi_x - lo_x, hi_y - lo_y);
  L.ppm = options.pixels_per_metre > 0 ? options.pixels_per_metre
                                       : std::clamp(480.0 / side, 20.0, 400.0);
  L.range = options.range;
  if (!(L.range > 0)) {
    std::sort(abs_z.begin(), abs_z.end());
    const double q = abs_z[std::min(
        abs_z.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(abs_z.size())))];
    L.range = std::max(0.005, std::ceil(q * 1e3 - 1e-9) * 1e-3);
  }
  const double pad = 0.05;  // m around the floor
  L.x0 = lo_x - pad;
  L.y1 = hi_y + pad;
  L.panel_width = std::max(1, static_cast<int>(std::ceil((hi_x - lo_x + 2 * pad) * L.ppm)));
  L.panel_height = std::max(1, static_cast<int>(std::ceil((hi_y - lo_y + 2 * pad) * L.ppm)));
  const int margin = 20, gap = 24, title_h = options.title.empty() ? 0 : 30, label_h = 26;
  L.panel_top = {margin + title_h + label_h, margin + title_h + label_h};
  L.panel_left = {margin, margin + L.panel_width + gap};
  L.bar_left = L.panel_left[1] + L.panel_width + gap + 10;
  L.bar_top = L.panel_top[0] + 30;
  L.bar_width = 18;
  L.bar_height = std::max(100, std::min(L.panel_height - 20, 400));
  const int width = L.bar_left + L.bar_width + 8 + Image::text_width("+000", 2) + margin;
  const int height = L.panel_top[0] + std::max(L.panel_height, L.bar_height + 40) + 60 + margin;
  Image img(width, height, kPaper);

  // The panels.
  const geometry::TriMesh* meshes[2] = {&before, &after};
  const scene::FloorStats* stats[2] = {&result.before, &result.after};
  const char* names[2] = {"BEFORE", "AFTER"};
  for (int p = 0; p < 2; ++p) {
    const auto z =
        floor_heights(*meshes[p], labels, L.x0, L.y1, L.ppm, L.panel_width, L.panel_height);
    for (int y = 0; y < L.panel_height; ++y)
      for (int x = 0; x < L.panel_width; ++x) {
        const float v = z[static_cast<std::size_t>(y) * static_cast<std::size_t>(L.panel_width) +
                          static_cast<std::size_t>(x)];
        img.set(L.panel_left[p] + x, L.panel_top[p] + y,
                std::isnan(v) ? kMissing : diverging(double(v) / L.range));
      }
    img.outline_rect(L.panel_left[p] - 1, L.panel_top[p] - 1, L.panel_left[p] + L.panel_width + 1,
                     L.panel_top[p] + L.panel_height + 1, kInk);
    char line[96];
    std::snprintf(line, sizeof line, "%s: MEAN |Z| %.1f MM, STD %.1f MM", names[p],
                  1e3 * stats[p]->mean_abs_z, 1e3 * stats[p]->std_z);
    img.text(L.panel_left[p], L.panel_top[p] - label_h + 4, line, kInk, 2);
  }
  if (!options.title.empty()) img.text(margin, margin, options.title, kInk, 2);

  // The windows on the "after" panel: outlines, and centres coloured by how they were fitted.
  if (options.windows) {
    const auto to_px = [&](double x, double y) {
      return std::array<int, 2>{L.panel_left[1] + static_cast<int>(std::floor((x - L.x0) * L.ppm)),
                                L.panel_top[1] + static_cast<int>(std::floor((L.y1 - y) * L.ppm))};
    };
    for (const auto& win : result.windows) {
      const auto a = to_px(win.center.x() - win.half_size, win.center.y() + win.half_size);
      const auto b = to_px(win.center.x() + win.half_size, win.center.y() - win.half_size);
      img.outline_rect(a[0], a[1], b[0] + 1, b[1] + 1, kWindow);
    }
    for (const auto& win : result.windows) {
      const auto c = to_px(win.center.x(), win.center.y());
      img.fill_rect(c[0] - 2, c[1] - 2, c[0] + 3, c[1] + 3,
                    win.interpolated ? kInterpolated : kInk);
    }
  }

  // The colour bar: +range at the top, -range at the bottom, ticks every half range in mm.
  for (int y = 0; y < L.bar_height; ++y) {
    const double t = 1.0 - 2.0 * (y + 0.5) / L.bar_height;
    img.fill_rect(L.bar_left, L.bar_top + y, L.bar_left + L.bar_width, L.bar_top + y + 1,
                  diverging(t));
  }
  img.outline_rect(L.bar_left - 1, L.bar_top - 1, L.bar_left + L.bar_width + 1,
                   L.bar_top + L.bar_height + 1, kInk);
  img.text(L.bar_left - 4, L.bar_top - 30, "Z MM", kInk, 2);
  for (int k = 0; k <= 4; ++k) {
    const int y = L.bar_top + static_cast<int>(std::lround(k * (L.bar_height - 1) / 4.0));
    img.fill_rect(L.bar_left + L.bar_width, y, L.bar_left + L.bar_width + 5, y + 1, kInk);
    img.text(L.bar_left + L.bar_width + 8, y - 7, mm_label(L.range * (1.0 - 0.5 * k), true), kInk,
             2);
  }

  // The scale bar under the "before" panel, and the legend of the windows.
  double bar_m = 0.1;
  for (const double m : {0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0})
    if (m * L.ppm <= 0.4 * L.panel_width) bar_m = m;
  const int sy = L.panel_top[0] + L.panel_height + 16;
  const int sx = L.panel_left[0];
  const int len = static_cast<int>(std::lround(bar_m * L.ppm));
  img.fill_rect(sx, sy, sx + len, sy + 5, kInk);
  img.fill_rect(sx, sy - 4, sx + 2, sy + 9, kInk);
  img.fill_rect(sx + len - 2, sy - 4, sx + len, sy + 9, kInk);
  img.text(sx + len + 10, sy - 4, metres_label(bar_m), kInk, 2);
  if (options.windows && !result.windows.empty()) {
    const int lx = L.panel_left[1], ly = sy - 4;
    img.fill_rect(lx, ly + 4, lx + 6, ly + 10, kInk);
    int x = img.text(lx + 12, ly, "FITTED", kInk, 2) + 16;
    img.fill_rect(x, ly + 4, x + 6, ly + 10, kInterpolated);
    img.text(x + 12, ly, "INTERPOLATED WINDOW", kInk, 2);
  }
  if (layout_out) *layout_out = L;
  return img;
}

}  // namespace mogras::viz
