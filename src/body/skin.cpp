#include "mogras/body/skin.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "mogras/body/skeleton.hpp"
#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"

namespace mogras::body {

namespace {

// ---------------------------------------------------------------------------------------
// Distance primitives. Each returns a 1-Lipschitz lower bound of the signed distance.

/// Round cone (tapered capsule) from a (radius ra) to b (radius rb), optionally scaled per
/// world axis about a (the value is then multiplied by the smallest scale, which keeps it a
/// lower bound of the distance to the scaled shape).
struct Cone {
  Vec3d a, b;
  double ra = 0, rb = 0;
  Vec3d scale = Vec3d::Ones();
  double radius() const { return 0.5 * (ra + rb); }
  double eval(const Vec3d& p0) const {
    const Vec3d p = a + (p0 - a).cwiseQuotient(scale);
    const double m = scale.minCoeff();
    const Vec3d ba = b - a;
    const double l2 = ba.squaredNorm();
    if (l2 < 1e-16) return ((p - a).norm() - ra) * m;
    // Inigo Quilez's exact round-cone distance.
    const double rr = ra - rb;
    const double a2 = l2 - rr * rr;
    const double il2 = 1.0 / l2;
    const Vec3d pa = p - a;
    const double y = pa.dot(ba);
    const double z = y - l2;
    const double x2 = (pa * l2 - ba * y).squaredNorm();
    const double y2 = y * y * l2;
    const double z2 = z * z * l2;
    const double k = (rr > 0 ? 1.0 : rr < 0 ? -1.0 : 0.0) * rr * rr * x2;
    double d;
    if ((z > 0 ? 1.0 : z < 0 ? -1.0 : 0.0) * a2 * z2 > k)
      d = std::sqrt(x2 + z2) * il2 - rb;
    else if ((y > 0 ? 1.0 : y < 0 ? -1.0 : 0.0) * a2 * y2 < k)
      d = std::sqrt(x2 + y2) * il2 - ra;
    else
      d = (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - ra;
    return d * m;
  }
  void extend(Box3d& box) const {
    const double r = std::max(ra, rb) * scale.maxCoeff();
    for (const Vec3d& c : {a, Vec3d(a + (b - a).cwiseProduct(scale))}) {
      box.extend(c - Vec3d::Constant(r));
      box.extend(c + Vec3d::Constant(r));
    }
  }
};

/// Box with rounded edges: outer half extents `half`, rounding radius r (< every half).
struct RoundBox {
  Vec3d center, half;
  double r = 0;
  double radius() const { return half.minCoeff(); }
  double eval(const Vec3d& p) const {
    const Vec3d q = (p - center).cwiseAbs() - (half - Vec3d::Constant(r));
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - r;
  }
  void extend(Box3d& box) const {
    box.extend(center - half);
    box.extend(center + half);
  }
};

/// Polynomial smooth minimum (1-Lipschitz when a and b are), blend width k.
double smin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

double box_distance(const Box3d& b, const Vec3d& p) {
  return (b.lo - p).cwiseMax(p - b.hi).cwiseMax(0.0).norm();
}

/// Parts evaluated with min (no blending among them), blended into `base` with width k.
struct Group {
  std::vector<Cone> cones;
  std::vector<RoundBox> boxes;
  Box3d bounds;  ///< inflated bounding box; far from it the group is not evaluated
  double min_value(const Vec3d& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& c : cones) d = std::min(d, c.eval(p));
    for (const auto& b : boxes) d = std::min(d, b.eval(p));
    return d;
  }
  /// The radius of the part nearest p (by value) and its value.
  double nearest_radius(const Vec3d& p, double& value) const {
    double r = 0;
    for (const auto& c : cones)
      if (const double d = c.eval(p); d < value) value = d, r = c.radius();
    for (const auto& b : boxes)
      if (const double d = b.eval(p); d < value) value = d, r = b.radius();
    return r;
  }
  void finish(double margin) {
    bounds = Box3d{};
    for (const auto& c : cones) c.extend(bounds);
    for (const auto& b : boxes) b.extend(bounds);
    bounds.lo -= Vec3d::Constant(margin);
    bounds.hi += Vec3d::Constant(margin);
  }
};

/// The body as a distance function over the left half (x >= 0; the right half is the
/// mirror image, evaluated at |x|).
struct BodySdf {
  std::vector<Cone> torso;  // chained, blended with k_torso
  double k_torso = 0;
  Group head, arm, hand_palm, fingers, leg;
  double k_head = 0, k_arm = 0, k_hand = 0, k_wrist = 0, k_leg = 0;
  double floor_y = 0;
  Box3d hand_bounds;    ///< medium-grid region (left hand)
  Box3d finger_bounds;  ///< fine-grid region (the four fingers, left)

  double hand_value(const Vec3d& p) const {
    return smin(hand_palm.min_value(p), fingers.min_value(p), k_hand);
  }

  double eval(const Vec3d& p0) const {
    const Vec3d p(std::abs(p0.x()), p0.y(), p0.z());
    double core = torso[0].eval(p);
    for (std::size_t i = 1; i < torso.size(); ++i) core = smin(core, torso[i].eval(p), k_torso);
    double f = core;
    // A group changes smin(core, g) only where g < core + k.
    if (box_distance(head.bounds, p) < core + k_head)
      f = std::min(f, smin(core, head.min_value(p), k_head));
    if (box_distance(arm.bounds, p) < core + k_arm) {
      double g = arm.min_value(p);
      if (box_distance(hand_palm.bounds, p) < g + k_wrist ||
          box_distance(fingers.bounds, p) < g + k_wrist)
        g = smin(g, hand_value(p), k_wrist);
      f = std::min(f, smin(core, g, k_arm));
    }
    if (box_distance(leg.bounds, p) < core + k_leg)
      f = std::min(f, smin(core, leg.min_value(p), k_leg));
    return std::max(f, floor_y - p.y());
  }

