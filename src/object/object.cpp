#include "mogras/object/object.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/core/timer.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/geometry/ray_caster.hpp"

// The rules in full (moved here from mogras/object/object.hpp; docs/ has the
// user-facing description).
//
// A graspable object: a closed triangle mesh in its own frame, with a precomputed signed
// distance field (SDF) for hand-object contact and penetration.
//
// Object frame (make_object): metres, +Z up; the base (lowest vertex) at z = 0; the bounding
// box centred on x = y = 0. `source_to_object` maps the input mesh's coordinates (after any
// rotation to the rest orientation and any rescale) to this frame.
//
// Mesh repair (ObjectOptions::fill_holes, default on): the boundary loops of an open mesh (a
// scanned bunny's holes at the bottom) are closed by fans from each loop's centroid, so the
// object is a closed surface and "inside" is meaningful. The repaired mesh is the object's
// mesh. A mesh that is still not closed, manifold and consistently oriented after that (or
// with fill_holes off) keeps its faces as they are and gets its SDF sign by ray parity.
//
// SDF (signed_distance_field): values at voxel centres (geometry::DistanceField convention:
// trilinear, gradient of the interpolant, negative inside), grid = the mesh bounds grown by
// `sdf_padding` on every side (centred), voxel size `sdf_voxel_size`.
// - Watertight meshes (closed, manifold, oriented): every face is scattered over the voxel
//   centres within `exact_band` (at least 2 voxels) of its bounding box, each centre keeping
//   its exact closest face (point-triangle distance in double; ties to the lower face index),
//   so every centre within the band of the surface holds its exact distance. Centres beyond
//   the band take the closest of their axis neighbours' faces and the exact distance to it
//   (forward and backward passes along x, y, z, twice): distances to real faces, never below
//   the true distance, measured within 2.5 % of it. Sign: the angle-weighted pseudonormal of
//   the closest feature (face, edge or vertex) in the band (Baerentzen & Aanaes 2005; exact for
//   closed manifold meshes), flood fill from the band beyond it (neighbouring centres both
//   farther than h / 2 from the surface lie on the same side). OpenMP; the result does not
//   depend on the thread count.
// - Other meshes: exact unsigned distance at every centre (CGAL AABB tree), sign by ray parity
//   through Embree, majority over `sign_rays` fixed spread directions (odd; robust to small
//   holes: most rays leave through closed parts). Much slower.
// Error of the interpolated field against the exact signed distance: a 1-Lipschitz function
// interpolated trilinearly from exact centre values errs by at most h * sqrt(3) / 2 (tested);
// near smooth surfaces it is the curvature term, about h^2 / (8 R) per axis; it is largest on
// the medial axis (inside thin walls, at concave creases). Measured at h = 2 mm
// (tests/unit/object/test_object.cpp, docs/objects.md): 0.15 mm within 5 mm of a 3.5 cm
// sphere; for a mug with a 5 mm wall 0.5 mm outside and 1 mm inside the wall.

namespace mogras::object {

namespace {

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
}

/// Angle-weighted pseudonormals of every face, edge and vertex.
struct PseudoNormals {
  std::vector<Vec3d> face, vertex;
  std::unordered_map<std::uint64_t, Vec3d> edge;

  explicit PseudoNormals(const geometry::TriMesh& m) {
    face.assign(m.faces.size(), Vec3d::Zero());
    vertex.assign(m.vertices.size(), Vec3d::Zero());
    edge.reserve(m.faces.size() * 2);
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
      const auto& F = m.faces[f];
      const Vec3d p[3] = {m.vertices[F[0]].cast<double>(), m.vertices[F[1]].cast<double>(),
                          m.vertices[F[2]].cast<double>()};
      const Vec3d n = (p[1] - p[0]).cross(p[2] - p[0]);
      const double len = n.norm();
      if (!(len > 0)) continue;
      const Vec3d u = n / len;
      face[f] = u;
      for (int k = 0; k < 3; ++k) {
        const Vec3d e1 = (p[(k + 1) % 3] - p[k]).normalized();
        const Vec3d e2 = (p[(k + 2) % 3] - p[k]).normalized();
        const double angle = std::acos(std::clamp(e1.dot(e2), -1.0, 1.0));
        vertex[F[k]] += angle * u;
        // try_emplace with an explicit zero: operator[] would value-initialise the Eigen
        // vector, which leaves it uninitialised (heap garbage in the edge normals).
        edge.try_emplace(edge_key(F[k], F[(k + 1) % 3]), Vec3d::Zero()).first->second += u;
      }
    }
  }

