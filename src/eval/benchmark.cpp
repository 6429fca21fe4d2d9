#include "mogras/eval/benchmark.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/eval/frame_contacts.hpp"
#include "mogras/eval/object_distances.hpp"

namespace mogras::eval {

std::string failed_limit_names(std::uint32_t failed) {
  static const char* names[] = {"scene", "floor", "feet_height", "hand_contact", "hand_depth"};
  std::string s;
  for (int b = 0; b < 5; ++b)
    if (failed & (1u << b)) {
      if (!s.empty()) s += '+';
      s += names[b];
    }
  return s;
}

void validate(const BenchmarkOptions& o) {
  OptionCheck check("evaluate");
  check.in_closed("contact_distance", o.contact_distance, 0.0, 0.2, "m");
  check.in_closed("object_contact_band", o.object_contact_band, 0.0, 0.2, "m");
  check.in_closed("floor_contact_band", o.floor_contact_band, 0.0, 0.2, "m");
  const auto& l = o.limits;
  check.in_closed("max_scene_penetration", l.max_scene_penetration, 0.0, 1.0);
  check.in_closed("max_floor_penetration", l.max_floor_penetration, 0.0, 1.0);
  check.non_negative("max_floor_depth", l.max_floor_depth, "m");
  check.non_negative("max_feet_height", l.max_feet_height, "m");
  check.require(l.min_fingertips >= 0 && l.min_fingertips <= 5, "min_fingertips", l.min_fingertips,
                "0 .. 5");
  check.non_negative("max_hand_depth", l.max_hand_depth, "m");
}

namespace {

struct DistanceBounds {
  double lo = 0.0, hi = 0.0;
};

/// Where q lies in the grid's cells (DistanceField::value's arithmetic): the lowest corner's
/// index and the cell coordinates t, or not in the box of the centres.
struct CellLocation {
  bool in_cells = false;
  std::size_t index = 0;  ///< of the lowest corner (DistanceField::at's layout, x fastest)
  double t[3] = {0, 0, 0};