  /// Radius of the part nearest p (for the simplification's size field).
  double local_radius(const Vec3d& p0) const {
    const Vec3d p(std::abs(p0.x()), p0.y(), p0.z());
    double value = std::numeric_limits<double>::infinity(), r = 0.1;
    for (const auto& c : torso)
      if (const double d = c.eval(p); d < value) value = d, r = c.radius();
    for (const Group* g : {&head, &arm, &hand_palm, &fingers, &leg})
      if (box_distance(g->bounds, p) < value)
        if (const double rr = g->nearest_radius(p, value); rr > 0) r = rr;
    return r;
  }
};

BodySdf build_sdf(const RestPose& rest, const RestShape& shape) {
  validate(shape);
  const auto& J = rest.joints;
  const double s = shape.stature / 1.70;  // length scale of the radii
  // Radii below are for a slim adult; 1.07 brings girth 1 to an average 70 kg at 1.70 m.
  const double g = 1.07 * shape.girth;
  const double fy = rest.floor_y;
  BodySdf b;
  b.floor_y = fy;

  // Trunk: elliptical sections (semi-axes from adult girths: hip 0.98 m, waist 0.80 m,
  // chest 0.95 m circumference), x semi-axis = 1.45 z semi-axis.
  const Vec3d sx(1.45, 1.0, 1.0);
  const double y_hip = J[kLeftHip].y(), y_sh = J[kLeftShoulder].y();
  const Vec3d lv_a(0, y_hip - 0.015 * s, -0.01 * s), lv_b(0, J[kSpine2].y(), 0.0);
  const Vec3d lv_c(0, J[kSpine3].y() + 0.03 * s, 0.01 * s), lv_d(0, y_sh - 0.02 * s, -0.005 * s);
  b.torso.push_back({lv_a, lv_b, 0.112 * s * g, 0.093 * s * g, sx});
  b.torso.push_back({lv_b, lv_c, 0.093 * s * g, 0.106 * s * g, sx});
  b.torso.push_back({lv_c, lv_d, 0.106 * s * g, 0.090 * s * g, sx});
  b.k_torso = 0.05 * s;

  // Neck and head: the head ellipsoid's top is the rest pose's head_top.
  const double head_ry = 0.115 * s;
  const Vec3d head_c(0, rest.head_top.y() - head_ry, 0.012 * s);
  b.head.cones.push_back({Vec3d(0, J[kNeck].y() - 0.04 * s, -0.01 * s), J[kHead], 0.056 * s * g,
                          0.050 * s * g, Vec3d::Ones()});
  b.head.cones.push_back({head_c, head_c, head_ry, head_ry, Vec3d(0.67, 1.0, 0.85)});
  const Vec3d face_c(0, head_c.y() - 0.045 * s, head_c.z() + 0.022 * s);
  b.head.cones.push_back({face_c, face_c, 0.075 * s, 0.075 * s, Vec3d(0.75, 1.0, 1.0)});
  b.k_head = 0.03 * s;
  b.head.finish(0.06 * s);

  // Arm (left; palm down).
  const Vec3d sh = J[kLeftShoulder], el = J[kLeftElbow], wr = J[kLeftWrist];
  b.arm.cones.push_back({sh + Vec3d(0.005, 0.004, 0) * s, sh + Vec3d(0.005, 0.004, 0) * s,
                         0.053 * s * g, 0.053 * s * g, Vec3d::Ones()});
  b.arm.cones.push_back({sh, el, 0.047 * s * g, 0.041 * s * g, Vec3d::Ones()});
  b.arm.cones.push_back({el, wr, 0.041 * s * g, 0.029 * s, Vec3d(1.0, 0.78, 1.0)});
  b.k_arm = 0.04 * s;
  b.k_wrist = 0.015 * s;
  b.arm.finish(0.06 * s);

  // Hand, in hand units h (wrist to middle fingertip), hand frame = world axes (x along the
  // arm, y up, z thumb side).
  const double h = rest.fingertips[0][int(Finger::middle)].x() - wr.x();
  const Vec3d hx(1, 0, 0);
  {
    const double x0 = 0.02 * h, x1 = 0.50 * h, z0 = -0.205 * h, z1 = 0.14 * h;
    RoundBox palm;
    palm.center = wr + Vec3d(0.5 * (x0 + x1), -0.02 * h, 0.5 * (z0 + z1));
    palm.half = Vec3d(0.5 * (x1 - x0), 0.075 * h, 0.5 * (z1 - z0));
    palm.r = 0.05 * h;
    b.hand_palm.boxes.push_back(palm);
  }
  // Finger radii (h units) at MCP, PIP, DIP and the tip; index, middle, pinky, ring.
  constexpr double kFingerR[4][4] = {{0.039, 0.036, 0.033, 0.030},
                                     {0.040, 0.037, 0.034, 0.031},
                                     {0.031, 0.029, 0.027, 0.025},
                                     {0.036, 0.034, 0.031, 0.028}};
  constexpr double kThumbR[4] = {0.065, 0.050, 0.046, 0.040};
  for (int f = 0; f < 5; ++f) {
    const double* r = f < 4 ? kFingerR[f] : kThumbR;
    std::array<Vec3d, 4> p;
    for (int k = 0; k < 3; ++k)
      p[std::size_t(k)] = J[std::size_t(finger_joint(Side::left, Finger(f), k))];
    p[3] = rest.fingertips[0][std::size_t(f)];
    const Vec3d dir = (p[3] - p[2]).normalized();
    p[3] -= dir * (r[3] * h);            // the skin's extremity is the fingertip point
    if (f < 4) p[0] -= hx * (0.03 * h);  // root inside the palm
    for (int k = 0; k < 3; ++k)
      b.fingers.cones.push_back(
          {p[std::size_t(k)], p[std::size_t(k + 1)], r[k] * h, r[k + 1] * h, Vec3d::Ones()});
  }
  b.k_hand = 0.03 * h;
  b.hand_palm.finish(0.02 * s);
  b.fingers.finish(0.02 * s);
  // Grid zones: the parts' boxes with a few millimetres to spare.
  for (const auto& c : b.fingers.cones) c.extend(b.hand_bounds);
  for (const auto& x : b.hand_palm.boxes) x.extend(b.hand_bounds);
  b.hand_bounds.lo -= Vec3d::Constant(0.00413 * s);  // not a multiple of the spacings
  b.hand_bounds.hi += Vec3d::Constant(0.00413 * s);
  for (int f = 0; f < 4; ++f)
    for (int k = 0; k < 3; ++k) b.fingers.cones[std::size_t(3 * f + k)].extend(b.finger_bounds);
  b.finger_bounds.lo -= Vec3d::Constant(0.00317 * s);
  b.finger_bounds.hi += Vec3d::Constant(0.00317 * s);
  b.finger_bounds.lo.x() += 0.02 * h;  // the roots inside the palm need no fine grid

  // Leg and foot; the sole is cut flat at the floor.
  const Vec3d hip = J[kLeftHip], kn = J[kLeftKnee], an = J[kLeftAnkle], ft = J[kLeftFoot];
  const Vec3d calf = kn + 0.3 * (an - kn) + Vec3d(0, 0, -0.012 * s);
  b.leg.cones.push_back({hip, kn, 0.082 * s * g, 0.055 * s * g, Vec3d::Ones()});
  b.leg.cones.push_back({kn, calf, 0.053 * s * g, 0.057 * s * g, Vec3d::Ones()});
  b.leg.cones.push_back({calf, an, 0.057 * s * g, 0.034 * s, Vec3d::Ones()});
  const double heel_r = 0.032 * s, ball_r = 0.022 * s, toe_r = 0.012 * s;
  const Vec3d heel(an.x(), fy + 0.8 * heel_r, rest.heels[0].z() + heel_r);
  const Vec3d ball_m(an.x() - 0.016 * s, fy + 0.8 * ball_r, ft.z());
  const Vec3d ball_l(an.x() + 0.022 * s, fy + 0.8 * ball_r, ft.z() - 0.015 * s);
  const Vec3d ball(an.x() + 0.003 * s, fy + 0.9 * toe_r, ft.z());
  const Vec3d toe(an.x() + 0.003 * s, fy + 0.9 * toe_r, rest.toe_tips[0].z() - toe_r);
  b.leg.cones.push_back({heel, ball_m, heel_r, ball_r, Vec3d::Ones()});
  b.leg.cones.push_back({heel, ball_l, heel_r, 0.8 * ball_r, Vec3d::Ones()});
  b.leg.cones.push_back({an, Vec3d(an.x(), fy + 0.025 * s, ft.z() - 0.02 * s), 0.034 * s, 0.02 * s,
                         Vec3d(1.3, 1.0, 1.0)});
  b.leg.cones.push_back({ball, toe, toe_r, toe_r, Vec3d(3.0, 1.0, 1.0)});
  b.k_leg = 0.04 * s;
  b.leg.finish(0.06 * s);
  return b;
}

// ---------------------------------------------------------------------------------------
// Rectilinear grid and marching tetrahedra.

/// A spacing zone of one grid axis.
struct Zone {
  double lo, hi, spacing;
};

/// Samples from lo to hi: `coarse` spacing outside the zones, the smallest zone spacing
/// inside them (steps are shortened to land on zone boundaries).
std::vector<double> axis_samples(double lo, double hi, double coarse,
                                 const std::vector<Zone>& zones) {
  std::vector<double> v{lo};
  double x = lo;
  while (x < hi) {
    double step = coarse;
    for (const Zone& z : zones)
      if (x >= z.lo - 1e-12 && x < z.hi) step = std::min(step, z.spacing);
    for (const Zone& z : zones)
      if (x < z.lo - 1e-12 && x + step > z.lo) step = z.lo - x;
    x += std::max(step, 1e-6);
    v.push_back(x);
  }
  return v;
}

struct HalfMesh {
  std::vector<Vec3d> vertices;
  std::vector<Face> faces;
};

HalfMesh march(const BodySdf& sdf, const Box3d& domain, const SkinOptions& o, SkinStats& st) {
  // Fine spacing where the four fingers are (their gaps are ~4 mm, along z), medium over the
  // rest of the hand (palm, thumb), coarse elsewhere.
  const Box3d& hb = sdf.hand_bounds;
  const Box3d& fb = sdf.finger_bounds;
  const double c = o.coarse_spacing, f = o.fine_spacing, m = std::min(2 * f, c);
  const std::vector<double> X =
      axis_samples(0.0, domain.hi.x(), c, {{hb.lo.x(), hb.hi.x(), m}, {fb.lo.x(), fb.hi.x(), f}});
  const std::vector<double> Y = axis_samples(
      domain.lo.y(), domain.hi.y(), c, {{hb.lo.y(), hb.hi.y(), m}, {fb.lo.y(), fb.hi.y(), f}});
  // Across the fingers (z) the spacing only has to stay below the ~4 mm gaps; a finer z
  // would refine the whole body's sides, which share this z range.
  const double fz = std::min(o.finger_gap_spacing, c), mz = std::min(1.5 * fz, c);
  const std::vector<double> Z = axis_samples(
      domain.lo.z(), domain.hi.z(), c, {{hb.lo.z(), hb.hi.z(), mz}, {fb.lo.z(), fb.hi.z(), fz}});
  const std::size_t nx = X.size(), ny = Y.size(), nz = Z.size();
  const std::size_t N = nx * ny * nz;
  st.grid_points = N;
  const auto id = [&](std::size_t i, std::size_t j, std::size_t k) {
    return i + nx * (j + ny * k);
  };
  const auto point = [&](std::size_t n) {
    return Vec3d(X[n % nx], Y[(n / nx) % ny], Z[n / (nx * ny)]);
  };

  // Blocks of B^3 cells; a block is active unless the distance bound excludes the surface.
  constexpr std::size_t B = 8;
  const std::size_t bx = (nx - 1 + B - 1) / B, by = (ny - 1 + B - 1) / B, bz = (nz - 1 + B - 1) / B;
  std::vector<char> active(bx * by * bz, 0);
#pragma omp parallel for schedule(dynamic, 4)
  for (std::ptrdiff_t bk = 0; bk < std::ptrdiff_t(bz); ++bk)
    for (std::size_t bj = 0; bj < by; ++bj)
      for (std::size_t bi = 0; bi < bx; ++bi) {
        const std::size_t k = std::size_t(bk);
        const Vec3d lo(X[bi * B], Y[bj * B], Z[k * B]);
        const Vec3d hi(X[std::min((bi + 1) * B, nx - 1)], Y[std::min((bj + 1) * B, ny - 1)],
                       Z[std::min((k + 1) * B, nz - 1)]);
        const double v = sdf.eval(0.5 * (lo + hi));
        active[bi + bx * (bj + by * k)] = std::abs(v) <= 0.5 * (hi - lo).norm() * 1.05 + 1e-3;
      }
  std::vector<char> need(N, 0);
  for (std::size_t k = 0; k < bz; ++k)
    for (std::size_t j = 0; j < by; ++j)
      for (std::size_t i = 0; i < bx; ++i) {
        if (!active[i + bx * (j + by * k)]) continue;
        for (std::size_t kk = k * B; kk <= std::min((k + 1) * B, nz - 1); ++kk)
          for (std::size_t jj = j * B; jj <= std::min((j + 1) * B, ny - 1); ++jj)
            for (std::size_t ii = i * B; ii <= std::min((i + 1) * B, nx - 1); ++ii)
              need[id(ii, jj, kk)] = 1;
      }
  std::vector<float> val(N, 1.0f);
  std::size_t evaluated = 0;
#pragma omp parallel for schedule(dynamic, 4096) reduction(+ : evaluated)
  for (std::ptrdiff_t n = 0; n < std::ptrdiff_t(N); ++n) {
    if (!need[std::size_t(n)]) continue;
    float v = float(sdf.eval(point(std::size_t(n))));
    // No sample on the surface: a flat part on a grid plane would otherwise give vertices
    // closer together than float resolution.
    if (std::abs(v) < 1e-5f) v = 1e-5f;
    val[std::size_t(n)] = v;
    ++evaluated;
  }
  st.evaluated_points = evaluated;

  HalfMesh out;
  std::unordered_map<std::uint64_t, std::uint32_t> edge_vertex;
  edge_vertex.reserve(1 << 20);
  const auto vertex_on = [&](std::size_t a, std::size_t b) {
    if (a > b) std::swap(a, b);
    const std::uint64_t key = std::uint64_t(a) * std::uint64_t(N) + b;
    auto [it, inserted] = edge_vertex.try_emplace(key, std::uint32_t(out.vertices.size()));
    if (inserted) {
      const double va = val[a], vb = val[b];
      const double t = va / (va - vb);
      const Vec3d pa = point(a), pb = point(b);
      out.vertices.push_back(pa + t * (pb - pa));
    }
    return it->second;
  };
  const auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c2) {
    out.faces.push_back({a, b, c2});
  };
  // Kuhn decomposition: tet (0, e_a, e_a + e_b, 7) per permutation, made positively oriented.
  constexpr int kPerm[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
  int tets[6][4];
  for (int t = 0; t < 6; ++t) {
    const int a = 1 << kPerm[t][0], ab = a | (1 << kPerm[t][1]);
    if (t < 3)
      tets[t][0] = 0, tets[t][1] = a, tets[t][2] = ab, tets[t][3] = 7;
    else
      tets[t][0] = 0, tets[t][1] = a, tets[t][2] = 7, tets[t][3] = ab;
  }
  // Even permutations of (0, 1, 2, 3): (i, j, k, l) with the same orientation.
  const auto even = [](int i, int& j, int& k, int& l) {
    static constexpr int kEven[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    j = kEven[i][0], k = kEven[i][1], l = kEven[i][2];
  };
  for (std::size_t k = 0; k + 1 < nz; ++k)
    for (std::size_t j = 0; j + 1 < ny; ++j)
      for (std::size_t i = 0; i + 1 < nx; ++i) {
        if (!active[i / B + bx * (j / B + by * (k / B))]) continue;
        std::size_t corner[8];
        int inside = 0;
        for (int q = 0; q < 8; ++q) {
          corner[q] = id(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1));
          inside += val[corner[q]] < 0;
        }
        if (inside == 0 || inside == 8) continue;
        for (const auto& t : tets) {
          std::size_t v[4];
          int mask = 0, nin = 0;
          for (int q = 0; q < 4; ++q) {
            v[q] = corner[t[q]];
            if (val[v[q]] < 0) mask |= 1 << q, ++nin;
          }
          if (nin == 0 || nin == 4) continue;
          if (nin == 1 || nin == 3) {
            // The lone vertex i; (i, j, k, l) even. Normal away from inside.
            int lone = 0;
            for (int q = 0; q < 4; ++q)
              if (((mask >> q) & 1) == (nin == 1 ? 1 : 0)) lone = q;
            int a, bq, cq;
            even(lone, a, bq, cq);
            const std::uint32_t ea = vertex_on(v[lone], v[a]), eb = vertex_on(v[lone], v[bq]),
                                ec = vertex_on(v[lone], v[cq]);
            if (nin == 1)
              tri(ea, eb, ec);
            else
              tri(ea, ec, eb);
          } else {
            // Two inside (i1, i2), two outside (o1, o2) with (i1, i2, o1, o2) even.
            int in[2], outv[2], ni = 0, no = 0;
            for (int q = 0; q < 4; ++q) ((mask >> q) & 1 ? in[ni++] : outv[no++]) = q;
            int a, bq, cq;
            even(in[0], a, bq, cq);
            // Rotate (a, bq, cq) so that a == in[1]; then (in0, in1, bq, cq) is even.
            while (a != in[1]) {
              const int tmp = a;
              a = bq, bq = cq, cq = tmp;
            }
            const int o1 = bq, o2 = cq;
            const std::uint32_t A = vertex_on(v[in[0]], v[o1]), Bv = vertex_on(v[in[0]], v[o2]),
                                C = vertex_on(v[in[1]], v[o2]), D = vertex_on(v[in[1]], v[o1]);
            const double dac = (out.vertices[A] - out.vertices[C]).squaredNorm();
            const double dbd = (out.vertices[Bv] - out.vertices[D]).squaredNorm();
            if (dac <= dbd) {
              tri(A, Bv, C);
              tri(A, C, D);
            } else {
              tri(A, Bv, D);
              tri(Bv, C, D);
            }
          }
        }
      }
  st.raw_vertices = out.vertices.size();
  st.raw_faces = out.faces.size();
  return out;
}

// ---------------------------------------------------------------------------------------
// Simplification of the half mesh; its border lies on the plane x = 0 and stays there.

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using SMesh = CGAL::Surface_mesh<Point3>;
using VIdx = SMesh::Vertex_index;
namespace SMS = CGAL::Surface_mesh_simplification;

struct ScaledLengthCost {
  SMesh::Property_map<VIdx, double> scale;
  template <class Profile, class OptPoint>
  boost::optional<typename Profile::FT> operator()(const Profile& p,
                                                   const OptPoint& placement) const {
    if (!placement) return boost::none;
    return CGAL::squared_distance(p.p0(), p.p1()) / (scale[p.v0()] * scale[p.v1()]);
  }
};

/// Midpoint placement, except that vertices on the border (the x = 0 seam) stay where they
/// are; rejects collapses that would join two seam vertices by an interior edge or turn a
/// face by more than ~50 degrees.
struct SeamPlacement {
  double min_cos = 0.64;
  template <class Profile>
  boost::optional<typename Profile::Point> operator()(const Profile& prof) const {
    const SMesh& m = prof.surface_mesh();
    const VIdx v0 = prof.v0(), v1 = prof.v1();
    const bool b0 = m.is_border(v0), b1 = m.is_border(v1);
    Point3 q;
    if (b0 || b1) {
      if (b0 && b1 && !m.is_border(m.edge(prof.v0_v1()))) return boost::none;
      // Every seam neighbour must stay joined by a seam edge.
      for (const VIdx c : {v0, v1})
        for (auto h : CGAL::halfedges_around_target(m.halfedge(c), m)) {
          const VIdx w = m.source(h);
          if (w == v0 || w == v1 || !m.is_border(w)) continue;
          const auto e0 = m.halfedge(v0, w), e1 = m.halfedge(v1, w);
          const bool seam = (e0 != SMesh::null_halfedge() && m.is_border(m.edge(e0))) ||
                            (e1 != SMesh::null_halfedge() && m.is_border(m.edge(e1)));
          if (!seam) return boost::none;
        }
      q = b0 && b1 ? CGAL::midpoint(prof.p0(), prof.p1()) : (b0 ? prof.p0() : prof.p1());
    } else {
      q = CGAL::midpoint(prof.p0(), prof.p1());
    }
    const auto& vpm = prof.vertex_point_map();
    const auto& tris = prof.triangles();
    auto it = tris.begin();
    if (prof.left_face_exists()) ++it;
    if (prof.right_face_exists()) ++it;
    for (; it != tris.end(); ++it) {
      const Point3& a = get(vpm, it->v0);
      const Point3& b = get(vpm, it->v1);  // the vertex that moves
      const Point3& c = get(vpm, it->v2);
      const auto n1 = CGAL::cross_product(b - a, c - a);
      const auto n2 = CGAL::cross_product(q - a, c - a);
      const double l1 = std::sqrt(n1.squared_length()), l2 = std::sqrt(n2.squared_length());
      if (l2 <= 1e-14 || n1 * n2 < min_cos * l1 * l2) return boost::none;
    }
    return q;
  }
};

HalfMesh simplify(const HalfMesh& in, const BodySdf& sdf, const SkinOptions& o, double min_cos) {
  SMesh m;
  std::vector<VIdx> vid;
  vid.reserve(in.vertices.size());
  for (const Vec3d& p : in.vertices) vid.push_back(m.add_vertex(Point3(p.x(), p.y(), p.z())));
  for (const Face& f : in.faces) {
    const auto fi = m.add_face(vid[f[0]], vid[f[1]], vid[f[2]]);
    MOGRAS_CHECK(fi != SMesh::null_face(),
                 "skin: marching tetrahedra produced a non-manifold face");
  }
  auto scale = m.add_property_map<VIdx, double>("v:scale", 1.0).first;
  const int nv = int(in.vertices.size());
  std::vector<double> sc(std::size_t(nv), 1.0);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < nv; ++i)
    sc[std::size_t(i)] =
        std::pow(std::max(sdf.local_radius(in.vertices[std::size_t(i)]), 1e-3), o.detail_exponent);
  for (int i = 0; i < nv; ++i) scale[vid[std::size_t(i)]] = sc[std::size_t(i)];