  /// The pseudonormal of the feature of face f where the barycentrics w lie.
  Vec3d at(const geometry::TriMesh& m, std::uint32_t f, const Vec3d& w) const {
    const auto& F = m.faces[f];
    int zeros = 0, nz[3], z[3], nn = 0, zn = 0;
    for (int k = 0; k < 3; ++k) {
      if (w[k] <= 1e-12) {
        ++zeros;
        z[zn++] = k;
      } else {
        nz[nn++] = k;
      }
    }
    (void)z;
    if (zeros >= 2) return vertex[F[nz[0]]];
    if (zeros == 1) {
      const auto it = edge.find(edge_key(F[nz[0]], F[nz[1]]));
      if (it != edge.end()) return it->second;
    }
    return face[f];
  }
};

/// Fixed, spread directions (golden-angle spiral on the sphere, slightly rotated so none is
/// axis-aligned).
std::vector<Vec3d> spread_directions(int n) {
  std::vector<Vec3d> d;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double a = golden * i + 0.1234;
    d.push_back(Vec3d(r * std::cos(a), r * std::sin(a), z).normalized());
  }
  return d;
}

/// Closed manifold meshes: exact distances within `band` of the surface by scattering every
/// face over the voxels of its bounding box grown by `band`; farther voxels take the closest of
/// their axis neighbours' faces (forward and backward passes along x, y, z, twice) and the
/// exact distance to it; signs from the pseudonormal of the closest feature within the band,
/// and by flood fill from the band beyond it.
void narrow_band_field(const geometry::TriMesh& mesh, const Vec3d& origin, double h,
                       const std::array<int, 3>& dims, double band,
                       geometry::LargeVector<float>& values) {
  const std::size_t n = values.size();
  const int nx = dims[0], ny = dims[1], nz = dims[2];
  std::vector<Vec3d> V(mesh.vertices.size());
  for (std::size_t i = 0; i < V.size(); ++i) V[i] = mesh.vertices[i].cast<double>();
  const auto& F = mesh.faces;
  auto idx = [&](int i, int j, int k) {
    return std::size_t(i) + std::size_t(nx) * (std::size_t(j) + std::size_t(ny) * k);
  };
  auto centre = [&](int i, int j, int k) {
    return Vec3d(origin + h * Vec3d(i + 0.5, j + 0.5, k + 0.5));
  };
  auto tri_dist = [&](const Vec3d& p, std::uint32_t f) {
    return geometry::closest_point_on_triangle(p, V[F[f][0]], V[F[f][1]], V[F[f][2]]).distance;
  };
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<std::uint32_t> tri(n, kNone);
  // Ties between faces go to the lower face index, so the result is independent of the order.
  auto better = [](double d, std::uint32_t f, double d0, std::uint32_t f0) {
    return d < d0 || (d == d0 && f < f0);
  };
  // 1. Scatter, in z slabs owned by threads.
#pragma omp parallel
  {
    int nt = 1, t = 0;
#ifdef _OPENMP
    nt = omp_get_num_threads();
    t = omp_get_thread_num();
#endif
    const int k0 = int(std::int64_t(nz) * t / nt), k1 = int(std::int64_t(nz) * (t + 1) / nt);
    for (std::uint32_t f = 0; f < F.size(); ++f) {
      Vec3d lo = V[F[f][0]], hi = lo;
      for (int c = 1; c < 3; ++c) {
        lo = lo.cwiseMin(V[F[f][c]]);
        hi = hi.cwiseMax(V[F[f][c]]);
      }
      const Vec3d a = (lo - origin - Vec3d::Constant(band)) / h - Vec3d::Constant(0.5);
      const Vec3d b = (hi - origin + Vec3d::Constant(band)) / h - Vec3d::Constant(0.5);
      const int i0 = std::max(0, int(std::ceil(a.x()))),
                i1 = std::min(nx - 1, int(std::floor(b.x())));
      const int j0 = std::max(0, int(std::ceil(a.y()))),
                j1 = std::min(ny - 1, int(std::floor(b.y())));
      const int kk0 = std::max(k0, int(std::ceil(a.z()))),
                kk1 = std::min(k1 - 1, int(std::floor(b.z())));
      for (int k = kk0; k <= kk1; ++k)
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i) {
            const std::size_t v = idx(i, j, k);
            const double d = tri_dist(centre(i, j, k), f);
            if (better(d, f, dist[v], tri[v])) {
              dist[v] = d;
              tri[v] = f;
            }
          }
    }
  }
  std::vector<std::uint8_t> exact(n);
  for (std::size_t v = 0; v < n; ++v) exact[v] = dist[v] <= band;
  // 2. Propagation beyond the band along axis lines.
  const int len[3] = {nx, ny, nz};
  for (int round = 0; round < 2; ++round)
    for (int axis = 0; axis < 3; ++axis) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      const int lines = len[a1] * len[a2];
