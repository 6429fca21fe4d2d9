#include "mogras/object/procedural_objects.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_filter.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/geometry/mesh_predicates.hpp"

// The rules in full (moved here from mogras/object/procedural_objects.hpp; docs/ has the
// user-facing description).
//
// Built-in procedural graspable objects in GRAB's size range (5-25 cm).
//
// Every shape is an implicit solid (a signed distance function, or a function with the same
// zero level and sign: negative inside) polygonised by marching tetrahedra on a regular grid
// of spacing `resolution` (each cube split into the 6 Kuhn tetrahedra around its main
// diagonal, so neighbouring cubes share their tetrahedron faces). One vertex per crossed grid
// edge, shared by all the triangles using that edge; crossing parameters are clamped to
// [0.02, 0.98] of the edge and grid values exactly 0 count as outside, so no triangle is
// degenerate. The result is a closed, manifold, consistently oriented surface (each triangle's
// normal points to the positive side) without self-intersections, whatever the shape
// (checked in tests/unit/object/test_procedural_objects.cpp with MeshPredicates).
// The polygonisation is then simplified by edge collapse (ShapeParams::max_edge), which keeps
// those properties (tested).
// Sharp edges (pyramid) are bevelled to about one grid cell; curved shapes are faceted with
// an error well below the grid spacing.
//
// Frame: metres, +Z up, the shape resting on z = 0 (lowest vertex at z = 0), centred in x-y
// on its bounding box (the same frame as object::make_object). Deterministic: a pure function
// of (name, params).
//
// Shapes and their size parameters (0 = the default in brackets; `width` is the diameter of
// round shapes):
//   mug         width = outer diameter (0.08), height (0.095), wall (0.005); a ring handle
//   cup         width = top diameter (0.08), height (0.09), wall (0.004); bottom 0.75 x top
//   bottle      width (0.07), height (0.22), neck diameter 0.37 x width; closed (capped)
//   can         width (0.066), height (0.122); edges rounded by 3 mm
//   apple       width (0.08), height (0.072); a dimple at the top
//   sphere      width (0.07)
//   box         width = x (0.12), depth = y (0.08), height = z (0.05); edges rounded 4 mm
//   torus       width = outer diameter (0.12), height = tube diameter (0.035); lying flat
//   banana      width = chord length (0.18), height = thickness (0.036); curved in x-y,
//               60 degree arc, ends tapered
//   wine_glass  width = bowl diameter (0.08), height (0.18), wall (0.004); foot and stem
//   bowl        width (0.15), height (0.065), wall (0.005)
//   flashlight  width = body diameter (0.03), height = length (0.2); wider head on top
//   pyramid     width = base side (0.1), height (0.09); square base

