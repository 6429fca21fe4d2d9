#include "mogras/geometry/ray_caster.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <string>

#include "mogras/core/error.hpp"

namespace mogras::geometry {

namespace {

const char* embree_error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN:
      return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION:
      return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED:
      return "RTC_ERROR_CANCELLED";
  }
  return "RTC_ERROR_(unrecognised)";
}

/// Embree reports errors through a callback and a per-thread error code; the callback keeps
/// the last message so that the thrown exception can carry it.
struct ErrorSink {
  std::mutex mutex;
  std::string message;
};

void on_embree_error(void* user, RTCError code, const char* str) {
  auto* sink = static_cast<ErrorSink*>(user);
  std::lock_guard<std::mutex> lock(sink->mutex);
  sink->message = std::string(embree_error_name(code)) + ": " + (str ? str : "");
}

Vec3d closest_on_segment(const Vec3d& p, const Vec3d& a, const Vec3d& b, double& t) {
  const Vec3d ab = b - a;
  const double len2 = ab.squaredNorm();
  t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

/// The geometry the queries read (double copies of the float vertices).
struct MeshView {
  const std::vector<Vec3d>* vertices;
  const std::vector<Face>* faces;
  Vec3d vertex(std::uint32_t f, int k) const { return (*vertices)[(*faces)[f][k]]; }
};

constexpr std::size_t kBatch = 256;  // rays per rtcIntersect1M / rtcOccluded1M call

}  // namespace

ClosestPoint closest_point_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b,
                                       const Vec3d& c) {
  ClosestPoint r;
  auto set = [&](const Vec3d& w) {
    r.barycentric = w;
    r.point = w[0] * a + w[1] * b + w[2] * c;
    r.distance = (p - r.point).norm();
    return r;
  };
  const Vec3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return set({1, 0, 0});  // vertex a region
  const Vec3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return set({0, 1, 0});  // vertex b region
  const Vec3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return set({0, 0, 1});  // vertex c region

  const double vc = d1 * d4 - d3 * d2;  // signed area ratios of the sub-triangles
  const double vb = d5 * d2 - d1 * d6;
  const double va = d3 * d6 - d5 * d4;
  const double denom = va + vb + vc;  // proportional to the squared triangle area
  const double area2 = ab.cross(ac).squaredNorm();
  if (!(denom > 0) || !(area2 > 1e-30 * ab.squaredNorm() * ac.squaredNorm())) {
    // Degenerate triangle: the closest point lies on one of its edges.
    double t0 = 0, t1 = 0, t2 = 0;
    const Vec3d q0 = closest_on_segment(p, a, b, t0);
    const Vec3d q1 = closest_on_segment(p, b, c, t1);
    const Vec3d q2 = closest_on_segment(p, c, a, t2);
    const double e0 = (p - q0).squaredNorm(), e1 = (p - q1).squaredNorm(),
                 e2 = (p - q2).squaredNorm();
    if (e0 <= e1 && e0 <= e2) return set({1 - t0, t0, 0});
    if (e1 <= e2) return set({0, 1 - t1, t1});
    return set({t2, 0, 1 - t2});
  }
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {  // edge ab region
    const double t = d1 / (d1 - d3);
    return set({1 - t, t, 0});
  }
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {  // edge ac region
    const double t = d2 / (d2 - d6);
    return set({1 - t, 0, t});
  }
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {  // edge bc region
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return set({0, 1 - t, t});
  }
  const double v = vb / denom, w = vc / denom;  // face interior
  return set({1 - v - w, v, w});
}

struct RayCaster::Impl {
  ErrorSink errors;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Vec3d> vertices;  // double copies of the float vertices, for exact geometry
  std::vector<Face> faces;
  double scale = 1.0;      // bounding-box diagonal, for the crossing-count step
  double magnitude = 0.0;  // the largest |coordinate| of a vertex, for point-query margins

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void check(const char* what) {
    const RTCError code = rtcGetDeviceError(device);
    if (code == RTC_ERROR_NONE) return;
    std::string msg;
    {
      std::lock_guard<std::mutex> lock(errors.mutex);
      msg = errors.message;
    }
    if (msg.empty()) msg = embree_error_name(code);
    throw Error(std::string("Embree error in ") + what + ": " + msg);
  }

  MeshView view() const { return MeshView{&vertices, &faces}; }
};