  CellLocation() = default;
  CellLocation(const geometry::DistanceField& sdf, const Vec3d& q) {
    const double inv_h = 1.0 / sdf.voxel_size();
    const auto& d = sdf.dims();
    std::size_t i0[3];
    for (int a = 0; a < 3; ++a) {
      const int n = d[static_cast<std::size_t>(a)];
      const double u = (q[a] - sdf.origin()[a]) * inv_h - 0.5;
      if (!(n >= 2 && u >= 0.0 && u <= double(n - 1))) return;
      const int i = std::min(static_cast<int>(u), n - 2);
      i0[a] = static_cast<std::size_t>(i);
      t[a] = u - double(i);
    }
    const auto nx = static_cast<std::size_t>(d[0]), nxy = nx * static_cast<std::size_t>(d[1]);
    index = i0[0] + nx * i0[1] + nxy * i0[2];
    in_cells = true;
  }
};

/// A vertex in the object's frame and where it lies in the grid's cells.
struct NearVertex {
  Vec3d q = Vec3d::Zero();
  CellLocation at;
};

/// The object's distance grid at one point q: the grid's value (DistanceField::value, the same
/// arithmetic) and, on demand, bounds on the true signed distance from the 8 centre values
/// around q. label_margin's assumptions: centre values exact or at most 2.5 % farther than the
/// true distance, with the true sign, and the true distance 1-Lipschitz. So the true value at
/// centre c_i with value v_i lies in [v_i / 1.025, v_i] (v_i >= 0; mirrored below 0), and at q
/// within |q - c_i| of that interval: the tightest over the 8 corners. Outside the box of the
/// centres (the grid's value is an extrapolation there) there are no bounds.
class GridSample {
 public:
  /// `at`: q's location in the cells (CellLocation(sdf, q)).
  GridSample(const geometry::DistanceField& sdf, const Vec3d& q, const CellLocation& at)
      : h_(sdf.voxel_size()) {
    if (!at.in_cells) {
      g_ = sdf.value(q);
      return;
    }
    in_cells_ = true;
    for (int a = 0; a < 3; ++a) t_[a] = at.t[a];
    const auto& d = sdf.dims();
    const auto nx = static_cast<std::size_t>(d[0]), nxy = nx * static_cast<std::size_t>(d[1]);
    const float* v = sdf.values().data() + at.index;
    for (int c = 0; c < 8; ++c)
      v_[c] = v[static_cast<std::size_t>(c & 1) + (c & 2 ? nx : 0) + (c & 4 ? nxy : 0)];
    const double tx = t_[0], ty = t_[1], tz = t_[2];
    const double c00 = v_[0] + tx * (v_[1] - v_[0]), c10 = v_[2] + tx * (v_[3] - v_[2]);
    const double c01 = v_[4] + tx * (v_[5] - v_[4]), c11 = v_[6] + tx * (v_[7] - v_[6]);
    const double c0 = c00 + ty * (c10 - c00), c1 = c01 + ty * (c11 - c01);
    g_ = c0 + tz * (c1 - c0);
  }
  double value() const { return g_; }
  /// The interpolant's gradient times the voxel size (a direction; zero outside the cells).
  Vec3d scaled_gradient() const {
    if (!in_cells_) return Vec3d::Zero();
    const double tx = t_[0], ty = t_[1], tz = t_[2];
    const double* v = v_;
    const double x00 = v[1] - v[0], x10 = v[3] - v[2], x01 = v[5] - v[4], x11 = v[7] - v[6];
    const double y00 = v[2] - v[0], y10 = v[3] - v[1], y01 = v[6] - v[4], y11 = v[7] - v[5];
    const double z00 = v[4] - v[0], z10 = v[5] - v[1], z01 = v[6] - v[2], z11 = v[7] - v[3];
    return Vec3d(
        (x00 + ty * (x10 - x00)) + tz * ((x01 + ty * (x11 - x01)) - (x00 + ty * (x10 - x00))),
        (y00 + tx * (y10 - y00)) + tz * ((y01 + tx * (y11 - y01)) - (y00 + tx * (y10 - y00))),
        (z00 + tx * (z10 - z00)) + ty * ((z01 + tx * (z11 - z01)) - (z00 + tx * (z10 - z00))));
  }
  /// False outside the box of the centres, or for inconsistent values (a wrong sign).
  bool bounds(DistanceBounds& b) const {
    if (!in_cells_) return false;
    b = {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    for (int c = 0; c < 8; ++c) {
      const double dx = double(c & 1) - t_[0], dy = double((c >> 1) & 1) - t_[1],
                   dz = double((c >> 2) & 1) - t_[2];
      const double r = h_ * std::sqrt(dx * dx + dy * dy + dz * dz);
      const double v = v_[c];
      const double vlo = v >= 0 ? v / 1.025 : v, vhi = v >= 0 ? v : v / 1.025;
      b.lo = std::max(b.lo, vlo - r);
      b.hi = std::min(b.hi, vhi + r);
    }
    b.lo -= 1e-9;  // the rounding of r
    b.hi += 1e-9;
    return b.lo <= b.hi;
  }

 private:
  double h_, g_ = 0.0, t_[3] = {0, 0, 0};
  double v_[8] = {};
  bool in_cells_ = false;
};

/// score_sample's buffers, one set per thread, kept from call to call.
struct ScoreScratch {
  std::vector<Vec3f> points;
  std::vector<std::uint32_t> near_object, contact, pending;
  std::vector<NearVertex> pending_at;  // pending's q and cell locations
  std::vector<std::uint8_t> role;
  std::vector<double> phi;
};

ScoreScratch& score_scratch() {
  thread_local ScoreScratch scratch;
  return scratch;
}

}  // namespace

SampleScore score_sample(const body::RowMatX3d& vertices, const body::VertexGroups& groups,
                         const PlacedObject& object, const ScenePenetrationField* field,
                         const geometry::HeightMap* floor_surface, const SampleTruth& truth,
                         const BenchmarkOptions& options, const ObjectDistances* distances) {
  constexpr int right = static_cast<int>(body::Side::right);
  const std::size_t n = static_cast<std::size_t>(vertices.rows());
  const double* xyz = vertices.data();  // row-major: x, y, z of each vertex in turn
  MOGRAS_CHECK(object.sdf != nullptr && !object.sdf->empty(),
               "score_sample: no object distance field");
  const geometry::DistanceField& sdf = *object.sdf;
  MOGRAS_CHECK(distances == nullptr || &distances->sdf() == object.sdf,
               "score_sample: the object distances were built for another distance grid");
  const geometry::RayCaster* object_mesh = distances ? &distances->mesh() : nullptr;
  const double band = options.object_contact_band, touch = options.contact_distance;
  const Vec3d box_lo = sdf.origin() - Vec3d::Constant(band);
  const Vec3d box_hi = sdf.origin() +
                       sdf.voxel_size() * Vec3d(sdf.dims()[0], sdf.dims()[1], sdf.dims()[2]) +
                       Vec3d::Constant(band);
  // One pass over the vertices: finite, in float for the scene, and culled by a ball around
  // the object's grid box grown by the band (in the world frame, before any transform).
  const Vec3d centre = object.rotation * (0.5 * (box_lo + box_hi)) + object.translation;
  const double reach2 = (0.5 * (box_hi - box_lo)).squaredNorm() * (1.0 + 1e-9);
  ScoreScratch& scratch = score_scratch();
  // (The float vertices go through memory: GCC 12 drops the rounding of a double(float(x))
  // pair kept in registers.)
  std::vector<Vec3f>& points = scratch.points;
  points.resize(field != nullptr ? n : 0);
  std::vector<std::uint32_t>& near_object = scratch.near_object;
  near_object.resize(n);
  std::size_t near_count = 0;
  bool finite = true;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    finite &= std::abs(x) <= 1e300 && std::abs(y) <= 1e300 && std::abs(z) <= 1e300;
    if (field != nullptr) points[i] = Vec3f(float(x), float(y), float(z));
    const double dx = x - centre.x(), dy = y - centre.y(), dz = z - centre.z();
    // Without a branch: which vertices are near follows no pattern the predictor could learn.
    near_object[near_count] = static_cast<std::uint32_t>(i);
    near_count += dx * dx + dy * dy + dz * dz <= reach2 ? 1 : 0;
  }
  near_object.resize(near_count);
  MOGRAS_CHECK(finite, "score_sample: a body vertex is not finite");
  SampleScore s;
  if (field != nullptr)
    s.scene =
        field->measure(points,
                       groups.spatial.size() == n ? std::span<const std::uint32_t>(groups.spatial)
                                                  : std::span<const std::uint32_t>(),
                       body::VertexGroups::kSpatialChunk);
  else
    s.scene.vertices = n;