  // Full mesh V = 2 V_half - V_seam, E = 3 V - 6; the half has about half the edges.
  std::size_t seam = 0;
  for (const VIdx v : m.vertices()) seam += m.is_border(v);
  const std::size_t half_v = (std::size_t(std::max(o.target_vertices, 100)) + seam) / 2;
  SMS::Count_stop_predicate<SMesh> stop(3 * half_v);
  SMS::edge_collapse(
      m, stop,
      CGAL::parameters::get_cost(ScaledLengthCost{scale}).get_placement(SeamPlacement{min_cos}));
  m.collect_garbage();
  HalfMesh out;
  std::vector<std::uint32_t> map(m.num_vertices());
  for (const VIdx v : m.vertices()) {
    const Point3& p = m.point(v);
    map[v.idx()] = std::uint32_t(out.vertices.size());
    out.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  for (const auto f : m.faces()) {
    Face face{};
    int k = 0;
    for (const VIdx v : CGAL::vertices_around_face(m.halfedge(f), m))
      face[std::size_t(k++)] = map[v.idx()];
    out.faces.push_back(face);
  }
  return out;
}

/// The closed mesh: the half, and its mirror image x -> -x sharing the seam (x == 0) vertices.
geometry::TriMesh mirror_half(const HalfMesh& half) {
  geometry::TriMesh mesh;
  const std::size_t n = half.vertices.size();
  std::vector<std::uint32_t> mirror(n);
  for (std::size_t i = 0; i < n; ++i) mesh.vertices.push_back(half.vertices[i].cast<float>());
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d& p = half.vertices[i];
    MOGRAS_CHECK(p.x() >= 0, "skin: half-mesh vertex at x = " << p.x());
    if (p.x() == 0) {
      mirror[i] = std::uint32_t(i);
    } else {
      mirror[i] = std::uint32_t(mesh.vertices.size());
      mesh.vertices.push_back(Vec3d(-p.x(), p.y(), p.z()).cast<float>());
    }
  }
  mesh.faces = half.faces;
  for (const Face& f : half.faces) mesh.faces.push_back({mirror[f[0]], mirror[f[2]], mirror[f[1]]});
  return mesh;
}

bool self_intersects(const geometry::TriMesh& mesh) {
  SMesh m;
  std::vector<VIdx> vid;
  for (const Vec3f& p : mesh.vertices) vid.push_back(m.add_vertex(Point3(p.x(), p.y(), p.z())));
  for (const Face& f : mesh.faces)
    MOGRAS_CHECK(m.add_face(vid[f[0]], vid[f[1]], vid[f[2]]) != SMesh::null_face(),
                 "skin: the mirrored mesh is not manifold");
  return CGAL::Polygon_mesh_processing::does_self_intersect(m);
}

}  // namespace

