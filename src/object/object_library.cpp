#include "mogras/object/object_library.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hull2d.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/log.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/io/mesh_io.hpp"
#include "mogras/object/procedural_objects.hpp"

// The rules in full (moved here from mogras/object/object_library.hpp; docs/ has the
// user-facing description).
//
// Loading objects: any PLY / OBJ mesh (io/mesh_io.hpp) or a built-in shape
// (procedural_objects.hpp), checked for size and units, turned into an Object (object.hpp).
//
// Rules (load_object):
// 1. The mesh is read in its own units times `unit_scale` (1: metres expected).
// 2. Rest orientation: `up_axis` ("+z", "-z", "+y", "-y", "+x", "-x"; "z", "y", "x" for the +
//    axes) names the mesh axis that becomes +Z (a proper rotation; "+y" maps the mesh's +Y to
//    +Z and its +Z to -Y). "auto" (the default) detects it (detect_up_axis): for each of the six
//    axis-aligned rests, the support polygon is the 2-D convex hull of the mesh's convex-hull
//    vertices within max(0.5 mm, 2 % of the height) of the bottom, and its margin the signed
//    distance of the projected centre of mass to the polygon's nearest edge (positive inside);
//    the axis with the largest margin wins, but +z is kept unless another beats it by 25 % and
//    1 mm (meshes are usually Z-up; a cube stays as it is), and a detected axis other than +z
//    is logged as a warning naming the file. With `stable_rest`, the mesh then rests instead on the
//    face of its convex hull on which it is most stable: the hull plane whose support polygon (the
//    hull vertices within 0.5 mm of the plane, their 2-D convex hull) contains the projection of
//    the centre of mass (uniform density; the bounds centre for meshes that are not watertight)
//    farthest from its edges; ties go to the plane closest to the up_axis orientation.
// 3. Size: `size_measure` of the oriented mesh (the bounding-box diagonal or its largest
//    extent). Above `max_size`: policy reject -> InputError naming the file, the size and the
//    limit, with a unit guess when size / 100 or size / 1000 fits (the mesh is likely in
//    centimetres / millimetres: set unit_scale); policy rescale -> uniform scale to max_size,
//    logged as a warning and recorded in Object::source_to_object. Below `min_size`: always an
//    InputError (with the guess that the mesh is in a larger unit).
// 4. Object frame, hole filling and the SDF: make_object (object.hpp). A mesh that is not
//    watertight after hole filling is accepted (SDF sign by ray parity) and logged.
// Built-ins: entries "builtin:<name>" (e.g. "builtin:mug") in load_objects; they are never
// rescaled.

namespace mogras::object {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using HullMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Vec2 = Eigen::Vector2d;

using detail::cross2;
using detail::hull2d;

/// Centre of mass at uniform density (divergence theorem) for closed meshes, else the bounds
/// centre.
Vec3d centre_of_mass(const geometry::TriMesh& m) {
  const auto st = geometry::edge_stats(m);
  const Box3d b = m.bounds();
  if (st.border_edges == 0 && st.nonmanifold_edges == 0 && st.misoriented_edges == 0) {
    double vol = 0;
    Vec3d c = Vec3d::Zero();
    for (const auto& f : m.faces) {
      const Vec3d a = m.vertices[f[0]].cast<double>(), bb = m.vertices[f[1]].cast<double>(),
                  cc = m.vertices[f[2]].cast<double>();
      const double v = a.dot(bb.cross(cc)) / 6.0;
      vol += v;
      c += v * (a + bb + cc) / 4.0;
    }
    if (std::abs(vol) > 0) return c / vol;
  }
  return 0.5 * (b.lo + b.hi);
}

/// The mesh's convex hull and its vertices.
struct Hull {
  HullMesh mesh;
  std::vector<Vec3d> vertices;
};
Hull convex_hull(const geometry::TriMesh& mesh) {
  std::vector<Kernel::Point_3> pts;
  pts.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) pts.emplace_back(v.x(), v.y(), v.z());
  Hull h;
  CGAL::convex_hull_3(pts.begin(), pts.end(), h.mesh);
  for (const auto v : h.mesh.vertices()) {
    const auto& p = h.mesh.point(v);
    h.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  return h;
}

/// Signed distance from c to the nearest edge of a counter-clockwise convex polygon (> 0
/// inside).
double support_margin(const std::vector<Vec2>& poly, const Vec2& c) {
  double s = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 e = poly[(i + 1) % poly.size()] - poly[i];
    s = std::min(s, cross2(e, c - poly[i]) / e.norm());
  }
  return s;
}

/// The axis-aligned rests detect_up_axis compares, in the order of its margins.
constexpr std::array<const char*, 6> kUpAxes = {"+z", "+y", "-z", "-y", "+x", "-x"};

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

}  // namespace

namespace {
std::string canonical_up(const std::string& up) {
  if (up == "z" || up == "y" || up == "x") return "+" + up;
  return up;
}
}  // namespace