namespace {

void check_ray(const Ray& r) {
  MOGRAS_CHECK(r.origin.allFinite() && r.direction.allFinite() && r.direction.squaredNorm() > 0,
               "ray needs a finite origin and a finite non-zero direction, got origin "
                   << r.origin.transpose() << " direction " << r.direction.transpose());
  MOGRAS_CHECK(r.tnear >= 0 && !std::isnan(r.tfar), "ray needs tnear >= 0 and tfar not NaN");
}

/// Converts a ray already accepted by check_ray (no throwing: used inside OpenMP regions).
void to_embree(const Ray& r, RTCRay& e) {
  e.org_x = static_cast<float>(r.origin.x());
  e.org_y = static_cast<float>(r.origin.y());
  e.org_z = static_cast<float>(r.origin.z());
  e.dir_x = static_cast<float>(r.direction.x());
  e.dir_y = static_cast<float>(r.direction.y());
  e.dir_z = static_cast<float>(r.direction.z());
  e.tnear = static_cast<float>(r.tnear);
  e.tfar = static_cast<float>(r.tfar);
  e.time = 0.0f;
  e.mask = 0xFFFFFFFFu;
  e.id = 0;
  e.flags = 0;
}

void to_embree(const Ray& r, RTCRayHit& e) {
  to_embree(r, e.ray);
  e.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  e.hit.primID = RTC_INVALID_GEOMETRY_ID;
  e.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

}  // namespace

RayCaster::RayCaster(const TriMesh& mesh, const std::string& context)
    : impl_(std::make_unique<Impl>()) {
  mesh.validate(context);
  Impl& m = *impl_;
  m.vertices.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) m.vertices.push_back(v.cast<double>());
  m.faces = mesh.faces;
  const Box3d box = mesh.bounds();
  m.scale = box.empty() ? 1.0 : std::max(box.size().norm(), 1e-3);
  if (!box.empty())
    m.magnitude = std::max(box.lo.cwiseAbs().maxCoeff(), box.hi.cwiseAbs().maxCoeff());

  m.device = rtcNewDevice("verbose=0");
  if (!m.device)
    throw Error(std::string("Embree error in rtcNewDevice: ") +
                embree_error_name(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(m.device, on_embree_error, &m.errors);
  m.scene = rtcNewScene(m.device);
  m.check("rtcNewScene");
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  if (!mesh.faces.empty()) {
    RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    m.check("rtcNewGeometry");
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                           RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                           mesh.vertices.size()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.faces.size()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      m.check("rtcSetNewGeometryBuffer");
      throw Error("Embree error in rtcSetNewGeometryBuffer: no buffer returned");
    }
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) vb[3 * i + k] = mesh.vertices[i][k];
    for (std::size_t f = 0; f < mesh.faces.size(); ++f)
      for (int k = 0; k < 3; ++k) ib[3 * f + k] = mesh.faces[f][k];
    rtcCommitGeometry(geom);
    rtcAttachGeometry(m.scene, geom);
    rtcReleaseGeometry(geom);
    m.check("rtcAttachGeometry");
  }
  rtcCommitScene(m.scene);
  m.check("rtcCommitScene");
}

RayCaster::~RayCaster() = default;
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;

std::size_t RayCaster::num_faces() const {
  return impl_->faces.size();
}