double skin_distance(const RestPose& rest, const RestShape& shape, const Vec3d& p) {
  return build_sdf(rest, shape).eval(p);
}

geometry::TriMesh make_skin(const RestPose& rest, const RestShape& shape, const SkinOptions& o,
                            SkinStats* stats) {
  MOGRAS_CHECK(o.coarse_spacing > 0 && o.fine_spacing > 0 && o.fine_spacing <= o.coarse_spacing,
               "skin: grid spacings must satisfy 0 < fine_spacing <= coarse_spacing");
  MOGRAS_CHECK(o.coarse_spacing <= 0.02,
               "skin: coarse_spacing " << o.coarse_spacing << " m is too coarse (at most 0.02)");
  MOGRAS_CHECK(o.target_vertices >= 1000, "skin: target_vertices must be at least 1000");
  MOGRAS_CHECK(o.finger_gap_spacing > 0 && o.finger_gap_spacing < 0.004,
               "skin: finger_gap_spacing "
                   << o.finger_gap_spacing
                   << " m must be positive and below the ~4 mm finger gaps");
  MOGRAS_CHECK(o.detail_exponent >= 0 && o.detail_exponent <= 2,
               "skin: detail_exponent " << o.detail_exponent << " is outside [0, 2]");
  const auto t0 = std::chrono::steady_clock::now();
  SkinStats st;
  const BodySdf sdf = build_sdf(rest, shape);
  Box3d dom;
  for (const auto& c : sdf.torso) c.extend(dom);
  for (const Group* g : {&sdf.head, &sdf.arm, &sdf.hand_palm, &sdf.fingers, &sdf.leg}) {
    dom.extend(g->bounds.lo);
    dom.extend(g->bounds.hi);
  }
  dom.lo.y() = rest.floor_y - 0.5 * o.coarse_spacing;  // the sole lies mid-cell
  dom.hi += Vec3d::Constant(2 * o.coarse_spacing);
  dom.lo.z() -= 2 * o.coarse_spacing;
  const HalfMesh raw = march(sdf, dom, o, st);
  const auto t1 = std::chrono::steady_clock::now();
  st.march_seconds = std::chrono::duration<double>(t1 - t0).count();
  // Edge collapse is local: verify the whole mirrored mesh and, in the rare case that a
  // collapse crossed a narrow gap, redo it with a tighter bound on the normal change.
  geometry::TriMesh mesh;
  for (int attempt = 0;; ++attempt) {
    const HalfMesh half = simplify(raw, sdf, o, attempt == 0 ? 0.64 : 0.85);
    mesh = mirror_half(half);
    if (!self_intersects(mesh)) break;
    st.retries = attempt + 1;
    MOGRAS_CHECK(attempt < 1,
                 "skin: the simplified mesh self-intersects (try other grid spacings)");
  }
  st.simplify_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = st;
  return mesh;
}

}  // namespace mogras::body