  // Floor: the plane figure over feet and lower legs, the local surface figures and the floor
  // contact labels, from one height look-up per vertex.
  const FloorFigures floor =
      floor_figures(vertices, groups, floor_surface, options.floor_contact_band);
  s.floor_penetration =
      floor.feet ? static_cast<double>(floor.plane_below) / static_cast<double>(floor.feet) : 0.0;
  const FloorSurfaceMetrics& fs = floor.surface;
  s.surface_penetration = fs.surface_penetration;
  s.surface_depth = fs.surface_depth;
  s.feet_height = fs.feet_surface_height;
  s.floating = std::max(0.0, std::min(fs.foot_surface_height[0], fs.foot_surface_height[1]));

  // Object distances: the grid value g decides every label it can, the exact distance
  // (object_mesh, else PlacedObject::exact) is computed only where it cannot (label_margin).
  const double m0 = label_margin(sdf, 0.0), m_touch = label_margin(sdf, touch),
               m_band = label_margin(sdf, band);
  const Vec3d centres_lo = sdf.origin() + Vec3d::Constant(0.5 * sdf.voxel_size());
  const Vec3d centres_hi =
      sdf.origin() + sdf.voxel_size() * (Vec3d(sdf.dims()[0], sdf.dims()[1], sdf.dims()[2]) -
                                         Vec3d::Constant(0.5));
  const Mat3d Rt = object.rotation.transpose();
  const auto local = [&](std::uint32_t i) {
    MOGRAS_CHECK(i < n, "score_sample: vertex group index out of range of the vertices");
    return Vec3d(Rt * (vertices.row(i).transpose() - object.translation));
  };
  // What each vertex's distance decides: every vertex its contact label (the band); right-hand
  // vertices also the inside test and the depths (near 0); fingertips and palm also touching.
  constexpr std::uint8_t kHand = 1, kTouch = 2;
  std::vector<std::uint8_t>& role = scratch.role;
  role.assign(n, 0);
  for (std::uint32_t i : groups.hand[right]) role[i < n ? i : 0] |= kHand;
  for (const auto& tip : groups.fingertips[right])
    for (std::uint32_t i : tip) role[i < n ? i : 0] |= kTouch;
  for (std::uint32_t i : groups.palm[right]) role[i < n ? i : 0] |= kTouch;
  // A label is decided when the grid value is farther than label_margin from its threshold
  // (cheap), else when the 8-corner bounds decide it (distance_bounds), else exactly.
  constexpr double eps = 1e-9;
  const auto decided = [&](const DistanceBounds& b, double t) {
    return b.hi < t - eps || b.lo > t + eps;
  };
  // The labels the grid's value g of a vertex leaves open (kOpen* bits), without branches:
  // which vertices it leaves open follows no pattern a branch predictor could learn.
  constexpr unsigned kOpenInside = 1, kOpenTouch = 2, kOpenBand = 4;
  const auto open_labels = [&](double g, std::uint8_t what) -> unsigned {
    return ((((what & kHand) != 0) & (g <= m0)) ? kOpenInside : 0u) |
           ((((what & kTouch) != 0) & (std::abs(g - touch) <= m_touch)) ? kOpenTouch : 0u) |
           (std::abs(g - band) <= m_band ? kOpenBand : 0u);
  };
  const bool exact_available = object_mesh != nullptr || object.exact != nullptr;
  const auto distance = [&](const NearVertex& v, std::uint8_t what) {
    const Vec3d& q = v.q;
    const GridSample grid(sdf, q, v.at);
    const double g = grid.value();
    const unsigned left = open_labels(g, what);
    if (left == 0 || !exact_available) return g;
    DistanceBounds b;
    bool undecided_touch = (left & kOpenTouch) != 0, undecided_band = (left & kOpenBand) != 0,
         outside = g > m0;
    if (grid.bounds(b)) {
      // Hand vertices that may be inside get their exact distance: their depths are figures.
      const bool undecided_inside = (what & kHand) && b.lo <= eps;
      undecided_touch = (what & kTouch) && !decided(b, touch);
      undecided_band = !decided(b, band);
      // The grid's value moved into the bounds (where the true value lies) agrees with every
      // label they decide; the interpolant itself need not.
      if (!(undecided_inside || undecided_touch || undecided_band))
        return std::clamp(g, b.lo, b.hi);
      outside = b.lo > eps;
    } else {
      b = {g - m0, g + m0};  // used only near the surface (|g| <= m0)
    }
    if (object_mesh == nullptr) return object.exact->signed_distance(q);
    if (outside) {
      // Outside for certain: only whether the surface lies within the threshold matters, so
      // the search stops there (the grid's value stands for a farther one; an exact distance
      // within the band decides the touch too).
      const double t = undecided_band ? band : touch;
      const double inner = std::clamp(g, b.lo, b.hi);
      // The support planes often prove the surface farther than t: the query's own answer.
      if (distances->lower_bound(q, grid.scaled_gradient()) > t + eps)
        return std::max(inner, std::nextafter(t, 1.0));
      if (!undecided_touch) {
        // Only the band's label is open: whether any face lies within it is enough (the
        // value stays the grid's, moved to the decided side).
        return object_mesh->any_within(q, t) ? std::min(inner, t)
                                             : std::max(inner, std::nextafter(t, 1.0));
      }
      const double d = object_mesh->closest_point(q, t).distance;
      return d <= t ? d : std::max(inner, std::nextafter(t, 1.0));
    }
    // The surface lies within max(|lo|, |hi|) of q: the search need not look farther.
    const double reach = std::max(std::abs(b.lo), std::abs(b.hi)) + 1e-6;
    geometry::ClosestPoint c = object_mesh->closest_point(q, reach);
    if (!std::isfinite(c.distance)) c = object_mesh->closest_point(q);
    // The side from the closest face's normal where it decides, else by ray parity.
    const int side = distances->side(q, c);
    const bool in = b.hi < -eps || (side != 0 ? side < 0 : object_mesh->inside(q));
    return in ? -c.distance : c.distance;
  };
  std::vector<double>& phi = scratch.phi;
  phi.assign(n, std::numeric_limits<double>::infinity());  // inf: culled, > band
  // Two passes: the grid's value for every near vertex, the ones whose labels it leaves open
  // (open_labels) listed without a branch; then `distance` for those. The same values as
  // `distance` for every vertex.
  std::vector<std::uint32_t>& pending = scratch.pending;
  pending.resize(near_object.size());
  std::vector<NearVertex>& pending_at = scratch.pending_at;
  pending_at.resize(near_object.size());
  std::size_t open = 0;
  // The grid's cells of the vertex a few places ahead, asked for early: the object's grid is
  // seldom in the cache when a grasp is scored, and one iteration's work is too long for the
  // processor to overlap the next ones' loads by itself. Each vertex's q and cell location are
  // found once, in a ring.
  const auto& dims = sdf.dims();
  const std::size_t gx = static_cast<std::size_t>(dims[0]),
                    gxy = gx * static_cast<std::size_t>(dims[1]);
  const float* values = sdf.values().data();
  constexpr std::size_t kAhead = 8, kRing = 16;
  std::array<NearVertex, kRing> ring;
  const auto fetch = [&](std::size_t k) {
    const Vec3d q = local(near_object[k]);
    NearVertex& a = ring[k % kRing];
    a.q = q;
    a.at = CellLocation(sdf, q);
    if (!a.at.in_cells) return;
    const float* c = values + a.at.index;
    __builtin_prefetch(c);
    __builtin_prefetch(c + gx);
    __builtin_prefetch(c + gxy);
    __builtin_prefetch(c + gx + gxy);
  };
  const std::size_t nn = near_object.size();
  for (std::size_t k = 0; k < std::min(kAhead, nn); ++k) fetch(k);
  for (std::size_t k = 0; k < nn; ++k) {
    if (k + kAhead < nn) fetch(k + kAhead);
    const std::uint32_t i = near_object[k];
    const NearVertex& a = ring[k % kRing];
    const Vec3d& q = a.q;
    if ((q.array() < box_lo.array()).any() || (q.array() > box_hi.array()).any()) continue;
    // Outside the box of the grid's centres a vertex is farther than the band for certain
    // (labels_decidable_outside, checked by the caller): only the hand needs its value there.
    const std::uint8_t what = role[i];
    if (what == 0 &&
        ((q.array() < centres_lo.array()).any() || (q.array() > centres_hi.array()).any()))
      continue;
    const double g = GridSample(sdf, q, a.at).value();
    phi[i] = g;
    pending[open] = i;
    pending_at[open] = a;
    open += (open_labels(g, what) != 0) & exact_available ? 1 : 0;
  }
  for (std::size_t k = 0; k < open; ++k) {
    const std::uint32_t i = pending[k];
    phi[i] = distance(pending_at[k], role[i]);
  }
  // The labels, ascending (near_object is): phi is infinite where no distance was taken.
  std::vector<std::uint32_t>& contact = scratch.contact;
  contact.resize(near_object.size());
  std::size_t contacts = 0;
  for (std::uint32_t i : near_object) {
    contact[contacts] = i;
    contacts += phi[i] <= band ? 1 : 0;
  }
  contact.resize(contacts);
  const auto& hand = groups.hand[right];
  double sum = 0.0, depth_sum = 0.0;
  std::size_t inside = 0;
  for (std::uint32_t i : hand)
    if (!std::isfinite(phi[i])) phi[i] = sdf.value(local(i));  // far: the grid's value
  // (A loop of its own, without calls: the sum stays in a register.)
  for (std::uint32_t i : hand) {
    const double v = phi[i];
    sum += v;
    if (v < 0.0) {
      ++inside;
      depth_sum += -v;
      s.hand_max_depth = std::max(s.hand_max_depth, -v);
    }
  }
  if (!hand.empty()) {
    s.hand_sdf_mean = sum / static_cast<double>(hand.size());
    s.hand_inside_fraction = static_cast<double>(inside) / static_cast<double>(hand.size());
  }
  s.hand_mean_depth = inside ? depth_sum / static_cast<double>(inside) : 0.0;
  const auto touches = [&](const body::VertexList& group) {
    for (std::uint32_t i : group) {
      MOGRAS_CHECK(i < n, "score_sample: vertex group index out of range of the vertices");
      if (phi[i] <= touch) return true;
    }
    return false;
  };
  for (const auto& tip : groups.fingertips[right]) s.fingertips += touches(tip) ? 1 : 0;
  s.palm = touches(groups.palm[right]);