#pragma omp parallel for schedule(static)
      for (int line = 0; line < lines; ++line) {
        int c[3];
        c[a1] = line % len[a1];
        c[a2] = line / len[a1];
        for (int dir = 0; dir < 2; ++dir) {
          std::uint32_t prev = kNone;
          for (int s = 0; s < len[axis]; ++s) {
            c[axis] = dir == 0 ? s : len[axis] - 1 - s;
            const std::size_t v = idx(c[0], c[1], c[2]);
            if (!exact[v] && prev != kNone && prev != tri[v]) {
              const double d = tri_dist(centre(c[0], c[1], c[2]), prev);
              if (better(d, prev, dist[v], tri[v])) {
                dist[v] = d;
                tri[v] = prev;
              }
            }
            prev = tri[v];
          }
        }
      }
    }
  // 3. Signs: pseudonormals in the band.
  const PseudoNormals pn(mesh);
  std::vector<std::int8_t> sign(n, 0);
#pragma omp parallel for schedule(static)
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t v = idx(i, j, k);
        if (!exact[v]) continue;
        const Vec3d p = centre(i, j, k);
        const std::uint32_t f = tri[v];
        const auto c = geometry::closest_point_on_triangle(p, V[F[f][0]], V[F[f][1]], V[F[f][2]]);
        sign[v] = (p - c.point).dot(pn.at(mesh, f, c.barycentric)) < 0 ? -1 : 1;
      }
  // Flood fill beyond it (6-neighbours; two neighbouring centres farther than h / 2 from the
  // surface lie on the same side). Seeds in index order: deterministic.
  std::vector<std::size_t> queue;
  for (std::size_t v = 0; v < n; ++v)
    if (exact[v] && dist[v] > 0.5 * h) queue.push_back(v);
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::size_t v = queue[q];
    const int i = int(v % nx), j = int((v / nx) % ny), k = int(v / (std::size_t(nx) * ny));
    const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k},
                          {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
    for (const auto& c : nb) {
      if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= nx || c[1] >= ny || c[2] >= nz) continue;
      const std::size_t w = idx(c[0], c[1], c[2]);
      if (sign[w] != 0 || exact[w]) continue;
      sign[w] = sign[v];
      queue.push_back(w);
    }
  }
  for (std::size_t v = 0; v < n; ++v) {
    const double s = sign[v] < 0 ? -1.0 : 1.0;  // unreached (no surface nearby at all): outside
    values[v] = float(s * dist[v]);
  }
}

}  // namespace

int fill_holes(geometry::TriMesh& mesh) {
  // Directed edge uses; a border edge is an undirected edge used once.
  std::unordered_map<std::uint64_t, int> uses;
  uses.reserve(mesh.faces.size() * 2);
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) ++uses[edge_key(f[k], f[(k + 1) % 3])];
  // For each border edge a->b of a face, the hole boundary runs b->a; next[b] = a.
  std::map<std::uint32_t, std::uint32_t> next;  // ordered: deterministic loop order
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = f[k], b = f[(k + 1) % 3];
      if (uses[edge_key(a, b)] != 1) continue;
      if (next.count(b)) return -1;  // two border edges leave b: ambiguous
      next[b] = a;
    }
  if (next.empty()) return 0;
  std::vector<std::vector<std::uint32_t>> loops;
  std::map<std::uint32_t, bool> done;
  for (const auto& [start, unused] : next) {
    if (done[start]) continue;
    std::vector<std::uint32_t> loop;
    std::uint32_t v = start;
    while (!done[v]) {
      done[v] = true;
      loop.push_back(v);
      const auto it = next.find(v);
      if (it == next.end()) return -1;  // open chain
      v = it->second;
    }
    if (v != start) return -1;  // ran into another loop
    loops.push_back(std::move(loop));
  }
  for (const auto& loop : loops) {
    Vec3d c = Vec3d::Zero();
    for (auto v : loop) c += mesh.vertices[v].cast<double>();
    c /= double(loop.size());
    const auto ci = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.push_back(c.cast<float>());
    if (!mesh.colors.empty()) mesh.colors.push_back(mesh.colors[loop.front()]);
    if (!mesh.normals.empty()) mesh.normals.push_back(Vec3f::Zero());
    for (std::size_t i = 0; i < loop.size(); ++i)
      mesh.faces.push_back({loop[i], loop[(i + 1) % loop.size()], ci});
  }
  return static_cast<int>(loops.size());
}