namespace mogras::body {

namespace {

double segment_distance(const Vec3d& p, const Vec3d& a, const Vec3d& b, Vec3d* closest = nullptr) {
  const Vec3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  const Vec3d c = a + t * ab;
  if (closest) *closest = c;
  return (p - c).norm();
}

/// Keeps the `k` largest entries of a non-negative row and rescales it to sum to one. Ties
/// at the cut are dropped together (never broken by joint index), so mirror-image vertices
/// keep mirror-image weights.
void keep_top(Eigen::Ref<Eigen::RowVectorXd> w, int k) {
  std::vector<double> u(w.data(), w.data() + w.size());
  std::sort(u.begin(), u.end(), std::greater<>());
  if (std::size_t(k) < u.size() && u[std::size_t(k)] > 0) {
    const double cut = u[std::size_t(k)] * (1 + 1e-9);
    if (u[0] > cut)
      for (Eigen::Index j = 0; j < w.size(); ++j)
        if (w[j] <= cut) w[j] = 0.0;
  }
  const double sum = w.sum();
  MOGRAS_CHECK(sum > 0, "skin weights: a vertex has no influence");
  w /= sum;
}

/// Edges between every two joints of the kinematic tree.
std::array<std::array<int, kNumJoints>, kNumJoints> tree_distances() {
  const auto& parent = joint_parents();
  std::array<std::array<int, kNumJoints>, kNumJoints> d{};
  for (int a = 0; a < kNumJoints; ++a) {
    // Depths of a's ancestors, then walk up from b to the first common one.
    std::array<int, kNumJoints> up;
    up.fill(-1);
    for (int j = a, k = 0; j >= 0; j = parent[std::size_t(j)], ++k) up[std::size_t(j)] = k;
    for (int b = 0; b < kNumJoints; ++b) {
      int j = b, k = 0;
      while (up[std::size_t(j)] < 0) j = parent[std::size_t(j)], ++k;
      d[std::size_t(a)][std::size_t(b)] = k + up[std::size_t(j)];
    }
  }
  return d;
}

/// Euclidean projection onto the probability simplex.
void project_simplex(Eigen::VectorXd& w) {
  std::vector<double> u(w.data(), w.data() + w.size());
  std::sort(u.begin(), u.end(), std::greater<>());
  double cum = 0, theta = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    cum += u[i];
    const double t = (cum - 1.0) / double(i + 1);
    if (u[i] - t > 0) theta = t;
  }
  w = (w.array() - theta).cwiseMax(0.0);
}

}  // namespace

