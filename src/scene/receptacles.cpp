#include "mogras/scene/receptacles.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <string>
#include <tuple>
#include <unordered_map>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"

namespace mogras::scene {

namespace {

std::string scene_name(const Scene& s) {
  if (!s.source.empty()) return s.source;
  return s.id.empty() ? std::string("scene") : s.id;
}

/// The scene-dependent checks (the options are checked by validate(ReceptacleOptions)).
void check_scene(const Scene& s) {
  const std::string name = scene_name(s);
  s.mesh.validate(name);
  const std::size_t nv = s.mesh.num_vertices();
  if (s.labels.size() != nv)
    throw InputError(name, "labels",
                     std::to_string(s.labels.size()) + " labels for " + std::to_string(nv) +
                         " vertices (expected one per vertex)");
  if (!s.instance.empty()) {
    if (s.instance.size() != nv)
      throw InputError(name, "instance",
                       std::to_string(s.instance.size()) + " instance ids for " +
                           std::to_string(nv) + " vertices (expected one per vertex or none)");
    const auto ni = static_cast<std::int64_t>(s.instances.size());
    for (std::size_t v = 0; v < nv; ++v)
      if (s.instance[v] < -1 || s.instance[v] >= ni)
        throw InputError(name, "vertex " + std::to_string(v),
                         "instance index " + std::to_string(s.instance[v]) + " outside [-1, " +
                             std::to_string(ni) + ")");
  }
}

/// Canonical vertex per vertex: the first vertex with bit-identical coordinates.
std::vector<std::uint32_t> weld(const geometry::TriMesh& m) {
  struct Key {
    std::uint32_t x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = k.x;
      h = h * 0x9E3779B97F4A7C15ull ^ k.y;
      h = h * 0x9E3779B97F4A7C15ull ^ k.z;
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };
  std::unordered_map<Key, std::uint32_t, Hash> first;
  first.reserve(m.vertices.size());
  std::vector<std::uint32_t> canon(m.vertices.size());
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    Key k{};
    float c[3] = {m.vertices[v].x() + 0.0f, m.vertices[v].y() + 0.0f,
                  m.vertices[v].z() + 0.0f};  // + 0.0f turns -0 into +0
    std::memcpy(&k.x, &c[0], 4);
    std::memcpy(&k.y, &c[1], 4);
    std::memcpy(&k.z, &c[2], 4);
    canon[v] = first.emplace(k, static_cast<std::uint32_t>(v)).first->second;
  }
  return canon;
}

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // root = lowest index
  }
};

/// Faces incident to each canonical vertex (CSR), restricted to faces with `keep[f]`.
struct VertexFaces {
  std::vector<std::uint32_t> offset, faces;
  VertexFaces(const geometry::TriMesh& m, const std::vector<std::uint32_t>& canon,
              const std::vector<char>& keep) {
    offset.assign(m.vertices.size() + 1, 0);
    for (std::size_t f = 0; f < m.faces.size(); ++f)
      if (keep[f])
        for (auto v : m.faces[f]) ++offset[canon[v] + 1];
    std::partial_sum(offset.begin(), offset.end(), offset.begin());
    faces.resize(offset.back());
    std::vector<std::uint32_t> pos(offset.begin(), offset.end() - 1);
    for (std::size_t f = 0; f < m.faces.size(); ++f)
      if (keep[f])
        for (auto v : m.faces[f]) faces[pos[canon[v]]++] = static_cast<std::uint32_t>(f);
  }
  template <class Fn>
  void for_each(std::uint32_t cv, Fn&& fn) const {
    for (auto i = offset[cv]; i < offset[cv + 1]; ++i) fn(faces[i]);
  }
};

constexpr std::int64_t kNoObject = -1;

}  // namespace

void validate(const ReceptacleOptions& o) {
  const OptionCheck check("receptacles");
  check.require(o.max_tilt >= 0 && o.max_tilt < kPi / 2, "max_tilt", o.max_tilt, "[0, pi/2) rad");
  check.require(o.min_area >= 0, "min_area", o.min_area, ">= 0 m^2");
  check.require(o.height_tolerance >= 0, "height_tolerance", o.height_tolerance, ">= 0 m");
  check.require(o.min_height <= o.max_height, "min_height", o.min_height,
                "<= max_height = " + std::to_string(o.max_height));
}