  s.object_contact = contact_scores(contact, truth.object);
  s.floor_contact = contact_scores(floor.labels, truth.floor);

  const auto& l = options.limits;
  if (s.scene.offset_worst > l.max_scene_penetration) s.failed |= kFailScene;
  if (s.surface_penetration > l.max_floor_penetration || s.surface_depth > l.max_floor_depth)
    s.failed |= kFailFloor;
  if (s.feet_height > l.max_feet_height) s.failed |= kFailFeetHeight;
  if (s.fingertips < l.min_fingertips || (l.require_palm && !s.palm)) s.failed |= kFailHandContact;
  if (s.hand_max_depth > l.max_hand_depth) s.failed |= kFailHandDepth;
  return s;
}

namespace {

ContactSummary contact_summary(const std::vector<SampleScore>& scores,
                               ContactScores SampleScore::*member) {
  ContactSummary c;
  for (const auto& s : scores) {
    const ContactScores& x = s.*member;
    c.true_positives += x.true_positives;
    c.predicted += x.predicted;
    c.truth += x.truth;
    c.macro_precision += x.precision;
    c.macro_recall += x.recall;
    c.macro_f1 += x.f1;
  }
  if (!scores.empty()) {
    const double n = static_cast<double>(scores.size());
    c.macro_precision /= n;
    c.macro_recall /= n;
    c.macro_f1 /= n;
  }
  // The same conventions as contact_scores: nothing predicted -> precision 1, no truth -> 1.
  c.micro_precision = c.predicted ? double(c.true_positives) / double(c.predicted) : 1.0;
  c.micro_recall = c.truth ? double(c.true_positives) / double(c.truth) : 1.0;
  const double pr = c.micro_precision + c.micro_recall;
  c.micro_f1 = pr > 0 ? 2 * c.micro_precision * c.micro_recall / pr : 0.0;
  if (scores.empty()) c = ContactSummary{};
  return c;
}

}  // namespace

double label_margin(const geometry::DistanceField& sdf, double t) {
  // Trilinear interpolation of exact centre values of a 1-Lipschitz f errs by at most
  // sum_i w_i |c_i - p| <= sqrt(sum_i w_i |c_i - p|^2) = h sqrt(sum_axes s (1 - s)) <= h sqrt(3)/2
  // (w_i the corner weights, s the cell coordinates); centres beyond the object's exact band
  // hold distances at most 2.5 % above the true one (object/object.cpp), whence the second term.
  const double e = 0.5 * std::sqrt(3.0) * sdf.voxel_size();
  return e + 0.025 * (t + e) + 1e-9;
}

bool labels_decidable_outside(const geometry::DistanceField& sdf, double band) {
  if (sdf.empty()) return false;
  const auto& d = sdf.dims();
  const double need = band + 2 * label_margin(sdf, band);
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j) {
      const bool face = k == 0 || k == d[2] - 1 || j == 0 || j == d[1] - 1;
      const int step = face ? 1 : std::max(1, d[0] - 1);
      for (int i = 0; i < d[0]; i += step)
        if (!(sdf.at(i, j, k) >= need)) return false;
    }
  return true;
}

