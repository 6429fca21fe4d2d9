#include "mogras/viz/scene_render.hpp"

#include "mogras/core/error.hpp"

namespace mogras::viz {

Rgb semantic_colour(scene::Label l) {
  namespace n = scene::nyu40;
  switch (l) {
    case n::wall:
      return {174, 199, 232};
    case n::floor:
      return {152, 223, 138};
    case n::cabinet:
      return {31, 119, 180};
    case n::bed:
      return {255, 187, 120};
    case n::chair:
      return {188, 189, 34};
    case n::sofa:
      return {140, 86, 75};
    case n::table:
      return {255, 152, 150};
    case n::door:
      return {214, 39, 40};
    case n::window:
      return {197, 176, 213};
    case n::bookshelf:
      return {148, 103, 189};
    case n::picture:
      return {196, 156, 148};
    case n::counter:
      return {23, 190, 207};
    case n::desk:
      return {247, 182, 210};
    case n::curtain:
      return {219, 219, 141};
    case n::refrigerator:
      return {255, 127, 14};
    case n::shower_curtain:
      return {158, 218, 229};
    case n::toilet:
      return {44, 160, 44};
    case n::sink:
      return {112, 128, 144};
    case n::bathtub:
      return {227, 119, 194};
    case n::otherfurniture:
      return {82, 84, 163};
    case n::unlabeled:
      return {190, 190, 190};
    default:
      break;
  }
  // Other classes: a fixed pastel from the id (golden-ratio hues).
  const double h = std::fmod(0.618033988749895 * l, 1.0) * 6.0;
  const int i = static_cast<int>(h);
  const double f = h - i;
  const double v = 225, s = 0.45;
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (i % 6) {
    case 0:
      r = v, g = t, b = p;
      break;
    case 1:
      r = q, g = v, b = p;
      break;
    case 2:
      r = p, g = v, b = t;
      break;
    case 3:
      r = p, g = q, b = v;
      break;
    case 4:
      r = t, g = p, b = v;
      break;
    default:
      r = v, g = p, b = q;
      break;
  }
  return {static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(b)};
}

SceneMeshes scene_meshes(const scene::Scene& s, const std::vector<Rgb>& vertex_colours) {
  const std::size_t nv = s.mesh.num_vertices();
  if (s.labels.size() != nv)
    throw Error("scene " + s.id + ": " + std::to_string(s.labels.size()) + " labels for " +
                std::to_string(nv) + " vertices");
  if (!vertex_colours.empty() && vertex_colours.size() != nv)
    throw Error("scene " + s.id + ": " + std::to_string(vertex_colours.size()) +
                " vertex colours for " + std::to_string(nv) + " vertices");
  enum Part { kStructure = 0, kFloor = 1, kRest = 2, kParts = 3 };
  SceneMeshes out;
  out.storage.resize(kParts);
  std::vector<std::vector<Rgb>> colours(kParts);
  for (auto& m : out.storage) m.vertices = s.mesh.vertices;  // faces index the full list
  for (const Face& f : s.mesh.faces) {
    const scene::Label a = s.labels[f[0]], b = s.labels[f[1]], c = s.labels[f[2]];
    const scene::Label l = (b == c && a != b) ? b : a;  // the majority, else the first
    if (l == scene::nyu40::ceiling) continue;
    const bool structure =
        scene::is_wall(l) || l == scene::nyu40::door || l == scene::nyu40::otherstructure;
    const int part = structure ? kStructure : scene::is_floor(l) ? kFloor : kRest;
    out.storage[static_cast<std::size_t>(part)].faces.push_back(f);
    Rgb col = semantic_colour(l);
    if (!vertex_colours.empty()) {
      const Rgb &x = vertex_colours[f[0]], &y = vertex_colours[f[1]], &z = vertex_colours[f[2]];
      col = {static_cast<std::uint8_t>((x.r + y.r + z.r) / 3),
             static_cast<std::uint8_t>((x.g + y.g + z.g) / 3),
             static_cast<std::uint8_t>((x.b + y.b + z.b) / 3)};
    }
    colours[static_cast<std::size_t>(part)].push_back(col);
  }
  for (int p = 0; p < kParts; ++p) {
    if (out.storage[static_cast<std::size_t>(p)].faces.empty()) continue;
    RenderMesh rm;
    rm.mesh = &out.storage[static_cast<std::size_t>(p)];
    rm.face_colours = std::move(colours[static_cast<std::size_t>(p)]);
    rm.casts_shadow = p == kRest;
    rm.cut = p == kStructure;
    out.meshes.push_back(std::move(rm));
  }
  return out;
}

}  // namespace mogras::viz