double Bone::distance(const Vec3d& p, Vec3d* closest) const {
  Vec3d c1, c2;
  const double d1 = segment_distance(p, a, b, &c1);
  const double d2 =
      has_c ? segment_distance(p, a, c, &c2) : std::numeric_limits<double>::infinity();
  if (closest) *closest = d2 < d1 ? c2 : c1;
  return std::min(d1, d2);
}

std::array<Bone, kNumJoints> rest_bones(const RestPose& rest) {
  const auto& J = rest.joints;
  const auto& par = joint_parents();
  std::array<Bone, kNumJoints> bones;
  for (int j = 0; j < kNumJoints; ++j) {
    bones[std::size_t(j)].a = bones[std::size_t(j)].b = bones[std::size_t(j)].c = J[std::size_t(j)];
  }
  // Main child: the unique child, or the one named here.
  std::array<int, kNumJoints> child;
  child.fill(-1);
  for (int j = 1; j < kNumJoints; ++j) {
    int& c = child[std::size_t(par[std::size_t(j)])];
    if (c < 0) c = j;
  }
  child[kPelvis] = kSpine1;
  child[kSpine3] = kNeck;
  child[kLeftWrist] = finger_joint(Side::left, Finger::middle, 0);
  child[kRightWrist] = finger_joint(Side::right, Finger::middle, 0);
  for (int j = 0; j < kNumJoints; ++j)
    if (child[std::size_t(j)] >= 0) bones[std::size_t(j)].b = J[std::size_t(child[std::size_t(j)])];
  bones[kHead].b = rest.head_top;
  for (int s = 0; s < 2; ++s) {
    const Side side = Side(s);
    bones[std::size_t(s == 0 ? kLeftFoot : kRightFoot)].b = rest.toe_tips[std::size_t(s)];
    Bone& ankle = bones[std::size_t(s == 0 ? kLeftAnkle : kRightAnkle)];
    const Vec3d heel = rest.heels[std::size_t(s)];
    ankle.c = Vec3d(heel.x(), 0.5 * (heel.y() + ankle.a.y()), 0.5 * (heel.z() + ankle.a.z()));
    ankle.has_c = true;
    for (int f = 0; f < 5; ++f)
      bones[std::size_t(finger_joint(side, Finger(f), 2))].b =
          rest.fingertips[std::size_t(s)][std::size_t(f)];
  }
  for (int j : {int(kJaw), int(kLeftEye), int(kRightEye)}) bones[std::size_t(j)].weighted = false;
  return bones;
}