std::vector<Receptacle> extract_receptacles(const Scene& s, const ReceptacleOptions& o) {
  validate(o);
  check_scene(s);
  const auto& m = s.mesh;
  const std::size_t nf = m.num_faces();
  auto wanted = [&](Label l) {
    return std::find(o.labels.begin(), o.labels.end(), l) != o.labels.end();
  };
  auto top_only = [&](Label l) {
    return std::find(o.top_only_labels.begin(), o.top_only_labels.end(), l) !=
           o.top_only_labels.end();
  };

  // 1. Object membership per face: an instance, a label (for label objects), or nothing.
  std::vector<int> face_instance(nf, -1);
  std::vector<Label> face_label(nf, 0);
  std::vector<char> member(nf, 0), label_member(nf, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& fv = m.faces[f];
    const Label l = s.labels[fv[0]];
    if (s.labels[fv[1]] != l || s.labels[fv[2]] != l || !wanted(l)) continue;
    const int i = s.instance.empty() ? -1 : s.instance[fv[0]];
    if (!s.instance.empty() && (s.instance[fv[1]] != i || s.instance[fv[2]] != i)) continue;
    if (i >= 0 && s.instances[static_cast<std::size_t>(i)].nyu40 != l) continue;
    face_instance[f] = i;
    face_label[f] = l;
    member[f] = 1;
    label_member[f] = i < 0;
  }

  const std::vector<std::uint32_t> canon = weld(m);

  // Label objects: connected components of same-label faces without instance.
  UnionFind uf(nf);
  {
    const VertexFaces vf(m, canon, label_member);
    for (std::uint32_t cv = 0; cv + 1 < vf.offset.size(); ++cv) {
      std::vector<std::pair<Label, std::uint32_t>> first;  // first face per label here
      vf.for_each(cv, [&](std::uint32_t f) {
        auto it = std::find_if(first.begin(), first.end(),
                               [&](const auto& p) { return p.first == face_label[f]; });
        if (it == first.end())
          first.emplace_back(face_label[f], f);
        else
          uf.unite(it->second, f);
      });
    }
  }
  // Object key per member face, unique across both kinds: the instance for instance faces,
  // number of instances + the component root (its lowest face index) for label faces.
  const auto ninst = static_cast<std::int64_t>(s.instances.size());
  std::vector<std::int64_t> object(nf, kNoObject);
  for (std::uint32_t f = 0; f < nf; ++f)
    if (member[f]) object[f] = face_instance[f] >= 0 ? face_instance[f] : ninst + uf.find(f);

  // 2. Upward faces.
  const double cos_tilt = std::cos(o.max_tilt);
  std::vector<char> up(nf, 0);
  std::vector<double> area(nf, 0.0), cz(nf, 0.0);
  for (std::uint32_t f = 0; f < nf; ++f) {
    if (!member[f]) continue;
    const Vec3d n = geometry::face_normal_scaled(m, f);
    const double len = n.norm();
    if (!(len > 0) || n.z() < cos_tilt * len) continue;
    up[f] = 1;
    area[f] = 0.5 * len;
    double z = 0;
    for (auto v : m.faces[f]) z += m.vertices[v].z();
    cz[f] = z / 3.0;
  }

  // 3. Patches: region growing from large seeds through shared vertices, within an object.
  const VertexFaces upf(m, canon, up);
  std::vector<std::uint32_t> seeds;
  for (std::uint32_t f = 0; f < nf; ++f)
    if (up[f]) seeds.push_back(f);
  std::sort(seeds.begin(), seeds.end(), [&](std::uint32_t a, std::uint32_t b) {
    return area[a] != area[b] ? area[a] > area[b] : a < b;
  });
  std::vector<char> assigned(nf, 0);
  struct Candidate {
    Receptacle r;
    std::int64_t object;
  };
  std::vector<Candidate> kept;
  std::vector<std::uint32_t> stack;
  for (const std::uint32_t seed : seeds) {
    if (assigned[seed]) continue;
    Candidate c;
    c.object = object[seed];
    c.r.instance = face_instance[seed];
    c.r.label = face_label[seed];
    const double href = cz[seed];
    assigned[seed] = 1;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      c.r.faces.push_back(f);
      for (auto v : m.faces[f])
        upf.for_each(canon[v], [&](std::uint32_t g) {
          if (assigned[g] || object[g] != c.object) return;
          if (std::abs(cz[g] - href) > o.height_tolerance) return;
          assigned[g] = 1;
          stack.push_back(g);
        });
    }
    std::sort(c.r.faces.begin(), c.r.faces.end());
    Vec3d weighted = Vec3d::Zero();
    for (auto f : c.r.faces) {
      c.r.area += area[f];
      Vec3d centre = Vec3d::Zero();
      for (auto v : m.faces[f]) {
        const Vec3d p = m.vertices[v].cast<double>();
        c.r.bounds.extend(p);
        centre += p / 3.0;
      }
      weighted += area[f] * centre;
    }
    c.r.centroid = weighted / c.r.area;
    c.r.height = c.r.centroid.z();
    // 4. Size and height filters.
    if (c.r.area < o.min_area || c.r.height < o.min_height || c.r.height > o.max_height) continue;
    kept.push_back(std::move(c));
  }

  // 5. Top surface only for some labels: the highest kept patch of the object.
  std::sort(kept.begin(), kept.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.r.instance, a.object, a.r.height, a.r.faces.front()) <
           std::tie(b.r.instance, b.object, b.r.height, b.r.faces.front());
  });
  std::vector<Receptacle> out;
  out.reserve(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const bool last_of_object = i + 1 == kept.size() || kept[i + 1].object != kept[i].object;
    if (top_only(kept[i].r.label) && !last_of_object) continue;
    out.push_back(std::move(kept[i].r));
  }
  return out;  // 6. already in (instance, object, height, first face) order
}

geometry::TriMesh receptacle_mesh(const Scene& s, const Receptacle& r) {
  geometry::TriMesh out;
  std::unordered_map<std::uint32_t, std::uint32_t> remap;
  for (auto f : r.faces) {
    MOGRAS_CHECK(f < s.mesh.num_faces(), "receptacle face " << f << " outside the scene mesh ("
                                                            << s.mesh.num_faces() << " faces)");
    Face nf{};
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = s.mesh.faces[f][k];
      auto [it, inserted] = remap.emplace(v, static_cast<std::uint32_t>(out.vertices.size()));
      if (inserted) {
        out.vertices.push_back(s.mesh.vertices[v]);
        if (!s.mesh.normals.empty()) out.normals.push_back(s.mesh.normals[v]);
        if (!s.mesh.colors.empty()) out.colors.push_back(s.mesh.colors[v]);
      }
      nf[k] = it->second;
    }
    out.faces.push_back(nf);
  }
  return out;
}

}  // namespace mogras::scene