void validate(const ObjectOptions& o) {
  const OptionCheck check("objects");
  check.positive("sdf_voxel_size", o.sdf_voxel_size, "m");
  check.non_negative("sdf_padding", o.sdf_padding, "m");
  check.require(o.sign_rays >= 1 && o.sign_rays % 2 == 1, "sign_rays", o.sign_rays,
                "an odd number >= 1");
}

geometry::DistanceField signed_distance_field(const geometry::TriMesh& mesh,
                                              const ObjectOptions& opt, SdfStats* stats) {
  validate(opt);
  if (mesh.faces.empty()) throw Error("signed_distance_field: mesh without faces");
  Stopwatch timer;
  const double h = opt.sdf_voxel_size;
  const Box3d b = mesh.bounds();
  const Vec3d lo = b.lo - Vec3d::Constant(opt.sdf_padding);
  const Vec3d ext = b.size() + Vec3d::Constant(2 * opt.sdf_padding);
  std::array<int, 3> dims;
  for (int a = 0; a < 3; ++a) dims[a] = std::max(1, int(std::ceil(ext[a] / h - 1e-9)));
  const std::size_t n = std::size_t(dims[0]) * dims[1] * dims[2];
  if (n > opt.max_sdf_voxels)
    throw ConfigError(std::string("objects: the SDF grid would have ") + std::to_string(n) +
                      " voxels, above objects.max_sdf_voxels = " +
                      std::to_string(opt.max_sdf_voxels) + "; use a larger sdf_voxel_size");
  // Centre the grid on the mesh bounds.
  const Vec3d origin = lo - 0.5 * (Vec3d(dims[0], dims[1], dims[2]) * h - ext);

  geometry::MeshPredicates pred(mesh, "object mesh");
  const bool watertight = pred.is_manifold();
  geometry::LargeVector<float> values(n);
  auto at = [&](int i, int j, int k) {
    return std::size_t(i) + std::size_t(dims[0]) * (std::size_t(j) + std::size_t(dims[1]) * k);
  };
  auto centre = [&](int i, int j, int k) {
    return Vec3d(origin + h * Vec3d(i + 0.5, j + 0.5, k + 0.5));
  };
  if (watertight) {
    narrow_band_field(mesh, origin, h, dims, std::max(opt.exact_band, 2 * h), values);
  } else {
    // Open mesh: exact unsigned distance everywhere, sign by ray-parity majority.
    geometry::RayCaster rays(mesh, "object mesh");
    const std::vector<Vec3d> dirs = spread_directions(opt.sign_rays);
#pragma omp parallel for schedule(dynamic, 1) collapse(2)
    for (int k = 0; k < dims[2]; ++k)
      for (int j = 0; j < dims[1]; ++j)
        for (int i = 0; i < dims[0]; ++i) {
          const Vec3d p = centre(i, j, k);
          const double d = std::sqrt(pred.squared_distance(p));
          int votes = 0;
          for (const auto& dir : dirs) {
            geometry::Ray r;
            r.origin = p;
            r.direction = dir;
            votes += rays.count_crossings(r) % 2;
          }
          values[at(i, j, k)] = float(2 * votes > int(dirs.size()) ? -d : d);
        }
  }
  if (stats) {
    stats->sign = watertight ? SignMethod::pseudonormal : SignMethod::ray_parity;
    stats->voxels = n;
    stats->seconds = timer.seconds();
  }
  return geometry::DistanceField(origin, h, dims, std::move(values));
}