namespace mogras::object {

namespace {

using Vec2 = Eigen::Vector2d;

// ---------------------------------------------------------------------------------------------
// Implicit primitives (negative inside).

/// Signed distance to a closed polygon (vertices in order), by edge distances and crossing
/// parity.
double sd_polygon(const Vec2& p, const std::vector<Vec2>& v) {
  double d = (p - v[0]).squaredNorm();
  double s = 1.0;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i, ++i) {
    const Vec2 e = v[j] - v[i], w = p - v[i];
    const Vec2 b = w - e * std::clamp(w.dot(e) / e.dot(e), 0.0, 1.0);
    d = std::min(d, b.squaredNorm());
    const bool c0 = p.y() >= v[i].y(), c1 = p.y()<v[j].y(), c2 = e.x() * w.y()> e.y() * w.x();
    if ((c0 && c1 && c2) || (!c0 && !c1 && !c2)) s = -s;
  }
  return s * std::sqrt(d);
}

/// A solid of revolution about +Z from a profile (r, z) running from the axis back to the
/// axis (r >= 0), mirrored to a closed cross-section; grown by `round`.
struct Revolve {
  std::vector<Vec2> poly;
  double round = 0;
  Revolve(const std::vector<Vec2>& half, double rr) : round(rr) {
    poly = half;
    for (std::size_t i = half.size() - 1; i-- > 1;) poly.push_back(Vec2(-half[i].x(), half[i].y()));
  }
  double operator()(const Vec3d& p) const {
    return sd_polygon(Vec2(std::hypot(p.x(), p.y()), p.z()), poly) - round;
  }
};

/// Appends points of an ellipse centred at c with semi-axes (a, b): (c.x + a sin t, c.y - b cos t)
/// for t from t0 to t1 in n steps (both ends included).
void arc(std::vector<Vec2>& out, const Vec2& c, double a, double b, double t0, double t1, int n) {
  for (int i = 0; i <= n; ++i) {
    const double t = t0 + (t1 - t0) * i / n;
    out.push_back(Vec2(c.x() + a * std::sin(t), c.y() - b * std::cos(t)));
  }
}

double sd_round_box(const Vec3d& p, const Vec3d& half, double r) {
  const Vec3d q = p.cwiseAbs() - half + Vec3d::Constant(r);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - r;
}

double sd_round_cylinder(const Vec3d& p, double radius, double z0, double z1, double r) {
  const double dx = std::hypot(p.x(), p.y()) - radius + r;
  const double dz = std::abs(p.z() - 0.5 * (z0 + z1)) - 0.5 * (z1 - z0) + r;
  return std::min(std::max(dx, dz), 0.0) + Vec2(std::max(dx, 0.0), std::max(dz, 0.0)).norm() - r;
}

double smin(double a, double b, double k) {
  const double h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
  return b + (a - b) * h - k * h * (1 - h);
}

// ---------------------------------------------------------------------------------------------

struct Shape {
  std::function<double(const Vec3d&)> f;
  Box3d box;
};

Box3d box_of(const Vec3d& lo, const Vec3d& hi) {
  Box3d b;
  b.lo = lo;
  b.hi = hi;
  return b;
}

double pick(double v, double dflt) {
  return v > 0 ? v : dflt;
}

/// Cup / mug wall profile: outer bottom radius rb, top radius rt, height h, wall t, bottom
/// thickness tb, rounding rr (the profile is inset by rr).
std::vector<Vec2> cup_profile(double rb, double rt, double h, double t, double tb, double rr) {
  const double tin = t - 2 * rr;
  return {Vec2(0, rr),
          Vec2(rb - rr, rr),
          Vec2(rt - rr, h - rr),
          Vec2(rt - rr - tin, h - rr),
          Vec2(rb - rr - tin * (rb / rt), tb + rr),
          Vec2(0, tb + rr)};
}

Shape make_shape(std::string_view name, const ShapeParams& p) {
  const double kInf = 1.0;
  (void)kInf;
  if (name == "mug") {
    const double w = pick(p.width, 0.08), h = pick(p.height, 0.095), t = pick(p.wall, 0.005);
    const double R = 0.5 * w, rr = std::min(0.0015, t / 4);
    Revolve body(cup_profile(R, R, h, t, t, rr), rr);
    // Handle: a torus in the x-z plane (major radius a, tube radius b) centred beside the
    // body at mid height, keeping only the part outside the middle of the wall.
    const double b = std::max(0.0055, 0.07 * h), a = 0.3 * h;
    const double cx = R - t / 2 + 0.35 * a, cz = 0.5 * h;
    const double cut = R - t / 2;
    auto f = [body, a, b, cx, cz, cut](const Vec3d& q) {
      const double db = body(q);
      const double l = std::hypot(q.x() - cx, q.z() - cz) - a;
      const double dh = std::max(std::hypot(l, q.y()) - b, cut - q.x());
      return std::min(db, dh);
    };
    return {f, box_of(Vec3d(-R, -R, 0), Vec3d(cx + a + b, R, h))};
  }
  if (name == "cup") {
    const double w = pick(p.width, 0.08), h = pick(p.height, 0.09), t = pick(p.wall, 0.004);
    const double R = 0.5 * w, rr = std::min(0.001, t / 4);
    Revolve body(cup_profile(0.75 * R, R, h, t, t, rr), rr);
    return {body, box_of(Vec3d(-R, -R, 0), Vec3d(R, R, h))};
  }
  if (name == "bottle") {
    const double w = pick(p.width, 0.07), h = pick(p.height, 0.22);
    const double R = 0.5 * w, rn = 0.37 * R, rr = 0.002;
    std::vector<Vec2> prof = {Vec2(0, rr), Vec2(R - rr, rr), Vec2(R - rr, 0.6 * h)};
    // Shoulder: a quarter ellipse from the body to the neck.
    arc(prof, Vec2(rn - rr, 0.6 * h), R - rn, 0.2 * h, 0.5 * kPi + 0.15, kPi - 0.05, 8);
    prof.push_back(Vec2(rn - rr, h - rr));
    prof.push_back(Vec2(0, h - rr));
    Revolve body(prof, rr);
    return {body, box_of(Vec3d(-R, -R, 0), Vec3d(R, R, h))};
  }
  if (name == "can") {
    const double w = pick(p.width, 0.066), h = pick(p.height, 0.122), R = 0.5 * w;
    return {[R, h](const Vec3d& q) { return sd_round_cylinder(q, R, 0, h, 0.003); },
            box_of(Vec3d(-R, -R, 0), Vec3d(R, R, h))};
  }
  if (name == "apple") {
    const double w = pick(p.width, 0.08), h = pick(p.height, 0.072);
    const Vec3d r(0.5 * w, 0.5 * w, 0.5 * h), c(0, 0, 0.5 * h);
    const double dr = 0.18 * w;
    auto f = [r, c, h, dr](const Vec3d& q) {
      const Vec3d d = q - c;
      const double k0 = d.cwiseQuotient(r).norm(), k1 = d.cwiseQuotient(r.cwiseProduct(r)).norm();
      const double e = k1 > 0 ? k0 * (k0 - 1) / k1 : -r.minCoeff();
      // Dimple: smooth subtraction of a small sphere sitting at the top.
      const double s = (q - Vec3d(0, 0, h + 0.6 * dr)).norm() - dr;
      return -smin(-e, s, 0.008);
    };
    return {f, box_of(Vec3d(-r.x(), -r.y(), 0), Vec3d(r.x(), r.y(), h))};
  }
  if (name == "sphere") {
    const double R = 0.5 * pick(p.width, 0.07);
    return {[R](const Vec3d& q) { return (q - Vec3d(0, 0, R)).norm() - R; },
            box_of(Vec3d(-R, -R, 0), Vec3d(R, R, 2 * R))};
  }
  if (name == "box") {
    const Vec3d half(0.5 * pick(p.width, 0.12), 0.5 * pick(p.depth, 0.08),
                     0.5 * pick(p.height, 0.05));
    const double r = std::min(0.004, 0.3 * half.minCoeff());
    return {[half, r](const Vec3d& q) { return sd_round_box(q - Vec3d(0, 0, half.z()), half, r); },
            box_of(Vec3d(-half.x(), -half.y(), 0), Vec3d(half.x(), half.y(), 2 * half.z()))};
  }
  if (name == "torus") {
    const double w = pick(p.width, 0.12), b = 0.5 * pick(p.height, 0.035);
    const double a = 0.5 * w - b;
    return {
        [a, b](const Vec3d& q) { return std::hypot(std::hypot(q.x(), q.y()) - a, q.z() - b) - b; },
        box_of(Vec3d(-a - b, -a - b, 0), Vec3d(a + b, a + b, 2 * b))};
  }
  if (name == "banana") {
    const double chord = pick(p.width, 0.18), r0 = 0.5 * pick(p.height, 0.036);
    const double half_angle = kPi / 6;  // 60 degree arc
    const double Ra = 0.5 * chord / std::sin(half_angle);
    auto f = [Ra, r0, half_angle](const Vec3d& q) {
      // Arc in the x-y plane through (Ra sin phi, Ra cos phi - Ra, r0), phi in [-a, a].
      const Vec3d c(0, -Ra, r0);
      const Vec3d d = q - c;
      const double phi = std::clamp(std::atan2(d.x(), d.y()), -half_angle, half_angle);
      const Vec3d on = c + Vec3d(Ra * std::sin(phi), Ra * std::cos(phi), 0);
      const double u = phi / half_angle;
      const double rad = r0 * (1.0 - 0.55 * u * u * u * u);
      return (q - on).norm() - rad;
    };
    const double ymin = Ra * std::cos(half_angle) - Ra - r0;
    return {f, box_of(Vec3d(-0.5 * chord - r0, ymin, 0), Vec3d(0.5 * chord + r0, r0, 2 * r0))};
  }
  if (name == "wine_glass") {
    const double w = pick(p.width, 0.08), h = pick(p.height, 0.18), t = pick(p.wall, 0.004);
    const double Rb = 0.5 * w, Rf = 0.44 * w, rs = std::max(0.004, 0.05 * w);
    const double rr = std::min(0.001, t / 4), tf = std::max(t, 0.005);
    const double hs = 0.42 * h;  // top of the stem
    const double hb = 0.35 * h;  // bowl depth (ellipse semi-axis)
    const double rim = h - rr;
    std::vector<Vec2> prof = {Vec2(0, rr), Vec2(Rf - rr, rr), Vec2(Rf - rr, tf - rr),
                              Vec2(rs - rr, tf + 0.01), Vec2(rs - rr, hs)};
    const double ro = Rb - rr;
    arc(prof, Vec2(0, hs + hb), ro, hb, std::asin((rs - rr) / ro) + 0.05, 0.5 * kPi, 12);
    prof.push_back(Vec2(ro, rim));
    const double ri = ro - (t - 2 * rr);
    prof.push_back(Vec2(ri, rim));
    arc(prof, Vec2(0, hs + hb), ri, hb - t, 0.5 * kPi, 0.0, 12);
    prof.back().x() = 0;
    Revolve body(prof, rr);
    return {body, box_of(Vec3d(-Rb, -Rb, 0), Vec3d(Rb, Rb, h))};
  }
  if (name == "bowl") {
    const double w = pick(p.width, 0.15), h = pick(p.height, 0.065), t = pick(p.wall, 0.005);
    const double R = 0.5 * w, rr = std::min(0.001, t / 4), Rf = 0.35 * R, hf = 0.008;
    const double ro = R - rr, zo = h - rr;  // ellipse centre height = rim height
    const double bo = zo - rr;              // outer semi-axis: down to z = rr
    std::vector<Vec2> prof = {Vec2(0, rr), Vec2(Rf, rr)};
    // Foot ring up to zf, a ledge out to the outer surface, the outer surface up to the rim.
    const double zf = rr + hf;
    const double t0 = std::acos(std::clamp((zo - zf) / bo, 0.0, 1.0));
    prof.push_back(Vec2(Rf, zf));
    if (ro * std::sin(t0) < Rf + 0.002) prof.back().x() = ro * std::sin(t0);
    arc(prof, Vec2(0, zo), ro, bo, t0, 0.5 * kPi, 16);
    const double ti = t - 2 * rr;
    arc(prof, Vec2(0, zo), ro - ti, bo - std::max(ti, hf), 0.5 * kPi, 0.0, 16);
    prof.back().x() = 0;
    Revolve body(prof, rr);
    return {body, box_of(Vec3d(-R, -R, 0), Vec3d(R, R, h))};
  }
  if (name == "flashlight") {
    const double w = pick(p.width, 0.03), h = pick(p.height, 0.2);
    const double R = 0.5 * w, Rh = 0.75 * w, rr = 0.0015;
    std::vector<Vec2> prof = {
        Vec2(0, rr),           Vec2(R - rr, rr), Vec2(R - rr, 0.68 * h), Vec2(Rh - rr, 0.8 * h),
        Vec2(Rh - rr, h - rr), Vec2(0, h - rr)};
    Revolve body(prof, rr);
    return {body, box_of(Vec3d(-Rh, -Rh, 0), Vec3d(Rh, Rh, h))};
  }
  if (name == "pyramid") {
    const double a = 0.5 * pick(p.width, 0.1), h = pick(p.height, 0.09);
    const Vec2 n = Vec2(h, a).normalized();  // side plane normal in (horizontal, z)
    auto f = [a, h, n](const Vec3d& q) {
      double d = -q.z();
      d = std::max(d, n.x() * std::abs(q.x()) + n.y() * q.z() - n.x() * a);
      d = std::max(d, n.x() * std::abs(q.y()) + n.y() * q.z() - n.x() * a);
      (void)h;
      return d;
    };
    return {f, box_of(Vec3d(-a, -a, 0), Vec3d(a, a, h))};
  }
  std::string known;
  for (const auto& s : builtin_object_names()) known += (known.empty() ? "" : ", ") + s;
  throw ConfigError(std::string("unknown built-in object '") + std::string(name) +
                    "'; known: " + known);
}

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SMesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace SMS = CGAL::Surface_mesh_simplification;

/// Edge collapse (shortest edges first, Lindstrom-Turk placement, no face normal flips) until
/// every edge is at least `max_edge` long or no collapse is allowed.
geometry::TriMesh simplify(const geometry::TriMesh& in, double max_edge) {
  SMesh m;
  std::vector<SMesh::Vertex_index> vid;
  vid.reserve(in.vertices.size());
  for (const auto& p : in.vertices)
    vid.push_back(m.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z())));
  for (const auto& f : in.faces) {
    const auto fi = m.add_face(vid[f[0]], vid[f[1]], vid[f[2]]);
    MOGRAS_CHECK(fi != SMesh::null_face(),
                 "built-in object: polygonisation gave a non-manifold face");
  }
  SMS::Edge_length_stop_predicate<double> stop(max_edge);
  SMS::edge_collapse(m, stop,
                     CGAL::parameters::get_cost(SMS::Edge_length_cost<SMesh>())
                         .get_placement(SMS::LindstromTurk_placement<SMesh>())
                         .filter(SMS::Bounded_normal_change_filter<>()));
  m.collect_garbage();
  geometry::TriMesh out;
  for (const auto v : m.vertices()) {
    const auto& p = m.point(v);
    out.vertices.emplace_back(float(p.x()), float(p.y()), float(p.z()));
  }
  for (const auto f : m.faces()) {
    Face face{};
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(m.halfedge(f), m))
      face[std::size_t(k++)] = std::uint32_t(v.idx());
    out.faces.push_back(face);
  }
  return out;
}

}  // namespace

