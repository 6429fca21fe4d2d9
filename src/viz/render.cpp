#include "mogras/viz/render.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "mogras/core/error.hpp"
#include "mogras/geometry/ray_caster.hpp"

namespace mogras::viz {

Image render(const std::vector<RenderMesh>& meshes, const Camera& camera,
             const RenderOptions& options) {
  // One Embree scene of every mesh; per face its colour and flags.
  geometry::TriMesh all, casters;
  std::vector<Rgb> colour;
  std::vector<std::uint8_t> cut;
  bool every_face_casts = true;
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const RenderMesh& rm = meshes[m];
    if (rm.mesh == nullptr) continue;
    const geometry::TriMesh& t = *rm.mesh;
    if (!rm.face_colours.empty() && rm.face_colours.size() != t.faces.size())
      throw Error("render: mesh " + std::to_string(m) + " has " + std::to_string(t.faces.size()) +
                  " faces but " + std::to_string(rm.face_colours.size()) + " face colours");
    for (geometry::TriMesh* out : {&all, &casters}) {
      if (out == &casters && !rm.casts_shadow) continue;
      const auto base = static_cast<std::uint32_t>(out->vertices.size());
      out->vertices.insert(out->vertices.end(), t.vertices.begin(), t.vertices.end());
      for (const Face& f : t.faces)
        out->faces.push_back(Face{base + f[0], base + f[1], base + f[2]});
    }
    every_face_casts = every_face_casts && rm.casts_shadow;
    for (std::size_t f = 0; f < t.faces.size(); ++f) {
      colour.push_back(rm.face_colours.empty() ? rm.colour : rm.face_colours[f]);
      cut.push_back(rm.cut ? 1 : 0);
    }
  }
  if (all.faces.empty()) throw Error("render: nothing to render (no faces)");
  const geometry::RayCaster primary(all, "render");
  std::unique_ptr<geometry::RayCaster> shadow_owner;
  const geometry::RayCaster* shadow = &primary;
  if (!every_face_casts) {
    shadow_owner = std::make_unique<geometry::RayCaster>(casters, "render shadows");
    shadow = shadow_owner.get();
  }
  const Vec3d light = options.light.normalized();
  const double ambient = std::clamp(options.ambient, 0.0, 1.0);
  const double headlight = std::clamp(options.headlight, 0.0, 1.0);
  const int n = std::clamp(options.samples, 1, 8);
  const double t_cut = options.focus_radius > 0
                           ? (options.focus_centre - camera.eye).norm() - options.focus_radius
                           : -std::numeric_limits<double>::infinity();
  const Rgb bg = options.background;
  Image img(camera.width, camera.height, bg);
#pragma omp parallel for schedule(dynamic, 4)
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      double acc[3] = {0, 0, 0};
      for (int sy = 0; sy < n; ++sy)
        for (int sx = 0; sx < n; ++sx) {
          geometry::Ray r = camera.ray(x + (sx + 0.5) / n, y + (sy + 0.5) / n);
          geometry::RayHit hit = primary.intersect(r);
          // The cutaway: look past faces of cut meshes in front of the focus.
          for (int k = 0; k < 256 && hit.hit && cut[hit.face] && hit.t < t_cut; ++k) {
            r.tnear = hit.t + 1e-5;
            hit = primary.intersect(r);
          }
          Rgb c = bg;
          if (hit.hit) {
            Vec3d nrm = hit.normal;
            if (nrm.dot(r.direction) > 0) nrm = -nrm;  // the side facing the eye
            double diffuse = std::max(0.0, nrm.dot(light));
            if (options.shadows && diffuse > 0) {
              geometry::Ray s;
              s.origin = r.origin + hit.t * r.direction + 1e-4 * nrm;
              s.direction = light;
              s.tnear = 0.0;
              if (shadow->occluded(s)) diffuse = 0.0;
            }
            const double head = std::max(0.0, -nrm.dot(r.direction));
            const double k =
                ambient + (1.0 - ambient) * ((1.0 - headlight) * diffuse + headlight * head);
            const Rgb base = colour[hit.face];
            c = {static_cast<std::uint8_t>(std::lround(base.r * k)),
                 static_cast<std::uint8_t>(std::lround(base.g * k)),
                 static_cast<std::uint8_t>(std::lround(base.b * k))};
          }
          acc[0] += c.r;
          acc[1] += c.g;
          acc[2] += c.b;
        }
      const double inv = 1.0 / (n * n);
      img.set(x, y,
              {static_cast<std::uint8_t>(std::lround(acc[0] * inv)),
               static_cast<std::uint8_t>(std::lround(acc[1] * inv)),
               static_cast<std::uint8_t>(std::lround(acc[2] * inv))});
    }
  return img;
}

}  // namespace mogras::viz
