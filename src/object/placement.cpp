#include "mogras/object/placement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <optional>

#include "hull2d.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/geometry/ray_caster.hpp"
#include "mogras/geometry/rotation.hpp"

// The rules in full (moved here from mogras/object/placement.hpp; docs/ has the
// user-facing description).
//
// Placing an object on a receptacle, within reach of the walk's end.
//
// Rules (place_object):
// 1. Candidate points: `samples` = clamp(area / sample_spacing^2, 1, max_samples) points on
//    the receptacle's faces, area-weighted (face by the cumulative area, uniform barycentrics),
//    drawn from the Rng passed in (so deterministic for a seed).
// 2. Reach: a 2-D KD-tree (nanoflann) over their x-y finds those within `reach_radius` of the
//    reach centre (the pelvis x-y at the end of the aligned walk). They are tried in a random
//    order (Fisher-Yates with the Rng), at most `max_candidates`, each with a yaw drawn
//    uniformly in [0, 2 pi) (or 0 with random_yaw off).
// 3. Footprint: the object's base = its vertices within `base_height` of z = 0 (object frame);
//    the footprint = their 2-D convex hull, sampled at its vertices, on a grid of spacing
//    `footprint_spacing` inside it, and at the hull vertices pushed `edge_margin` outwards
//    (from the hull centroid), and at every base vertex. Each sample inside the hull carries
//    the object's bottom height there (an upward ray against the object mesh; a base vertex:
//    its own z).
// 4. Support: a ray straight down from `ray_start_above` above the object's top when resting
//    on the receptacle's highest vertex (Embree, against the whole scene mesh) at every
//    footprint sample, so anything in the footprint's columns up to the object's height is hit
//    first. Every ray must first
//    hit a support face: a face of this receptacle, or a face of the same object (its three
//    vertices carry the receptacle's label, and its instance when it has one) whose hit lies
//    within `support_band` of the receptacle's height range (noisy scans leave tilted faces
//    out of the patch). Else the candidate is rejected: "off_surface" when the hit is missing
//    or lower than the receptacle's lowest vertex minus `support_tolerance`, "on_clutter" when
//    it is another face. The object's base is set at the highest support:
//    z = max over samples of (hit z - the object's bottom height there), so no sample sinks and
//    the highest one touches. Enclosure: from each support point a ray goes up for
//    `enclosure_check`; if the first other surface it meets faces up (outward normal z > 0: a
//    clutter top seen from inside a closed object taller than this one) the candidate is
//    rejected ("inside_clutter"). Single-surface scanned boards facing up within that range
//    above the footprint are rejected too (conservative).
// 5. Clutter (avoid_clutter): rejected ("collision") if any sample of the scene's other faces
//    near the object (vertices and a barycentric grid of spacing `clutter_sample_spacing`)
//    lies inside the object grown by `clutter_clearance` (object SDF < clearance), ignoring
//    samples within `support_tolerance` above the base plane (the supporting surface), or, with
//    use_occupancy, if an interior sample of the object (the SDF grid's inside centres, every
//    4th per axis, and its vertices) more than `occupancy_ignore` above the base plane falls in
//    an occupied voxel of the collision occupancy. (Off by default: the collision fields'
//    column fill marks everything under a shelf board or table top as occupied, so objects on
//    lower shelves would always collide; the surface samples alone find every overlap with a
//    surface sampled finely enough.)
// 6. The first candidate passing 3-5 is the placement. Its gap and penetration are measured at
//    the object's base vertices by downward rays: gap = the smallest vertical clearance between
//    a base vertex and the surface below it (>= 0), penetration = the largest depth of a base
//    vertex below the surface (>= 0).

namespace mogras::object {

struct PlacementScene::Impl {
  const scene::Scene* scene = nullptr;
  const scene::CollisionFields* fields = nullptr;
  geometry::RayCaster rays;
  // x-y bucket grid of faces (by their x-y bounding boxes).
  Vec2d lo = Vec2d::Zero();
  double cell = 0.1;
  int nx = 1, ny = 1;
  std::vector<std::vector<std::uint32_t>> buckets;