const std::vector<std::string>& builtin_object_names() {
  static const std::vector<std::string> names = {
      "mug",   "cup",    "bottle",     "can",  "apple",      "sphere", "box",
      "torus", "banana", "wine_glass", "bowl", "flashlight", "pyramid"};
  return names;
}

geometry::TriMesh polygonize(const std::function<double(const Vec3d&)>& f, const Box3d& box,
                             double h) {
  MOGRAS_CHECK(h > 0 && !box.empty(), "polygonize needs h > 0 and a non-empty box");
  const Vec3d lo = box.lo - Vec3d::Constant(2 * h);
  std::array<int, 3> n;  // grid points per axis
  for (int a = 0; a < 3; ++a) n[a] = int(std::ceil((box.hi[a] - box.lo[a]) / h)) + 5;
  const std::size_t nxy = std::size_t(n[0]) * n[1];
  std::vector<double> val(nxy * n[2]);
#pragma omp parallel for schedule(static)
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        double v = f(lo + h * Vec3d(i, j, k));
        if (v == 0 || std::isnan(v)) v = 1e-300;  // exactly 0 (or NaN): outside
        val[i + n[0] * (j + std::size_t(n[1]) * k)] = v;
      }
  auto point = [&](std::size_t id) {
    const int i = int(id % n[0]), j = int((id / n[0]) % n[1]), k = int(id / nxy);
    return Vec3d(lo + h * Vec3d(i, j, k));
  };
  const std::size_t off[8] = {0,   1,       std::size_t(n[0]), std::size_t(n[0]) + 1,
                              nxy, nxy + 1, nxy + n[0],        nxy + n[0] + 1};
  // The 6 Kuhn tetrahedra: 0 -> 1<<a -> 1<<a | 1<<b -> 7 for each axis order (a, b, c).
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  geometry::TriMesh mesh;
  std::unordered_map<std::uint64_t, std::uint32_t> edge_vertex;
  // Vertex on the grid edge between corner ids a < b (b - a is one of the off[] steps).
  auto vertex_on = [&](std::size_t a, std::size_t b) {
    if (a > b) std::swap(a, b);
    const std::uint64_t key =
        std::uint64_t(a) * 8 + std::uint64_t(std::find(off, off + 8, b - a) - off);
    auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const double va = val[a], vb = val[b];
    const double t = std::clamp(va / (va - vb), 0.02, 0.98);
    const Vec3d p = point(a) + t * (point(b) - point(a));
    const auto idx = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.push_back(p.cast<float>());
    edge_vertex.emplace(key, idx);
    return idx;
  };
  auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, const Vec3d& out_dir) {
    const Vec3d pa = mesh.vertices[a].cast<double>(), pb = mesh.vertices[b].cast<double>(),
                pc = mesh.vertices[c].cast<double>();
    if ((pb - pa).cross(pc - pa).dot(out_dir) >= 0)
      mesh.faces.push_back({a, b, c});
    else
      mesh.faces.push_back({a, c, b});
  };
  for (int k = 0; k + 1 < n[2]; ++k)
    for (int j = 0; j + 1 < n[1]; ++j)
      for (int i = 0; i + 1 < n[0]; ++i) {
        const std::size_t base = i + n[0] * (j + std::size_t(n[1]) * k);
        bool any_neg = false, any_pos = false;
        for (int c = 0; c < 8; ++c) (val[base + off[c]] < 0 ? any_neg : any_pos) = true;
        if (!any_neg || !any_pos) continue;
        for (const auto& pm : perms) {
          const int c1 = 1 << pm[0], c2 = c1 | (1 << pm[1]);
          const std::size_t t[4] = {base, base + off[c1], base + off[c2], base + off[7]};
          std::size_t neg[4], pos[4];
          int nn = 0, np = 0;
          for (auto v : t) (val[v] < 0 ? neg[nn++] : pos[np++]) = v;
          if (nn == 0 || np == 0) continue;
          Vec3d cn = Vec3d::Zero(), cp = Vec3d::Zero();
          for (int q = 0; q < nn; ++q) cn += point(neg[q]);
          for (int q = 0; q < np; ++q) cp += point(pos[q]);
          const Vec3d dir = cp / np - cn / nn;
          if (nn == 1 || np == 1) {
            const std::size_t lone = nn == 1 ? neg[0] : pos[0];
            const std::size_t* others = nn == 1 ? pos : neg;
            emit(vertex_on(lone, others[0]), vertex_on(lone, others[1]), vertex_on(lone, others[2]),
                 dir);
          } else {
            const std::uint32_t q0 = vertex_on(neg[0], pos[0]), q1 = vertex_on(neg[0], pos[1]),
                                q2 = vertex_on(neg[1], pos[1]), q3 = vertex_on(neg[1], pos[0]);
            emit(q0, q1, q2, dir);
            emit(q0, q2, q3, dir);
          }
        }
      }
  return mesh;
}