std::string detect_up_axis(const geometry::TriMesh& mesh, std::array<double, 6>* margins) {
  MOGRAS_CHECK(mesh.vertices.size() >= 4, "detect_up_axis needs at least 4 vertices");
  const std::vector<Vec3d> hv = convex_hull(mesh).vertices;
  const Vec3d com = centre_of_mass(mesh);
  std::array<double, 6> m{};
  for (int k = 0; k < 6; ++k) {
    const Mat3d R = up_axis_rotation(kUpAxes[static_cast<std::size_t>(k)]);
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& p : hv) {
      const double z = (R * p).z();
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
    const double tol = std::max(5e-4, 0.02 * (hi - lo));
    std::vector<Vec2> sp;
    for (const auto& p : hv) {
      const Vec3d q = R * p;
      if (q.z() <= lo + tol) sp.emplace_back(q.x(), q.y());
    }
    const auto poly = hull2d(sp);
    const Vec3d c3 = R * com;
    m[static_cast<std::size_t>(k)] =
        poly.size() >= 3 ? support_margin(poly, Vec2(c3.x(), c3.y())) : -INFINITY;
  }
  if (margins) *margins = m;
  int best = 0;
  for (int k = 1; k < 6; ++k)
    if (m[static_cast<std::size_t>(k)] > m[static_cast<std::size_t>(best)]) best = k;
  const double mz = m[0];
  if (best != 0 && !(m[static_cast<std::size_t>(best)] > 1.25 * std::max(mz, 0.0) + 1e-3)) best = 0;
  return kUpAxes[static_cast<std::size_t>(best)];
}

Mat3d up_axis_rotation(const std::string& up_in) {
  const std::string up = canonical_up(up_in);
  const double c = kPi / 2;
  if (up == "+z") return Mat3d::Identity();
  if (up == "-z") return Eigen::AngleAxisd(kPi, Vec3d::UnitX()).toRotationMatrix();
  if (up == "+y") return Eigen::AngleAxisd(c, Vec3d::UnitX()).toRotationMatrix();
  if (up == "-y") return Eigen::AngleAxisd(-c, Vec3d::UnitX()).toRotationMatrix();
  if (up == "+x") return Eigen::AngleAxisd(-c, Vec3d::UnitY()).toRotationMatrix();
  if (up == "-x") return Eigen::AngleAxisd(c, Vec3d::UnitY()).toRotationMatrix();
  throw ConfigError(std::string("objects.up_axis must be one of +z, -z, +y, -y, +x, -x; got '") +
                    up + "'");
}

Mat3d stable_rest_rotation(const geometry::TriMesh& mesh, double* stability) {
  MOGRAS_CHECK(mesh.vertices.size() >= 4, "stable_rest_rotation needs at least 4 vertices");
  const Hull h = convex_hull(mesh);
  const HullMesh& hull = h.mesh;
  const std::vector<Vec3d>& hv = h.vertices;
  const Vec3d com = centre_of_mass(mesh);
  constexpr double kPlaneTol = 5e-4;
  double best = -std::numeric_limits<double>::infinity(), best_down = -2;
  Vec3d best_n = -Vec3d::UnitZ();
  std::vector<std::pair<Vec3d, double>> seen;  // planes already evaluated
  for (const auto f : hull.faces()) {
    std::vector<Vec3d> fv;
    for (const auto v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      const auto& p = hull.point(v);
      fv.emplace_back(p.x(), p.y(), p.z());
    }
    Vec3d n = (fv[1] - fv[0]).cross(fv[2] - fv[0]);
    if (!(n.norm() > 0)) continue;
    n.normalize();
    const double off = n.dot(fv[0]);
    bool dup = false;
    for (const auto& [sn, so] : seen)
      if (sn.dot(n) > 1 - 1e-9 && std::abs(so - off) < kPlaneTol) dup = true;
    if (dup) continue;
    seen.emplace_back(n, off);
    // Support polygon in plane coordinates.
    const Vec3d u = n.unitOrthogonal(), w = n.cross(u);
    std::vector<Vec2> sp;
    for (const auto& p : hv)
      if (std::abs(n.dot(p) - off) < kPlaneTol) sp.emplace_back(u.dot(p), w.dot(p));
    const auto poly = hull2d(sp);
    if (poly.size() < 3) continue;
    const double s = support_margin(poly, Vec2(u.dot(com), w.dot(com)));
    const double down = -n.z();
    if (s > best + 1e-9 || (std::abs(s - best) <= 1e-9 && down > best_down)) {
      best = s;
      best_down = down;
      best_n = n;
    }
  }
  if (stability) *stability = best;
  return Eigen::Quaterniond::FromTwoVectors(best_n, -Vec3d::UnitZ()).toRotationMatrix();
}