  Impl(const scene::Scene& s, const scene::CollisionFields* f)
      : scene(&s), fields(f), rays(s.mesh, s.id) {
    const Box3d b = s.mesh.bounds();
    lo = b.lo.head<2>();
    nx = std::max(1, int(std::ceil((b.hi.x() - b.lo.x()) / cell)) + 1);
    ny = std::max(1, int(std::ceil((b.hi.y() - b.lo.y()) / cell)) + 1);
    buckets.resize(std::size_t(nx) * ny);
    const auto& V = s.mesh.vertices;
    for (std::uint32_t fi = 0; fi < s.mesh.faces.size(); ++fi) {
      const auto& F = s.mesh.faces[fi];
      Vec2d a = V[F[0]].head<2>().cast<double>(), c = a;
      for (int k = 1; k < 3; ++k) {
        a = a.cwiseMin(V[F[k]].head<2>().cast<double>());
        c = c.cwiseMax(V[F[k]].head<2>().cast<double>());
      }
      const int i0 = cell_x(a.x()), i1 = cell_x(c.x()), j0 = cell_y(a.y()), j1 = cell_y(c.y());
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) buckets[std::size_t(i) + std::size_t(nx) * j].push_back(fi);
    }
  }
  int cell_x(double x) const { return std::clamp(int(std::floor((x - lo.x()) / cell)), 0, nx - 1); }
  int cell_y(double y) const { return std::clamp(int(std::floor((y - lo.y()) / cell)), 0, ny - 1); }
};

PlacementScene::PlacementScene(const scene::Scene& scene, const scene::CollisionFields* fields)
    : impl_(std::make_unique<Impl>(scene, fields)) {}
PlacementScene::~PlacementScene() = default;
PlacementScene::PlacementScene(PlacementScene&&) noexcept = default;
PlacementScene& PlacementScene::operator=(PlacementScene&&) noexcept = default;