geometry::TriMesh make_builtin_mesh(std::string_view name, const ShapeParams& p) {
  for (const double v : {p.width, p.depth, p.height, p.wall, p.resolution, p.max_edge})
    if (!(v >= 0 && v <= 0.5))
      throw ConfigError(std::string("built-in object '") + std::string(name) +
                        "': sizes must lie in [0, 0.5] m (0 = default), got " + std::to_string(v));
  if (p.wall > 0 && p.width > 0 && p.wall * 3 >= p.width)
    throw ConfigError(std::string("built-in object '") + std::string(name) +
                      "': wall must be thinner than a third of the width");
  const Shape s = make_shape(name, p);
  const bool hollow = name == "mug" || name == "cup" || name == "wine_glass" || name == "bowl";
  double wall = p.wall;
  if (wall <= 0) wall = name == "cup" || name == "wine_glass" ? 0.004 : 0.005;
  const double h = p.resolution > 0 ? p.resolution : (hollow ? std::min(0.0025, wall / 2) : 0.003);
  geometry::TriMesh m = polygonize(s.f, s.box, h);
  // Simplify; should a collapse sequence make the surface touch itself (thin walls), retry with
  // shorter edges, down to the unsimplified polygonisation.
  for (double max_edge = p.max_edge > 0 ? p.max_edge : 2 * h; max_edge > h; max_edge *= 0.75) {
    geometry::TriMesh s2 = simplify(m, max_edge);
    geometry::MeshPredicates pred(s2, "built-in object");
    if (pred.is_manifold() && !pred.has_self_intersections()) {
      m = std::move(s2);
      break;
    }
  }
  // Object frame: lowest vertex at z = 0, bounding box centred in x-y.
  const Box3d b = m.bounds();
  const Vec3f shift(float(-0.5 * (b.lo.x() + b.hi.x())), float(-0.5 * (b.lo.y() + b.hi.y())),
                    float(-b.lo.z()));
  for (auto& v : m.vertices) v += shift;
  return m;
}

Object make_builtin_object(std::string_view name, const ShapeParams& params,
                           const ObjectOptions& options) {
  return make_object(make_builtin_mesh(name, params), std::string(name), "builtin",
                     std::string(name), options);
}

}  // namespace mogras::object