void validate(const LibraryOptions& o) {
  const OptionCheck check("objects");
  check.positive("max_size", o.max_size, "m");
  check.non_negative("min_size", o.min_size, "m");
  check.require(o.min_size <= o.max_size, "max_size", o.max_size,
                ">= min_size = " + fmt(o.min_size) + " m");
  check.positive("unit_scale", o.unit_scale);
  const std::string up = canonical_up(o.up_axis);
  check.require(up == "auto" || up == "+z" || up == "-z" || up == "+y" || up == "-y" ||
                    up == "+x" || up == "-x",
                "up_axis", o.up_axis, "one of auto, +z, -z, +y, -y, +x, -x (z, y, x)");
  validate(o.object);
}

Object load_object(const std::filesystem::path& path, const LibraryOptions& opt) {
  validate(opt);
  geometry::TriMesh mesh = io::read_mesh(path);
  if (mesh.faces.empty()) throw InputError(path.string(), "faces", "an object mesh needs faces");
  if (mesh.vertices.size() < 4)
    throw InputError(path.string(), "vertices",
                     std::to_string(mesh.vertices.size()) +
                         " vertices; an object is a closed solid (at least 4 vertices)");
  const std::string file = path.string();
  std::string up = opt.up_axis;
  if (up == "auto") {
    std::array<double, 6> margins{};
    up = detect_up_axis(mesh, &margins);
    if (up != "+z") {
      const auto k =
          static_cast<std::size_t>(std::find(kUpAxes.begin(), kUpAxes.end(), up) - kUpAxes.begin());
      log::warn("object ", file, ": up axis detected as ", up,
                " (its rest is the most stable of the six axis-aligned ones: the centre of mass ",
                fmt(1000 * margins[k]), " mm inside the support, against ", fmt(1000 * margins[0]),
                " mm for +z); set objects.up_axis to override");
    }
  }
  Mat3d R = opt.unit_scale * up_axis_rotation(up);
  if (opt.stable_rest) {
    geometry::TriMesh tmp = mesh;
    for (auto& v : tmp.vertices) v = (R * v.cast<double>()).cast<float>();
    R = stable_rest_rotation(tmp) * R;
  }
  Box3d b;
  for (const auto& v : mesh.vertices) b.extend(R * v.cast<double>());
  const double size =
      opt.size_measure == SizeMeasure::diagonal ? b.size().norm() : b.size().maxCoeff();
  const char* measure =
      opt.size_measure == SizeMeasure::diagonal ? "bounding-box diagonal" : "largest extent";
  auto fits = [&](double factor) {
    const double s = size * factor;
    return s >= opt.min_size && s <= opt.max_size;
  };
  if (size < opt.min_size)
    throw InputError(file, "mesh size",
                     std::string("the object's ") + measure + " is " + fmt(size) +
                         " m, below objects.min_size = " + fmt(opt.min_size) +
                         " m; if the mesh is not in metres, set objects.unit_scale");
  double scale = 1.0;
  if (size > opt.max_size) {
    std::string hint;
    if (fits(0.01))
      hint = "; it is likely in centimetres (x 0.01 = " + fmt(size * 0.01) +
             " m): set objects.unit_scale = 0.01";
    else if (fits(0.001))
      hint = "; it is likely in millimetres (x 0.001 = " + fmt(size * 0.001) +
             " m): set objects.unit_scale = 0.001";
    if (opt.size_policy == SizePolicy::reject)
      throw InputError(file, "mesh size",
                       std::string("the object's ") + measure + " is " + fmt(size) +
                           " m, above objects.max_size = " + fmt(opt.max_size) +
                           " m (size_policy = reject)" + hint);
    scale = opt.max_size / size;
    log::warn("object ", file, ": ", measure, " ", fmt(size),
              " m above objects.max_size = ", fmt(opt.max_size), " m; rescaled by ", fmt(scale),
              hint);
  }
  Mat4d T = Mat4d::Identity();
  T.topLeftCorner<3, 3>() = scale * R;
  const std::string stem = path.stem().string();
  Object o = make_object(std::move(mesh), stem, file, stem, opt.object, T);
  if (!o.check.watertight)
    log::warn("object ", file, ": not watertight after hole filling (", o.check.border_edges,
              " border, ", o.check.nonmanifold_edges,
              " non-manifold edges); SDF sign by ray parity");
  return o;
}

std::vector<Object> load_objects(const std::vector<std::string>& entries,
                                 const LibraryOptions& opt) {
  std::vector<Object> out;
  for (const auto& e : entries) {
    Object o;
    if (e.rfind("builtin:", 0) == 0)
      o = make_builtin_object(e.substr(8), {}, opt.object);
    else
      o = load_object(e, opt);
    o.id = unique_object_id(out, o.id);
    out.push_back(std::move(o));
  }
  return out;
}

std::string unique_object_id(const std::vector<Object>& taken, const std::string& id) {
  const auto used = [&](const std::string& s) {
    for (const auto& o : taken)
      if (o.id == s) return true;
    return false;
  };
  if (!used(id)) return id;
  for (int k = 2;; ++k) {
    std::string s = id + "_" + std::to_string(k);
    if (!used(s)) return s;
  }
}

}  // namespace mogras::object