namespace {

/// x-y points for nanoflann.
struct Cloud {
  std::vector<Vec2d> pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][int(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>,
                                                   Cloud, 2, std::uint32_t>;

struct FootSample {
  Vec2d xy;           ///< object frame
  double bottom = 0;  ///< object's bottom height there; NaN: not a support sample
};

/// Footprint samples (rule 3) and the base vertices, object frame.
struct Footprint {
  std::vector<FootSample> samples;
  std::vector<Vec3d> base_vertices;
};

Footprint make_footprint(const Object& o, const PlacementOptions& opt) {
  Footprint fp;
  std::vector<Vec2d> base;
  for (const auto& v : o.mesh.vertices)
    if (v.z() <= opt.base_height) {
      base.emplace_back(v.x(), v.y());
      fp.base_vertices.push_back(v.cast<double>());
    }
  MOGRAS_CHECK(!base.empty(), "object " << o.id << " has no vertex near z = 0");
  std::vector<Vec2d> hull = detail::hull2d(base);
  Vec2d c = Vec2d::Zero();
  for (const auto& p : hull) c += p;
  c /= double(hull.size());
  geometry::RayCaster rc(o.mesh, o.id);
  auto bottom_at = [&](const Vec2d& p) {
    geometry::Ray r;
    r.origin = Vec3d(p.x(), p.y(), -1.0);
    r.direction = Vec3d::UnitZ();
    const auto h = rc.intersect(r);
    return h.hit ? h.t - 1.0 : std::numeric_limits<double>::quiet_NaN();
  };
  for (const auto& p : hull) {
    const Vec2d d = p - c;
    const double len = d.norm();
    const Vec2d in = len > 1e-4 ? Vec2d(p - 5e-4 * d / len) : p;
    fp.samples.push_back({p, bottom_at(in)});
    if (len > 0 && opt.edge_margin > 0)
      fp.samples.push_back(
          {p + opt.edge_margin * d / len, std::numeric_limits<double>::quiet_NaN()});
  }
  // The base vertices themselves, with their own heights: none of them can sink.
  for (const auto& v : fp.base_vertices) fp.samples.push_back({v.head<2>(), v.z()});
  if (hull.size() >= 3) {
    Box3d b;
    for (const auto& p : hull) b.extend(Vec3d(p.x(), p.y(), 0));
    const double s = opt.footprint_spacing;
    for (double y = b.lo.y() + 0.5 * s; y < b.hi.y(); y += s)
      for (double x = b.lo.x() + 0.5 * s; x < b.hi.x(); x += s) {
        const Vec2d p(x, y);
        bool inside = true;
        for (std::size_t i = 0; i < hull.size() && inside; ++i)
          inside = detail::cross2(hull[(i + 1) % hull.size()] - hull[i], p - hull[i]) >= 0;
        if (inside) fp.samples.push_back({p, bottom_at(p)});
      }
  }
  return fp;
}

using geometry::rot_z;

/// Candidate points on the receptacle (rule 1): x-y for the k-d tree, their heights, and the
/// ones within reach in the order they are tried (rule 2).
struct SurfacePoints {
  Cloud cloud;
  std::vector<double> z;
  std::vector<std::size_t> order;
};

/// What the candidate tests (rules 4 to 6) read: the scene, the receptacle, the object with its
/// footprint and occupancy samples, and the ray heights.
struct Site {
  const PlacementScene::Impl& S;
  const scene::Receptacle& rec;
  const Object& obj;
  const PlacementOptions& opt;
  Footprint fp;
  std::vector<Vec3d> interior;  ///< object samples for the occupancy test (empty: no test)
  double r_obj = 0;             ///< largest x-y distance of an object vertex from its axis
  double height = 0;            ///< object top
  double z_start = 0, z_floor = 0;

  bool is_rec(std::uint32_t f) const {
    return std::binary_search(rec.faces.begin(), rec.faces.end(), f);
  }
  // Support faces: the receptacle's, or faces of the same object (all three vertices with its
  // label, and its instance when it has one) within support_band of its height range (noisy
  // scans leave tilted faces out of the receptacle patch).
  bool same_object(std::uint32_t f, double z) const {
    if (z < rec.bounds.lo.z() - opt.support_band || z > rec.bounds.hi.z() + opt.support_band)
      return false;
    const auto& labels = S.scene->labels;
    const auto& inst = S.scene->instance;
    for (const auto v : S.scene->mesh.faces[f]) {
      if (v >= labels.size() || labels[v] != rec.label) return false;
      if (rec.instance >= 0 && (v >= inst.size() || inst[v] != rec.instance)) return false;
    }
    return true;
  }
  bool is_support(std::uint32_t f, double z) const { return is_rec(f) || same_object(f, z); }
};

/// Faces already tested for the current candidate (clutter test).
struct FaceStamps {
  std::vector<std::uint32_t> stamp;
  std::uint32_t cur = 0;
};

// 2. Within reach: the indices of the k-d tree's hits, ascending, then shuffled.
std::vector<std::size_t> shuffled(const std::vector<std::pair<std::uint32_t, double>>& hits,
                                  Rng& rng) {
  std::vector<std::size_t> order;
  order.reserve(hits.size());
  for (const auto& h : hits) order.push_back(h.first);
  std::sort(order.begin(), order.end());
  for (std::size_t i = order.size(); i > 1; --i)
    std::swap(order[i - 1], order[std::size_t(rng.uniform_int(0, std::int64_t(i) - 1))]);
  return order;
}

// 1. Candidate points, area-weighted; 2. within reach, shuffled.
// (GCC 12 warns of a null dereference in nanoflann's index vector, inlined here: a false
// positive, the tree is built over at least one point.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
SurfacePoints sample_receptacle(const geometry::TriMesh& mesh, const scene::Receptacle& rec,
                                const Vec2d& reach_centre, Rng& rng, const PlacementOptions& opt) {
  std::vector<double> cdf;
  cdf.reserve(rec.faces.size());
  double area = 0;
  for (const auto f : rec.faces) {
    area += 0.5 * geometry::face_normal_scaled(mesh, f).norm();
    cdf.push_back(area);
  }
  MOGRAS_CHECK(area > 0, "place_object: receptacle of zero area");
  const auto n_samples = std::size_t(std::clamp(
      std::ceil(area / (opt.sample_spacing * opt.sample_spacing)), 1.0, double(opt.max_samples)));
  Cloud cloud;
  std::vector<double> sample_z;
  cloud.pts.reserve(n_samples);
  for (std::size_t s = 0; s < n_samples; ++s) {
    const double u = rng.uniform() * area;
    const std::size_t k = std::size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
    const auto& F = mesh.faces[rec.faces[std::min(k, cdf.size() - 1)]];
    double a = rng.uniform(), b = rng.uniform();
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    const Vec3d p0 = mesh.vertices[F[0]].cast<double>(), p1 = mesh.vertices[F[1]].cast<double>(),
                p2 = mesh.vertices[F[2]].cast<double>();
    const Vec3d p = p0 + a * (p1 - p0) + b * (p2 - p0);
    cloud.pts.push_back(p.head<2>());
    sample_z.push_back(p.z());
  }
  KdTree tree(2, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  std::vector<std::pair<std::uint32_t, double>> hits;
  const double q[2] = {reach_centre.x(), reach_centre.y()};
  tree.radiusSearch(q, opt.reach_radius * opt.reach_radius, hits,
                    nanoflann::SearchParams(32, 0, false));
  SurfacePoints sp;
  sp.order = shuffled(hits, rng);
  sp.cloud = std::move(cloud);
  sp.z = std::move(sample_z);
  return sp;
}

#pragma GCC diagnostic pop

// 3. Footprint and the object's samples for the occupancy test.
Site make_site(const PlacementScene::Impl& S, const scene::Receptacle& rec, const Object& obj,
               const PlacementOptions& opt) {
  Site site{S, rec, obj, opt, make_footprint(obj, opt), {}};
  if (opt.use_occupancy && S.fields && !S.fields->occupancy.empty()) {
    const auto& f = obj.sdf;
    for (int k = 0; k < f.dims()[2]; k += 4)
      for (int j = 0; j < f.dims()[1]; j += 4)
        for (int i = 0; i < f.dims()[0]; i += 4)
          if (f.at(i, j, k) < 0)
            site.interior.push_back(f.origin() + f.voxel_size() * Vec3d(i + 0.5, j + 0.5, k + 0.5));
    const std::size_t stride = std::max<std::size_t>(1, obj.mesh.num_vertices() / 2000);
    for (std::size_t v = 0; v < obj.mesh.num_vertices(); v += stride)
      site.interior.push_back(obj.mesh.vertices[v].cast<double>());
  }
  for (const auto& v : obj.mesh.vertices)
    site.r_obj = std::max(site.r_obj, double(v.head<2>().norm()));
  site.height = obj.bounds.hi.z();
  // Rays start above the object's top when resting on the receptacle's highest point, so any
  // surface in the footprint's columns up to there is hit before the support.
  site.z_start = rec.bounds.hi.z() + site.height + opt.ray_start_above;
  site.z_floor = rec.bounds.lo.z() - opt.support_tolerance;
  return site;
}

// 4. Support rays down the footprint's columns at candidate point p turned by R2: the support
// height, or nothing (the rejection counted) when a ray misses the receptacle, meets clutter
// first, or starts inside a closed clutter object.
std::optional<double> support_height(const Site& site, const Vec3d& p, const Eigen::Matrix2d& R2,
                                     std::vector<geometry::Ray>& rays,
                                     PlacementRejections& rejected) {
  const auto& fp = site.fp;
  const double z_start = site.z_start;
  for (std::size_t s = 0; s < fp.samples.size(); ++s) {
    const Vec2d w = p.head<2>() + R2 * fp.samples[s].xy;
    rays[s].origin = Vec3d(w.x(), w.y(), z_start);
    rays[s].direction = -Vec3d::UnitZ();
    rays[s].tnear = 0;
    rays[s].tfar = z_start - site.z_floor;
  }
  const auto hit = site.S.rays.intersect(std::span<const geometry::Ray>(rays));
  double support = -std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < hit.size(); ++s) {
    if (!hit[s].hit) {
      ++rejected.off_surface;
      return std::nullopt;
    } else if (!site.is_support(hit[s].face, z_start - hit[s].t)) {
      ++rejected.on_clutter;
      return std::nullopt;
    } else if (!std::isnan(fp.samples[s].bottom)) {
      support = std::max(support, z_start - hit[s].t - fp.samples[s].bottom);
    }
  }
  // Inside a closed clutter object taller than this one: looking up from the support, the
  // first other surface is seen from inside (its outward normal points up).
  for (std::size_t s = 0; s < hit.size(); ++s) {
    rays[s].origin = Vec3d(rays[s].origin.x(), rays[s].origin.y(), z_start - hit[s].t + 1e-3);
    rays[s].direction = Vec3d::UnitZ();
    rays[s].tnear = 0;
    rays[s].tfar = site.opt.enclosure_check;
  }
  const auto up = site.S.rays.intersect(std::span<const geometry::Ray>(rays));
  for (std::size_t s = 0; s < up.size(); ++s)
    if (up[s].hit && up[s].normal.z() > 0 && !site.is_support(up[s].face, z_start - hit[s].t)) {
      ++rejected.inside_clutter;
      return std::nullopt;
    }
  return std::isfinite(support) ? support : p.z();
}

// 5a. Clutter: samples of the scene faces near the object (not the receptacle's) closer to it
// than clutter_clearance, above the support.
bool hits_clutter(const Site& site, const Vec3d& p, const Mat3d& R, const Vec3d& t,
                  FaceStamps& stamps) {
  const auto& S = site.S;
  const auto& mesh = S.scene->mesh;
  const auto& opt = site.opt;
  const double support = t.z();
  bool collide = false;
  const Vec3d blo(p.x() - site.r_obj, p.y() - site.r_obj, support),
      bhi(p.x() + site.r_obj, p.y() + site.r_obj, support + site.height);
  const Vec3d olo = site.obj.bounds.lo - Vec3d::Constant(opt.clutter_clearance),
              ohi = site.obj.bounds.hi + Vec3d::Constant(opt.clutter_clearance);
  ++stamps.cur;
  auto test_point = [&](const Vec3d& w) {
    if (w.z() < support + opt.support_tolerance) return false;
    const Vec3d o = R.transpose() * (w - t);
    if ((o.array() < olo.array()).any() || (o.array() > ohi.array()).any()) return false;
    return site.obj.sdf.value(o) < opt.clutter_clearance;
  };
  for (int j = S.cell_y(blo.y()); j <= S.cell_y(bhi.y()) && !collide; ++j)
    for (int i = S.cell_x(blo.x()); i <= S.cell_x(bhi.x()) && !collide; ++i)
      for (const auto f : S.buckets[std::size_t(i) + std::size_t(S.nx) * j]) {
        if (stamps.stamp[f] == stamps.cur) continue;
        stamps.stamp[f] = stamps.cur;
        if (site.is_rec(f)) continue;
        const auto& F = mesh.faces[f];
        const Vec3d a = mesh.vertices[F[0]].cast<double>(), b = mesh.vertices[F[1]].cast<double>(),
                    cc = mesh.vertices[F[2]].cast<double>();
        const Vec3d flo = a.cwiseMin(b).cwiseMin(cc), fhi = a.cwiseMax(b).cwiseMax(cc);
        if ((fhi.array() < blo.array() - opt.clutter_clearance).any() ||
            (flo.array() > bhi.array() + opt.clutter_clearance).any())
          continue;
        const double longest = std::max({(b - a).norm(), (cc - b).norm(), (a - cc).norm()});
        const int n = std::clamp(int(std::ceil(longest / opt.clutter_sample_spacing)), 1, 100);
        for (int u = 0; u <= n && !collide; ++u)
          for (int v = 0; u + v <= n && !collide; ++v)
            collide = test_point(a + (double(u) / n) * (b - a) + (double(v) / n) * (cc - a));
        if (collide) break;
      }
  return collide;
}

// 5b. Occupancy: an object sample (above occupancy_ignore) in an occupied voxel.
bool in_occupied_voxels(const Site& site, const Mat3d& R, const Vec3d& t) {
  for (const auto& o : site.interior) {
    if (o.z() < site.opt.occupancy_ignore) continue;
    if (site.S.fields->occupancy.occupied(Vec3f((R * o + t).cast<float>()))) return true;
  }
  return false;
}

// 6. The gap and penetration at the base vertices of the accepted pose.
void measure_base_contact(const Site& site, const Mat3d& R, const Vec3d& t, PlacementResult& res) {
  const auto& opt = site.opt;
  std::vector<geometry::Ray> br(site.fp.base_vertices.size());
  for (std::size_t k = 0; k < br.size(); ++k) {
    const Vec3d w = R * site.fp.base_vertices[k] + t;
    br[k].origin = w + Vec3d(0, 0, opt.ray_start_above);
    br[k].direction = -Vec3d::UnitZ();
    br[k].tfar = 2 * opt.ray_start_above;
  }
  const auto bh = site.S.rays.intersect(std::span<const geometry::Ray>(br));
  double min_clear = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < bh.size(); ++k)
    if (bh[k].hit) min_clear = std::min(min_clear, bh[k].t - opt.ray_start_above);
  if (std::isfinite(min_clear)) {
    res.gap = std::max(0.0, min_clear);
    res.penetration = std::max(0.0, -min_clear);
  }
}

}  // namespace

void validate(const PlacementOptions& o) {
  const OptionCheck check("placement");
  check.positive("reach_radius", o.reach_radius, "m");
  check.positive("sample_spacing", o.sample_spacing, "m");
  check.at_least("max_samples", double(o.max_samples), 1);
  check.at_least("max_candidates", o.max_candidates, 1);
  check.non_negative("base_height", o.base_height, "m");
  check.positive("footprint_spacing", o.footprint_spacing, "m");
  check.non_negative("edge_margin", o.edge_margin, "m");
  check.positive("ray_start_above", o.ray_start_above, "m");
  check.non_negative("support_tolerance", o.support_tolerance, "m");
  check.non_negative("support_band", o.support_band, "m");
  check.non_negative("enclosure_check", o.enclosure_check, "m");
  check.finite("clutter_clearance", o.clutter_clearance);
  check.positive("clutter_sample_spacing", o.clutter_sample_spacing, "m");
  check.non_negative("occupancy_ignore", o.occupancy_ignore, "m");
}

geometry::TriMesh placed_mesh(const Object& object, const Mat4d& pose) {
  geometry::TriMesh m = object.mesh;
  const Mat3d R = pose.topLeftCorner<3, 3>();
  const Vec3d t = pose.topRightCorner<3, 1>();
  for (auto& v : m.vertices) v = (R * v.cast<double>() + t).cast<float>();
  for (auto& n : m.normals) n = (R * n.cast<double>()).cast<float>();
  return m;
}

PlacementResult place_object(const PlacementScene& ps, const scene::Receptacle& rec,
                             const Object& obj, const Vec2d& reach_centre, Rng& rng,
                             const PlacementOptions& opt) {
  validate(opt);
  const auto& S = ps.impl();
  const auto& mesh = S.scene->mesh;
  MOGRAS_CHECK(!rec.faces.empty(), "place_object: receptacle without faces");
  for (const auto f : rec.faces)
    MOGRAS_CHECK(f < mesh.faces.size(),
                 "place_object: receptacle face " << f << " outside the scene " << S.scene->id);
  PlacementResult res;
  // 1. Candidate points, area-weighted; 2. within reach.
  const SurfacePoints points = sample_receptacle(mesh, rec, reach_centre, rng, opt);
  res.samples = points.z.size();
  const std::vector<std::size_t>& order = points.order;
  res.in_reach = order.size();
  // 3. Footprint and the object's samples for the occupancy test.
  const Site site = make_site(S, rec, obj, opt);
  FaceStamps stamps;
  stamps.stamp.assign(mesh.faces.size(), 0);
  std::vector<geometry::Ray> rays(site.fp.samples.size());

  const int max_tries = int(std::min<std::size_t>(order.size(), std::size_t(opt.max_candidates)));
  for (int c = 0; c < max_tries; ++c) {
    const std::size_t k = order[std::size_t(c)];
    const Vec3d p(points.cloud.pts[k].x(), points.cloud.pts[k].y(), points.z[k]);
    const double yaw = opt.random_yaw ? rng.uniform(0, 2 * kPi) : 0.0;
    ++res.tried;
    const Mat3d R = rot_z(yaw);
    // 4. Support rays.
    const std::optional<double> support =
        support_height(site, p, R.topLeftCorner<2, 2>(), rays, res.rejected);
    if (!support) continue;
    const Vec3d t(p.x(), p.y(), *support);
    // 5. Clutter.
    if (opt.avoid_clutter) {
      if (hits_clutter(site, p, R, t, stamps)) {
        ++res.rejected.collision;
        continue;
      }
      if (!site.interior.empty() && in_occupied_voxels(site, R, t)) {
        ++res.rejected.occupancy;
        continue;
      }
    }
    // 6. Accept; measure the gap and penetration at the base vertices.
    res.placed = true;
    res.yaw = yaw;
    res.translation = t;
    res.support_height = *support;
    res.pose = Mat4d::Identity();
    res.pose.topLeftCorner<3, 3>() = R;
    res.pose.topRightCorner<3, 1>() = t;
    res.reach_distance = (p.head<2>() - reach_centre).norm();
    measure_base_contact(site, R, t, res);
    return res;
  }
  return res;
}

}  // namespace mogras::object
