#pragma once
// The grasp benchmark (the MOGRAS paper's Table 4, section 4.3 and appendix C): the scores of
// one predicted full-body grasp of a benchmark sample against the scene, the floor, the object
// and the sample's ground-truth contact labels, and their aggregate over a set of samples with
// every average named. World frame: +Z up, floor at z = 0, metres. The definitions in full at
// SampleScore and BenchmarkSummary; docs/evaluation.md.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/eval/grasp_metrics.hpp"
#include "mogras/eval/scene_penetration.hpp"
#include "mogras/geometry/height_map.hpp"

namespace mogras::eval {

class ObjectDistances;

/// A sample passes when every limit holds (the grasp stage's hard limits, with the scene limit
/// on the worst shifted grid so that it does not depend on the grid).
struct BenchmarkLimits {
  double max_scene_penetration = 0.01;  ///< ScenePenetration::offset_worst
  double max_floor_penetration = 1e-4;  ///< surface_penetration
  double max_floor_depth = 0.005;       ///< m, surface_depth
  double max_feet_height = 0.005;       ///< m, feet_height
  int min_fingertips = 3;
  bool require_palm = true;
  double max_hand_depth = 0.002;  ///< m, hand_max_depth
};

/// Failed-limit bits (the same bits as the /grasps failed_limits column).
enum BenchmarkLimitBit : std::uint32_t {
  kFailScene = 1,
  kFailFloor = 2,  ///< surface_penetration or surface_depth
  kFailFeetHeight = 4,
  kFailHandContact = 8,
  kFailHandDepth = 16,
};
/// "scene,floor,feet_height,hand_contact,hand_depth" order; names of the set bits joined by "+".
std::string failed_limit_names(std::uint32_t failed);

struct BenchmarkOptions {
  double contact_distance = 0.005;    ///< m: a fingertip or the palm touches within it
  double object_contact_band = 0.02;  ///< m: contact labels (appendix C.2)
  double floor_contact_band = 0.02;   ///< m
  BenchmarkLimits limits;
};
/// OptionCheck("evaluate"): bands and distances finite in [0, 0.2] m, limits finite >= 0 with
/// the fractions in [0, 1] and min_fingertips in [0, 5].
void validate(const BenchmarkOptions& options);

/// The ground-truth contact labels of a sample (ascending vertex indices).
struct SampleTruth {
  std::vector<std::uint32_t> object, floor;
};

/// The largest error of the object's distance grid (geometry::DistanceField of object/object.hpp:
/// exact centre values within its exact band, at most 2.5 % above the true distance beyond)
/// at distances near t: h sqrt(3) / 2 + 0.025 (t + h sqrt(3) / 2), h the voxel size. A grid
/// value farther than this from a threshold decides the label as the exact distance would.
double label_margin(const geometry::DistanceField& sdf, double t);
/// Precondition of score_sample's labels for points outside the box of the grid's centres (the
/// grid's value there is an extrapolation): every centre of the outer layer holds at least
/// band + 2 label_margin(band), so such points are farther than the band from the object
/// (the projection onto the box is non-expansive). True for the object module's default
/// padding (3 cm against a 2 cm band). O(outer layer): once per object.
bool labels_decidable_outside(const geometry::DistanceField& sdf, double band);

/// Scores of one posed body (the right hand grasps). phi is the object's signed distance
/// (negative inside): the object's distance grid, replaced by the exact distance (object_mesh
/// or PlacedObject::exact, when given) where the grid value lies within label_margin of 0, of
/// contact_distance or of the contact band, so every label equals that of the exact distance
/// (the rule of the dataset's labels, PlacedObject::signed_distance) at the cost of few exact
/// queries (precondition: labels_decidable_outside). The continuous figures use the same
/// values (exact near the surface, the grid's elsewhere). Vertices outside the grid's box grown
/// by the band are not in contact.
/// - scene: ScenePenetrationField::measure over all body vertices (zeros without a field).
/// - floor_penetration: fraction of foot and lower-leg vertices (groups.feet_lower_legs, both
///   sides) with z < 0, the paper's plane figure; surface_penetration / surface_depth the same
///   vertices against the local floor surface (eval::floor_surface_metrics).
/// - hand: over the right hand's vertices (groups.hand): hand_sdf_mean = mean phi (the paper's
///   "mean SDF values at hand vertices"; negative when the hand is mostly inside),
///   hand_inside_fraction = fraction with phi < 0 (the percentage of the paper's Table 4),
///   hand_mean_depth / hand_max_depth = mean / max of -phi over those inside (0 when none).
/// - fingertips / palm: eval::grasp_metrics' rule (phi <= contact_distance).
/// - contacts: predicted labels by eval::frame_contacts (the rule that made the dataset's
///   labels: phi <= object_contact_band; foot and lower-leg vertices within
///   floor_contact_band of the floor surface) scored with contact_scores against the truth.
/// - feet_height: max over both feet of |lowest sole vertex - floor surface|; floating =
///   max(0, the lower foot's gap), the height the body floats above the floor.
/// - failed: BenchmarkLimitBit flags of the violated limits; pass = (failed == 0).
struct SampleScore {
  ScenePenetration scene;
  double floor_penetration = 0.0, surface_penetration = 0.0, surface_depth = 0.0;
  double hand_sdf_mean = 0.0, hand_inside_fraction = 0.0;
  double hand_mean_depth = 0.0, hand_max_depth = 0.0;
  int fingertips = 0;
  bool palm = false;
  ContactScores object_contact, floor_contact;
  double feet_height = 0.0, floating = 0.0;
  std::uint32_t failed = 0;
  bool pass() const { return failed == 0; }
};

/// Scores one body. `field` and `floor_surface` may be null (no scene: scene figures 0; the
/// plane z = 0). `distances` (optional; built for object.sdf from the object's closed mesh)
/// gives the exact distances by Embree closest-point queries (the sign from the grid where it
/// is certain, else from the closest face's normal or by ray parity) instead of
/// object.exact's CGAL queries, and its support planes prove most "no face within the band"
/// answers without a query: the same values, an order of magnitude faster. Throws
/// mogras::Error for a group index out of range, a non-finite vertex or distances built for
/// another grid.
SampleScore score_sample(const body::RowMatX3d& vertices, const body::VertexGroups& groups,
                         const PlacedObject& object, const ScenePenetrationField* field,
                         const geometry::HeightMap* floor_surface, const SampleTruth& truth,
                         const BenchmarkOptions& options,
                         const ObjectDistances* distances = nullptr);

/// Contact aggregate: micro = precision / recall / F1 of the summed true positives, predicted
/// and true labels over all samples; macro = the means over samples of the per-sample figures.
struct ContactSummary {
  std::size_t true_positives = 0, predicted = 0, truth = 0;
  double micro_precision = 0, micro_recall = 0, micro_f1 = 0;
  double macro_precision = 0, macro_recall = 0, macro_f1 = 0;
};

/// The aggregate over samples (means over samples unless named otherwise; all 0 for none).
struct BenchmarkSummary {
  std::size_t samples = 0, passed = 0;
  double scene = 0;  ///< mean offset_fraction[0]: the dataset's grid (Table 4 "Scene")
  double scene_offset_mean = 0, scene_offset_worst = 0;  ///< means of the per-sample figures
  double scene_fine = 0, scene_exact = 0;
  double scene_exact_depth_mean = 0;  ///< mean over samples of exact_max_depth
  double scene_exact_depth_max = 0;   ///< max over samples of exact_max_depth
  double floor = 0;                   ///< mean floor_penetration (Table 4 "Floor")
  double surface = 0, surface_depth_max = 0;
  double object = 0;  ///< mean hand_inside_fraction (Table 4 "Object")
  double hand_sdf_mean = 0, hand_max_depth_mean = 0, hand_max_depth_max = 0;
  ContactSummary object_contact, floor_contact;
  double fingertips = 0, palm_rate = 0, feet_height = 0, floating = 0;
  double pass_rate = 0;
  std::array<std::size_t, 5> failed{};  ///< samples failing each limit, BenchmarkLimitBit order
};
BenchmarkSummary summarize(const std::vector<SampleScore>& scores);

}  // namespace mogras::eval
