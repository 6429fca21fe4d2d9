#include "mogras/eval/benchmark.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mogras/core/error.hpp"
#include "mogras/core/option_check.hpp"
#include "mogras/eval/frame_contacts.hpp"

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

SampleScore score_sample(const body::RowMatX3d& vertices, const body::VertexGroups& groups,
                         const PlacedObject& object, const ScenePenetrationField* field,
                         const geometry::HeightMap* floor_surface, const SampleTruth& truth,
                         const BenchmarkOptions& options, const geometry::RayCaster* object_mesh) {
  MOGRAS_CHECK(vertices.allFinite(), "score_sample: a body vertex is not finite");
  constexpr int right = static_cast<int>(body::Side::right);
  const std::size_t n = static_cast<std::size_t>(vertices.rows());
  SampleScore s;

  if (field != nullptr) {
    std::vector<Vec3f> points(n);
    for (std::size_t i = 0; i < n; ++i)
      points[i] = vertices.row(static_cast<Eigen::Index>(i)).transpose().cast<float>();
    s.scene = field->measure(points);
  } else {
    s.scene.vertices = n;
  }

  // Floor: the plane figure over feet and lower legs, then the local surface figures.
  std::size_t feet = 0, below = 0;
  for (int side = 0; side < 2; ++side)
    for (std::uint32_t i : groups.feet_lower_legs[side]) {
      MOGRAS_CHECK(i < n, "score_sample: vertex group index out of range of the vertices");
      ++feet;
      below += vertices(i, 2) < 0.0 ? 1 : 0;
    }
  s.floor_penetration = feet ? static_cast<double>(below) / static_cast<double>(feet) : 0.0;
  const FloorSurfaceMetrics fs = floor_surface_metrics(vertices, groups, floor_surface);
  s.surface_penetration = fs.surface_penetration;
  s.surface_depth = fs.surface_depth;
  s.feet_height = fs.feet_surface_height;
  s.floating = std::max(0.0, std::min(fs.foot_surface_height[0], fs.foot_surface_height[1]));

  // Object distances: the grid value g decides every label it can, the exact distance
  // (object_mesh, else PlacedObject::exact) is computed only where it cannot (label_margin).
  MOGRAS_CHECK(object.sdf != nullptr && !object.sdf->empty(),
               "score_sample: no object distance field");
  const geometry::DistanceField& sdf = *object.sdf;
  const double band = options.object_contact_band, touch = options.contact_distance;
  const double m0 = label_margin(sdf, 0.0), m_touch = label_margin(sdf, touch),
               m_band = label_margin(sdf, band);
  const Vec3d box_lo = sdf.origin() - Vec3d::Constant(band);
  const Vec3d box_hi = sdf.origin() +
                       sdf.voxel_size() * Vec3d(sdf.dims()[0], sdf.dims()[1], sdf.dims()[2]) +
                       Vec3d::Constant(band);
  const Mat3d Rt = object.rotation.transpose();
  const auto local = [&](std::uint32_t i) {
    MOGRAS_CHECK(i < n, "score_sample: vertex group index out of range of the vertices");
    return Vec3d(Rt * (vertices.row(i).transpose() - object.translation));
  };
  // What each vertex's distance decides: every vertex its contact label (the band); right-hand
  // vertices also the inside test and the depths (near 0); fingertips and palm also touching.
  constexpr std::uint8_t kHand = 1, kTouch = 2;
  std::vector<std::uint8_t> role(n, 0);
  for (std::uint32_t i : groups.hand[right]) role[i < n ? i : 0] |= kHand;
  for (const auto& tip : groups.fingertips[right])
    for (std::uint32_t i : tip) role[i < n ? i : 0] |= kTouch;
  for (std::uint32_t i : groups.palm[right]) role[i < n ? i : 0] |= kTouch;
  const auto distance = [&](const Vec3d& q, std::uint8_t what) {
    const double g = sdf.value(q);
    const bool near_surface = g <= m0;
    const bool undecided = (near_surface && (what & kHand)) ||
                           ((what & kTouch) && std::abs(g - touch) <= m_touch) ||
                           std::abs(g - band) <= m_band;
    if (!undecided || (object_mesh == nullptr && object.exact == nullptr)) return g;
    if (object_mesh == nullptr) return object.exact->signed_distance(q);
    if (!near_surface) {
      // Outside for certain: only whether the surface lies within the threshold matters, so
      // the search stops there (the grid's value stands for a farther one).
      const double t = (what & kTouch) && std::abs(g - touch) <= m_touch ? touch : band;
      const double d = object_mesh->closest_point(q, t).distance;
      return d <= t ? d : std::max(g, std::nextafter(t, 1.0));
    }
    const double d = object_mesh->closest_point(q).distance;
    const bool in = g < -m0 || (g <= m0 && object_mesh->inside(q));
    return in ? -d : d;
  };
  std::vector<double> phi(n, std::numeric_limits<double>::infinity());  // inf: culled, > band
  std::vector<std::uint32_t> contact;
  for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(n); ++i) {
    const Vec3d q = local(i);
    if ((q.array() < box_lo.array()).any() || (q.array() > box_hi.array()).any()) continue;
    phi[i] = distance(q, role[i]);
    if (phi[i] <= band) contact.push_back(i);
  }
  const auto& hand = groups.hand[right];
  double sum = 0.0, depth_sum = 0.0;
  std::size_t inside = 0;
  for (std::uint32_t i : hand) {
    if (!std::isfinite(phi[i])) phi[i] = sdf.value(local(i));  // far: the grid's value
    sum += phi[i];
    if (phi[i] < 0.0) {
      ++inside;
      depth_sum += -phi[i];
      s.hand_max_depth = std::max(s.hand_max_depth, -phi[i]);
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

  FrameContactOptions co;
  co.object_band = band;
  co.floor_band = options.floor_contact_band;
  const FrameContacts fc = frame_contacts(vertices, groups, nullptr, co, floor_surface);
  s.object_contact = contact_scores(contact, truth.object);
  s.floor_contact = contact_scores(fc.floor, truth.floor);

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