namespace {

RayHit from_embree(const MeshView& m, const RTCRayHit& e) {
  RayHit h;
  if (e.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.hit = true;
  h.t = e.ray.tfar;
  h.face = e.hit.primID;
  h.u = e.hit.u;
  h.v = e.hit.v;
  const Vec3d a = m.vertex(h.face, 0);
  const Vec3d n = (m.vertex(h.face, 1) - a).cross(m.vertex(h.face, 2) - a);
  const double len = n.norm();
  h.normal = len > 0 ? Vec3d(n / len) : Vec3d::Zero();
  return h;
}

}  // namespace

RayHit RayCaster::intersect(const Ray& ray) const {
  check_ray(ray);
  RTCRayHit e;
  to_embree(ray, e);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcIntersect1(impl_->scene, &ctx, &e);
  return from_embree(impl_->view(), e);
}

namespace {

/// Rays already accepted by check_ray, in batches of kBatch over the threads: each batch
/// converted to Embree's `Entry` (RTCRay or RTCRayHit), traced by one stream call
/// `trace(ctx, entries, count)`, and each entry handed back as `read(ray index, entry)`.
template <typename Entry, typename Trace, typename Read>
void trace_in_batches(std::span<const Ray> rays, const Trace& trace, const Read& read) {
  const auto nbatches = static_cast<std::ptrdiff_t>((rays.size() + kBatch - 1) / kBatch);
#pragma omp parallel
  {
    std::vector<Entry> buf(kBatch);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
#pragma omp for schedule(dynamic)
    for (std::ptrdiff_t b = 0; b < nbatches; ++b) {
      const std::size_t lo = static_cast<std::size_t>(b) * kBatch;
      const std::size_t n = std::min(kBatch, rays.size() - lo);
      for (std::size_t i = 0; i < n; ++i) to_embree(rays[lo + i], buf[i]);
      trace(ctx, buf.data(), static_cast<unsigned>(n));
      for (std::size_t i = 0; i < n; ++i) read(lo + i, buf[i]);
    }
  }
}

}  // namespace

std::vector<RayHit> RayCaster::intersect(std::span<const Ray> rays) const {
  for (const auto& r : rays) check_ray(r);  // before the parallel region: no throw inside
  std::vector<RayHit> out(rays.size());
  const MeshView view = impl_->view();
  trace_in_batches<RTCRayHit>(
      rays,
      [&](RTCIntersectContext& ctx, RTCRayHit* e, unsigned n) {
        rtcIntersect1M(impl_->scene, &ctx, e, n, sizeof(RTCRayHit));
      },
      [&](std::size_t i, const RTCRayHit& e) { out[i] = from_embree(view, e); });
  return out;
}

bool RayCaster::occluded(const Ray& ray) const {
  check_ray(ray);
  RTCRay e;
  to_embree(ray, e);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcOccluded1(impl_->scene, &ctx, &e);
  return e.tfar == -std::numeric_limits<float>::infinity();
}

std::vector<std::uint8_t> RayCaster::occluded(std::span<const Ray> rays) const {
  for (const auto& r : rays) check_ray(r);
  std::vector<std::uint8_t> out(rays.size());
  trace_in_batches<RTCRay>(
      rays,
      [&](RTCIntersectContext& ctx, RTCRay* e, unsigned n) {
        rtcOccluded1M(impl_->scene, &ctx, e, n, sizeof(RTCRay));
      },
      [&](std::size_t i, const RTCRay& e) {
        out[i] = e.tfar == -std::numeric_limits<float>::infinity() ? 1 : 0;
      });
  return out;
}

namespace {

struct PointQueryData {
  const MeshView* mesh;
  Vec3d p;
  ClosestPoint best;
  double slack;  // search_radius's
};

/// Embree's search radius for the double radius r: every face within r of the exact point p
/// must lie within it of the float point Embree searches around, in Embree's float arithmetic.
/// `slack` (from point_query) covers both; a relative margin and the rounding up to float cover
/// the radius's own rounding. A larger sphere only hands the callbacks more faces, each tested
/// exactly.
float search_radius(double r, double slack) {
  if (std::isinf(r)) return std::numeric_limits<float>::infinity();
  return std::nextafter(static_cast<float>((r + slack) * (1.0 + 1e-6)),
                        std::numeric_limits<float>::infinity());
}

/// An Embree point query at p (rounded to float) within `radius`. `slack` receives the margin
/// its radius needs beyond the double one: how far the rounding moved p (without it a face
/// within the radius by less than that is missed: RayCaster tests), and 4 float ulps of the
/// largest coordinate involved, a margin for Embree's own float arithmetic.
RTCPointQuery point_query(const Vec3d& p, double radius, double magnitude, double& slack) {
  RTCPointQuery q;
  q.x = static_cast<float>(p.x());
  q.y = static_cast<float>(p.y());
  q.z = static_cast<float>(p.z());
  q.time = 0.0f;
  const Vec3d qd(q.x, q.y, q.z);
  slack =
      (p - qd).norm() + 4.0 * std::ldexp(std::max(qd.lpNorm<Eigen::Infinity>(), magnitude), -24);
  q.radius = search_radius(radius, slack);
  return q;
}

/// True when triangle (a, b, c) lies farther than `limit` from p for certain: its bounding
/// box does, with a margin far above the rounding of either computation, so it rules out only
/// what the exact test (closest_point_on_triangle) would rule out too. A few operations where
/// the exact test takes dozens: Embree hands the callbacks every triangle of the leaves its
/// search sphere touches, most of them beyond the limit.
bool box_beyond(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c, double limit) {
  const Vec3d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
  const Vec3d gap = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  const double slack = 1e-9 + 1e-12 * (p.lpNorm<Eigen::Infinity>() + (hi - lo).maxCoeff());
  const double r = limit + slack;
  return gap.squaredNorm() > r * r;
}

bool point_query_callback(RTCPointQueryFunctionArguments* args) {
  auto* d = static_cast<PointQueryData*>(args->userPtr);
  const auto f = args->primID;
  const Vec3d a = d->mesh->vertex(f, 0), b = d->mesh->vertex(f, 1), v2 = d->mesh->vertex(f, 2);
  // (Not closer than the best so far: it would not replace it.)
  if (std::isfinite(d->best.distance) && box_beyond(d->p, a, b, v2, d->best.distance)) return false;
  ClosestPoint c = closest_point_on_triangle(d->p, a, b, v2);
  if (!(c.distance < d->best.distance)) return false;
  c.face = f;
  d->best = c;
  // Shrink the search sphere, rounded up so that float culling never drops an equal candidate.
  const float r = search_radius(c.distance, d->slack);
  if (r < args->query->radius) {
    args->query->radius = r;
    return true;
  }
  return false;
}

}  // namespace

ClosestPoint RayCaster::closest_point(const Vec3d& p, double max_distance) const {
  MOGRAS_CHECK(p.allFinite(), "closest_point needs a finite query point, got " << p.transpose());
  MOGRAS_CHECK(max_distance >= 0, "closest_point needs max_distance >= 0, got " << max_distance);
  const MeshView view = impl_->view();
  PointQueryData d{&view, p, ClosestPoint{}, 0.0};
  if (impl_->faces.empty()) return d.best;
  RTCPointQuery q = point_query(p, max_distance, impl_->magnitude, d.slack);
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(impl_->scene, &q, &ctx, point_query_callback, &d);
  if (d.best.distance > max_distance) return ClosestPoint{};
  return d.best;
}

namespace {

struct WithinData {
  const MeshView* mesh;
  Vec3d p;
  double distance;
  bool found;
};

bool within_callback(RTCPointQueryFunctionArguments* args) {
  auto* d = static_cast<WithinData*>(args->userPtr);
  if (d->found) return false;
  const auto f = args->primID;
  const Vec3d a = d->mesh->vertex(f, 0), b = d->mesh->vertex(f, 1), v2 = d->mesh->vertex(f, 2);
  if (box_beyond(d->p, a, b, v2, d->distance)) return false;
  const ClosestPoint c = closest_point_on_triangle(d->p, a, b, v2);
  if (!(c.distance <= d->distance)) return false;
  d->found = true;
  args->query->radius = 0.0f;  // found: nothing else needs visiting
  return true;
}

}  // namespace

bool RayCaster::any_within(const Vec3d& p, double distance) const {
  MOGRAS_CHECK(p.allFinite(), "any_within needs a finite query point, got " << p.transpose());
  MOGRAS_CHECK(distance >= 0, "any_within needs a distance >= 0, got " << distance);
  const MeshView view = impl_->view();
  WithinData d{&view, p, distance, false};
  if (impl_->faces.empty()) return false;
  double slack = 0.0;
  RTCPointQuery q = point_query(p, distance, impl_->magnitude, slack);
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(impl_->scene, &q, &ctx, within_callback, &d);
  return d.found;
}

int RayCaster::count_crossings(const Ray& ray) const {
  const double dir_len = ray.direction.norm();
  // Step past each hit by a small distance relative to the scene and the origin's magnitude
  // (vertices are single precision), so a hit on a shared edge is not counted twice.
  const double step = 1e-5 * (impl_->scale + ray.origin.lpNorm<Eigen::Infinity>()) / dir_len;
  Ray r = ray;
  int count = 0;
  for (std::size_t guard = 0; guard <= impl_->faces.size(); ++guard) {
    const RayHit h = intersect(r);
    if (!h.hit) break;
    ++count;
    r.tnear = h.t + step;
    if (!(r.tnear <= r.tfar)) break;
  }
  return count;
}

bool RayCaster::inside(const Vec3d& p) const {
  static const std::array<Vec3d, 3> dirs = {Vec3d(0.3141, 0.7071, 0.6334).normalized(),
                                            Vec3d(-0.8112, 0.2719, -0.5177).normalized(),
                                            Vec3d(0.1377, -0.5893, 0.7961).normalized()};
  int votes = 0;
  for (const auto& d : dirs) {
    Ray r;
    r.origin = p;
    r.direction = d;
    votes += count_crossings(r) % 2;
  }
  return votes >= 2;
}

}  // namespace mogras::geometry