RowMatXd skinning_weights(const geometry::TriMesh& mesh, const RestPose& rest,
                          const SkinWeightOptions& o) {
  MOGRAS_CHECK(o.falloff > 0 && o.max_influences >= 1 && o.smoothing_iterations >= 0,
               "skin weights: falloff must be positive, max_influences at least 1");
  MOGRAS_CHECK(0 <= o.sole_rigid_low && o.sole_rigid_low < o.sole_rigid_high,
               "skin weights: need 0 <= sole_rigid_low < sole_rigid_high");
  MOGRAS_CHECK(o.max_tree_distance >= -1, "skin weights: max_tree_distance must be >= -1");
  const auto bones = rest_bones(rest);
  const int V = int(mesh.num_vertices());
  RowMatXd w = RowMatXd::Zero(V, kNumJoints);
#pragma omp parallel for schedule(static)
  for (int v = 0; v < V; ++v) {
    const Vec3d p = mesh.vertices[std::size_t(v)].cast<double>();
    std::array<double, kNumJoints> d;
    double dmin = std::numeric_limits<double>::infinity();
    for (int j = 0; j < kNumJoints; ++j) {
      const Bone& b = bones[std::size_t(j)];
      d[std::size_t(j)] = b.weighted ? b.distance(p) : std::numeric_limits<double>::infinity();
      dmin = std::min(dmin, d[std::size_t(j)]);
    }
    const double sigma = o.falloff * std::max(dmin, 0.003);
    for (int j = 0; j < kNumJoints; ++j)
      if (bones[std::size_t(j)].weighted) w(v, j) = std::exp(-(d[std::size_t(j)] - dmin) / sigma);
    keep_top(w.row(v), o.max_influences);
  }
  // Smoothing over the mesh's vertex neighbours.
  std::vector<std::vector<std::uint32_t>> nbr(static_cast<std::size_t>(V));
  for (const Face& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      nbr[f[std::size_t(k)]].push_back(f[std::size_t((k + 1) % 3)]);
      nbr[f[std::size_t((k + 1) % 3)]].push_back(f[std::size_t(k)]);
    }
  for (int it = 0; it < o.smoothing_iterations; ++it) {
    RowMatXd next(V, kNumJoints);
#pragma omp parallel for schedule(static)
    for (int v = 0; v < V; ++v) {
      Eigen::RowVectorXd acc = Eigen::RowVectorXd::Zero(kNumJoints);
      for (const std::uint32_t u : nbr[std::size_t(v)]) acc += w.row(u);
      const double n = double(nbr[std::size_t(v)].size());
      next.row(v) =
          n > 0 ? Eigen::RowVectorXd(0.5 * w.row(v) + 0.5 * acc / n) : Eigen::RowVectorXd(w.row(v));
    }
    w.swap(next);
  }
  const auto hops = tree_distances();
#pragma omp parallel for schedule(static)
  for (int v = 0; v < V; ++v) {
    keep_top(w.row(v), o.max_influences);
    if (o.max_tree_distance < 0) continue;
    Eigen::Index top = 0;
    w.row(v).maxCoeff(&top);
    for (int j = 0; j < kNumJoints; ++j)
      if (hops[std::size_t(top)][std::size_t(j)] > o.max_tree_distance) w(v, j) = 0.0;
    w.row(v) /= w.row(v).sum();
  }
  // Rigid soles: move the knee weight of low foot vertices to the foot's own joints.
  for (int s = 0; s < 2; ++s) {
    const int knee = s == 0 ? kLeftKnee : kRightKnee, ankle = s == 0 ? kLeftAnkle : kRightAnkle,
              foot = s == 0 ? kLeftFoot : kRightFoot;
    const double ankle_h = rest.joints[std::size_t(ankle)].y() - rest.floor_y;
    for (int v = 0; v < V; ++v) {
      if (w(v, knee) <= 0 || w(v, ankle) + w(v, foot) <= 0) continue;
      const double h = (double(mesh.vertices[std::size_t(v)].y()) - rest.floor_y) / ankle_h;
      const double keep =
          std::clamp((h - o.sole_rigid_low) / (o.sole_rigid_high - o.sole_rigid_low), 0.0, 1.0);
      const double moved = (1.0 - keep) * w(v, knee);
      w(v, knee) -= moved;
      w(v, w(v, ankle) > 0 ? ankle : foot) += moved;
    }
  }
  return w;
}

SparseRowMatd joint_regressor(const geometry::TriMesh& mesh, std::span<const Vec3d> joints) {
  const int V = int(mesh.num_vertices());
  MOGRAS_CHECK(V >= 26, "joint regressor: the mesh has only " << V << " vertices");
  std::vector<Vec3d> dirs;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int c = -1; c <= 1; ++c)
        if (a || b || c) dirs.push_back(Vec3d(a, b, c).normalized());
  const double cos_cone = std::cos(radians(30.0));
  const int J = int(joints.size());
  std::vector<std::vector<Eigen::Triplet<double>>> rows(static_cast<std::size_t>(J));
  std::vector<double> residual(static_cast<std::size_t>(J), 0.0);