Object make_object(geometry::TriMesh mesh, std::string id, std::string source, std::string category,
                   const ObjectOptions& opt, const Mat4d& pre_transform) {
  if (mesh.faces.empty()) throw InputError(source, "mesh", "an object mesh needs faces, got none");
  try {
    mesh.validate(source);
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw InputError(source, "mesh", e.what());
  }
  Object o;
  o.id = std::move(id);
  o.source = std::move(source);
  o.category = std::move(category);
  if (!pre_transform.isIdentity()) {
    const Mat3d R = pre_transform.topLeftCorner<3, 3>();
    const Vec3d t = pre_transform.topRightCorner<3, 1>();
    for (auto& v : mesh.vertices) v = (R * v.cast<double>() + t).cast<float>();
    for (auto& nv : mesh.normals) nv = (R * nv.cast<double>()).normalized().cast<float>();
  }
  {
    const auto st = geometry::edge_stats(mesh);
    o.check.input_border_edges = st.border_edges;
    if (st.border_edges > 0 && opt.fill_holes) {
      const int filled = fill_holes(mesh);
      if (filled < 0)
        log::warn("object ", o.id, " (", o.source, "): ", st.border_edges,
                  " border edges do not form simple loops; holes left open, the SDF sign "
                  "comes from ray parity");
      else
        o.check.holes_filled = std::size_t(filled);
    }
  }
  // Object frame: base at z = 0, bounding box centred in x-y.
  const Box3d b0 = mesh.bounds();
  const Vec3d shift(-0.5 * (b0.lo.x() + b0.hi.x()), -0.5 * (b0.lo.y() + b0.hi.y()), -b0.lo.z());
  for (auto& v : mesh.vertices) v = (v.cast<double>() + shift).cast<float>();
  Mat4d T = Mat4d::Identity();
  T.topRightCorner<3, 1>() = shift;
  o.source_to_object = T * pre_transform;
  o.bounds = mesh.bounds();
  o.surface_area = geometry::surface_area(mesh);
  {
    // A flat mesh (a sheet, one polygon) is no solid: refused before the mesh checks.
    const Vec3d ext = o.bounds.size();
    if (!(ext.minCoeff() > 1e-4 * ext.norm())) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "the mesh is flat (bounding box %.4g x %.4g x %.4g m); expected a closed "
                    "solid object",
                    ext.x(), ext.y(), ext.z());
      throw InputError(o.source, "mesh", buf);
    }
  }

  const auto st = geometry::edge_stats(mesh);
  o.check.border_edges = st.border_edges;
  o.check.nonmanifold_edges = st.nonmanifold_edges;
  o.check.misoriented_edges = st.misoriented_edges;
  o.check.degenerate_faces = st.degenerate_faces;
  {
    geometry::MeshPredicates pred(mesh, o.source);
    o.check.watertight = pred.is_manifold();
  }
  o.centroid = 0.5 * (o.bounds.lo + o.bounds.hi);
  if (o.check.watertight) {
    // Divergence theorem over tetrahedra (origin, face).
    double vol = 0;
    Vec3d m = Vec3d::Zero();
    for (const auto& f : mesh.faces) {
      const Vec3d a = mesh.vertices[f[0]].cast<double>(), bb = mesh.vertices[f[1]].cast<double>(),
                  c = mesh.vertices[f[2]].cast<double>();
      const double v = a.dot(bb.cross(c)) / 6.0;
      vol += v;
      m += v * (a + bb + c) / 4.0;
    }
    if (vol < 0) {
      // Consistently oriented but inwards: flip every face.
      log::warn("object ", o.id, " (", o.source, "): faces were oriented inwards (enclosed volume ",
                vol, " m^3); flipped");
      for (auto& f : mesh.faces) std::swap(f[1], f[2]);
      vol = -vol;
      m = -m;
    }
    o.volume = vol;
    o.check.outward = vol > 0;
    if (vol > 0) o.centroid = m / vol;
  }
  // An object is a solid: a flat sheet or a single polygon (closed by hole filling into two
  // coincident sides, so "watertight") encloses no volume and cannot be grasped or placed.
  {
    const Vec3d ext = o.bounds.size();
    const double diag = ext.norm();
    char buf[256];
    if (o.check.watertight && !(o.volume > 1e-6 * diag * diag * diag)) {
      std::snprintf(buf, sizeof buf,
                    "the closed mesh encloses a volume of %.3g m^3 in a bounding box of "
                    "diagonal %.4g m (two coincident sides?); expected a solid object",
                    o.volume, diag);
      throw InputError(o.source, "mesh", buf);
    }
  }
  o.mesh = std::move(mesh);
  o.sdf = signed_distance_field(o.mesh, opt, &o.sdf_stats);
  return o;
}

}  // namespace mogras::object
