#include "mogras/eval/object_distances.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mogras/core/error.hpp"

namespace mogras::eval {

ObjectDistances::ObjectDistances(const geometry::DistanceField& sdf, const geometry::TriMesh& mesh,
                                 const std::string& context, bool bounds)
    : sdf_(&sdf), mesh_(std::make_unique<const geometry::RayCaster>(mesh, context)) {
  MOGRAS_CHECK(!sdf.empty(), context << ": object distances need a distance grid");
  // Outward normals: the faces' own, turned over if the mesh encloses a negative volume.
  double volume6 = 0.0;
  normals_.resize(mesh.num_faces());
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
    const auto& t = mesh.faces[f];
    const Vec3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                c = mesh.vertices[t[2]].cast<double>();
    volume6 += a.dot(b.cross(c));
    const Vec3d n = geometry::face_normal_scaled(mesh, f);
    const double len = n.norm();
    normals_[f] = len > 0 ? Vec3d(n / len) : Vec3d::Zero();
  }
  if (volume6 < 0)
    for (Vec3d& n : normals_) n = -n;
  if (!bounds || mesh.vertices.empty()) return;
  const Box3d box = mesh.bounds();
  centre_ = 0.5 * (box.lo + box.hi);
  // The support function at the centre of every cube-map cell (the same rounding at build and
  // query: h is the largest of the very dot products a query's bound is set against).
  planes_.resize(std::size_t(6) * kCells * kCells);
  for (int face = 0; face < 6; ++face)
    for (int j = 0; j < kCells; ++j)
      for (int i = 0; i < kCells; ++i) {
        const int a = face / 2;
        Vec3d u;
        u[a] = face % 2 ? -1.0 : 1.0;
        u[(a + 1) % 3] = -1.0 + (i + 0.5) * 2.0 / kCells;
        u[(a + 2) % 3] = -1.0 + (j + 0.5) * 2.0 / kCells;
        Plane& p = planes_[(std::size_t(face) * kCells + std::size_t(j)) * kCells + std::size_t(i)];
        p.n = u.normalized();
        p.h = -std::numeric_limits<double>::infinity();
        for (const Vec3f& v : mesh.vertices) p.h = std::max(p.h, p.n.dot(v.cast<double>()));
      }
}

std::size_t ObjectDistances::cell(const Vec3d& u) const {
  const Vec3d m = u.cwiseAbs();
  const int a = m.x() >= m.y() ? (m.x() >= m.z() ? 0 : 2) : (m.y() >= m.z() ? 1 : 2);
  if (!(m[a] > 0.0) || !std::isfinite(m[a])) return 0;  // any cell gives a valid bound
  const int face = 2 * a + (u[a] < 0 ? 1 : 0);
  const auto index = [&](double s) {
    const double x = (s / m[a] + 1.0) * (0.5 * kCells);  // in [0, kCells]
    return std::clamp(static_cast<int>(x), 0, kCells - 1);
  };
  return (std::size_t(face) * kCells + std::size_t(index(u[(a + 2) % 3]))) * kCells +
         std::size_t(index(u[(a + 1) % 3]));
}

double ObjectDistances::lower_bound(const Vec3d& p, const Vec3d& hint) const {
  if (planes_.empty()) return -std::numeric_limits<double>::infinity();
  const Plane& a = planes_[cell(hint)];
  const Plane& b = planes_[cell(p - centre_)];
  return std::max(a.n.dot(p) - a.h, b.n.dot(p) - b.h) - 1e-9;
}

int ObjectDistances::side(const Vec3d& p, const geometry::ClosestPoint& c) const {
  if (c.face >= normals_.size() || !(c.barycentric.minCoeff() > 0.0)) return 0;
  const double s = normals_[c.face].dot(p - c.point);
  return s > 1e-9 ? 1 : s < -1e-9 ? -1 : 0;
}

}  // namespace mogras::eval