#pragma omp parallel for schedule(dynamic, 1)
  for (int j = 0; j < J; ++j) {
    const Vec3d q = joints[std::size_t(j)];
    // The nearest vertex within 30 degrees of each direction.
    std::vector<int> best(dirs.size(), -1);
    std::vector<double> best_d(dirs.size(), std::numeric_limits<double>::infinity());
    for (int v = 0; v < V; ++v) {
      const Vec3d e = mesh.vertices[std::size_t(v)].cast<double>() - q;
      const double n = e.norm();
      if (n <= 0) continue;
      for (std::size_t k = 0; k < dirs.size(); ++k)
        if (n < best_d[k] && e.dot(dirs[k]) >= cos_cone * n) best_d[k] = n, best[k] = v;
    }
    std::vector<int> cand;
    for (int v : best)
      if (v >= 0 && std::find(cand.begin(), cand.end(), v) == cand.end()) cand.push_back(v);
    // min |A w|^2 on the simplex, A = vertices - joint (FISTA with simplex projection).
    const int n = int(cand.size());
    Eigen::MatrixXd A(3, n);
    for (int i = 0; i < n; ++i)
      A.col(i) = mesh.vertices[std::size_t(cand[std::size_t(i)])].cast<double>() - q;
    const Eigen::MatrixXd G = A.transpose() * A;
    const double L = 2.0 * G.diagonal().sum();
    Eigen::VectorXd w = Eigen::VectorXd::Constant(n, 1.0 / n), y = w, prev = w;
    double t = 1;
    for (int it = 0; it < 20000; ++it) {
      Eigen::VectorXd next = y - (2.0 / L) * (G * y);
      project_simplex(next);
      const double tn = 0.5 * (1 + std::sqrt(1 + 4 * t * t));
      y = next + ((t - 1) / tn) * (next - w);
      w = next;
      t = tn;
      if ((it & 255) == 255 && (A * w).norm() < 1e-6) break;
    }
    for (int i = 0; i < n; ++i)
      if (w[i] < 1e-6) w[i] = 0;
    w /= w.sum();
    residual[std::size_t(j)] = (A * w).norm();
    for (int i = 0; i < n; ++i)
      if (w[i] > 0) rows[std::size_t(j)].emplace_back(j, cand[std::size_t(i)], w[i]);
  }
  for (int j = 0; j < J; ++j)
    MOGRAS_CHECK(residual[std::size_t(j)] < 1e-4, "joint regressor: joint "
                                                      << j << " is reproduced only to "
                                                      << residual[std::size_t(j)]
                                                      << " m (is it inside the mesh?)");
  std::vector<Eigen::Triplet<double>> all;
  for (const auto& r : rows) all.insert(all.end(), r.begin(), r.end());
  SparseRowMatd R(J, V);
  R.setFromTriplets(all.begin(), all.end());
  return R;
}

BodyModel make_builtin_body(const BuiltinBodyOptions& o) {
  const RestPose rest = rest_pose(o.shape);
  const geometry::TriMesh mesh = make_skin(rest, o.shape, o.skin);
  BodyModel m;
  m.source = "<built-in body>";
  const int V = int(mesh.num_vertices());
  m.v_template.resize(V, 3);
  for (int v = 0; v < V; ++v)
    m.v_template.row(v) = mesh.vertices[std::size_t(v)].cast<double>().transpose();
  m.faces = mesh.faces;
  m.weights = skinning_weights(mesh, rest, o.weights);
  m.J_regressor = joint_regressor(mesh, rest.joints);
  const auto& par = joint_parents();
  m.parents.assign(par.begin(), par.end());

  // Shape directions: stature (uniform scaling about the pelvis, which is the origin) and
  // girth (away from the nearest point of the vertex's main bone, for trunk and limbs).
  const auto bones = rest_bones(rest);
  m.shapedirs = RowMatXd::Zero(3 * V, 2);
  const double per_stature = 0.075 / o.shape.stature;
  const double per_girth = 0.12 / o.shape.girth;
  for (int v = 0; v < V; ++v) {
    const Vec3d p = m.v_template.row(v).transpose();
    int main = 0;
    m.weights.row(v).maxCoeff(&main);
    const bool rigid = kLeftHandJoints.contains(main) || kRightHandJoints.contains(main) ||
                       main == kLeftWrist || main == kRightWrist || main == kHead ||
                       main == kLeftAnkle || main == kRightAnkle || main == kLeftFoot ||
                       main == kRightFoot;
    Vec3d c;
    bones[std::size_t(main)].distance(p, &c);
    for (int k = 0; k < 3; ++k) {
      m.shapedirs(3 * v + k, 0) = per_stature * p[k];
      m.shapedirs(3 * v + k, 1) = rigid ? 0.0 : per_girth * (p[k] - c[k]);
    }
  }
  // Limb proportions (betas 2 and 3 of shape_from_betas): each vertex follows the point of its
  // main bone nearest to it, d v / d beta = (1 - t) d a / d beta + t d b / d beta for the bone
  // segment [a, b] and the vertex's projection parameter t (continuous across joints, where
  // both bones end at the joint), with the bone rates from rest_pose by central differences.
  const auto add_rate = [&](auto member, double per_unit, int col) {
    const double h = 1e-3;
    RestShape lo = o.shape, hi = o.shape;
    lo.*member -= h;
    hi.*member += h;
    const auto bl = rest_bones(rest_pose(lo)), bh = rest_bones(rest_pose(hi));
    const double scale = per_unit / (2 * h);
    for (int v = 0; v < V; ++v) {
      const Vec3d p = m.v_template.row(v).transpose();
      int main = 0;
      m.weights.row(v).maxCoeff(&main);
      const Bone& bone = bones[std::size_t(main)];
      const Vec3d ab = bone.b - bone.a;
      const double t = ab.squaredNorm() > 0
                           ? std::clamp((p - bone.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0)
                           : 0.0;
      const Vec3d da = (bh[std::size_t(main)].a - bl[std::size_t(main)].a) * scale;
      const Vec3d db = (bh[std::size_t(main)].b - bl[std::size_t(main)].b) * scale;
      const Vec3d d = (1 - t) * da + t * db;
      for (int k = 0; k < 3; ++k) m.shapedirs(3 * v + k, col) = d[k];
    }
  };
  m.shapedirs.conservativeResize(3 * V, 4);
  add_rate(&RestShape::limb_ratio, 0.03, 2);
  add_rate(&RestShape::arm_span_ratio, 0.02, 3);
  m.num_shape_space = 4;
  finalize(m);
  return m;
}

}  // namespace mogras::body