BenchmarkSummary summarize(const std::vector<SampleScore>& scores) {
  BenchmarkSummary b;
  b.samples = scores.size();
  if (scores.empty()) return b;
  for (const auto& s : scores) {
    b.passed += s.pass() ? 1 : 0;
    b.scene += s.scene.offset_fraction[0];
    b.scene_offset_mean += s.scene.offset_mean;
    b.scene_offset_worst += s.scene.offset_worst;
    b.scene_fine += s.scene.fine_fraction;
    b.scene_exact += s.scene.exact_fraction;
    b.scene_exact_depth_mean += s.scene.exact_max_depth;
    b.scene_exact_depth_max = std::max(b.scene_exact_depth_max, s.scene.exact_max_depth);
    b.floor += s.floor_penetration;
    b.surface += s.surface_penetration;
    b.surface_depth_max = std::max(b.surface_depth_max, s.surface_depth);
    b.object += s.hand_inside_fraction;
    b.hand_sdf_mean += s.hand_sdf_mean;
    b.hand_max_depth_mean += s.hand_max_depth;
    b.hand_max_depth_max = std::max(b.hand_max_depth_max, s.hand_max_depth);
    b.fingertips += s.fingertips;
    b.palm_rate += s.palm ? 1.0 : 0.0;
    b.feet_height += s.feet_height;
    b.floating += s.floating;
    for (int k = 0; k < 5; ++k) b.failed[static_cast<std::size_t>(k)] += (s.failed >> k) & 1u;
  }
  const double n = static_cast<double>(scores.size());
  for (double* v :
       {&b.scene, &b.scene_offset_mean, &b.scene_offset_worst, &b.scene_fine, &b.scene_exact,
        &b.scene_exact_depth_mean, &b.floor, &b.surface, &b.object, &b.hand_sdf_mean,
        &b.hand_max_depth_mean, &b.fingertips, &b.palm_rate, &b.feet_height, &b.floating})
    *v /= n;
  b.pass_rate = static_cast<double>(b.passed) / n;
  b.object_contact = contact_summary(scores, &SampleScore::object_contact);
  b.floor_contact = contact_summary(scores, &SampleScore::floor_contact);
  return b;
}

}  // namespace mogras::eval
