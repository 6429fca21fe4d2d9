#pragma once
// Multi-start grasp synthesis with scene-aware selection and a contact consistency check.
// World frame: +Z up, floor at z = 0, metres. Starts are approaches (the horizontal direction
// from the start pelvis to the object, turned by approach_offsets; top-down for low or flat
// objects) x postures (stand; lean and crouch for low objects). Every start is solved as a
// GraspProblem, snapped to the floor and checked against the hard limits; a candidate whose
// template contacts are too far from the surface is re-solved hand-only. The candidate with
// the fewest violated limits, then the lowest cost, is chosen; the result does not depend on
// the thread count.
// Details: docs/grasp-synthesis.md; the rules in full at the top of grasp/grasp_synthesis.cpp.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "mogras/core/angles.hpp"
#include "mogras/eval/grasp_metrics.hpp"
#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/voxel_grid.hpp"
#include "mogras/grasp/grasp_problem.hpp"
#include "mogras/grasp/solver_backend.hpp"

namespace mogras::grasp {

enum class Posture { stand, lean, crouch };
std::string_view to_string(Posture p);

struct StartKind {
  Posture posture = Posture::stand;
  bool top_down = false;
  double yaw_offset = 0.0;  ///< rad about +Z from the horizontal approach (not top-down)
  /// e.g. "stand/+30" or "crouch/top".
  std::string name() const;
};

/// The scene as the grasp sees it (either may be null: no scene rows / no scene metric).
struct SceneFieldsView {
  const geometry::DistanceField* sdf = nullptr;    ///< world frame
  const geometry::VoxelGrid* occupancy = nullptr;  ///< column-filled occupancy
  /// The local floor surface (scene/floor_surface.hpp); null or empty: the plane z = 0.
  const geometry::HeightMap* floor_surface = nullptr;
};

struct HardLimits {
  double max_scene_penetration = 0.01;  ///< fraction of body vertices
  /// fraction of foot vertices below the local floor surface
  double max_floor_penetration = 1e-4;
  double max_floor_depth = 0.005;  ///< m, deepest foot vertex below the local floor surface
  double max_feet_height = 0.005;  ///< m, the worse sole's gap to the local floor surface
  int min_fingertips = 3;          ///< within metrics.contact_distance
  bool require_palm = true;
  double max_hand_depth = 0.002;  ///< m, deepest hand vertex
};

/// The grasp options synthesize_grasp uses by default (see SynthesisOptions::grasp).
inline GraspOptions synthesis_grasp_options() {
  GraspOptions o;
  o.hand_margin = 0.003;
  o.scene_margin = 0.005;
  o.weights.contact = 200.0;
  return o;
}

struct SynthesisOptions {
  /// Weights and margins of every problem: GraspOptions' defaults except hand_margin 3 mm,
  /// scene_margin 5 mm and contact weight 200 (tuned on tests/bench/grasp_acceptance.cpp).
  GraspOptions grasp = synthesis_grasp_options();
  GraspSolveOptions solve;  ///< LM stages (backend lm); solve.lm also for the hand re-solve
  SolverOptions solver;     ///< backend switch; tao settings (backend tao)
  /// Grasp template by object width. Default: power grasps for every object (widths 0), since
  /// the hard limits require the palm in contact; TemplateChoiceOptions{} restores the
  /// pinch / tripod choice.
  TemplateChoiceOptions choice{0.0, 0.0};
  // Starts.
  std::vector<double> approach_offsets = {0.0, -radians(30.0), radians(30.0)};
  bool top_down = true;
  double top_down_max_top = 0.6;   ///< m: objects whose top is lower get a top-down start
  double top_down_flatness = 0.5;  ///< height / width below this: flat, top-down start
  bool lean = true, crouch = true;
  double lean_max_height = 1.2;                                     ///< m, object centre
  double crouch_max_height = 0.75;                                  ///< m, object centre
  double lean_spine = 0.45, lean_pelvis = 0.2;                      ///< rad
  double crouch_hip = 1.0, crouch_knee = 1.35, crouch_spine = 0.3;  ///< rad
  int hand_scene_samples = 200;  ///< right-hand vertices added to the scene rows (0: none)
  double floor_snap_max = 0.01;  ///< m
  // Selection and contact check.
  HardLimits limits;
  bool contact_check = true;
  double contact_gap = 0.005;  ///< m
  int hand_iterations = 40;    ///< LM iterations of the hand re-solve
  eval::MetricOptions metrics;
  int threads = 0;  ///< OpenMP threads for the batch (0: OpenMP's default)
};

/// Throws ConfigError naming the first bad option (synthesize_grasp calls it): weights,
/// support_radius, widths, floor_snap_max, contact_gap, the metrics' bands and hard limits
/// >= 0 (the penetration limits fractions in [0, 1], min_fingertips in [0, 5]);
/// hinge_width and metrics.contact_distance > 0; approach_offsets in [-pi, pi]; the final LM
/// stage and solver.max_iterations >= 1; every other number finite.
void validate(const SynthesisOptions& options);

/// Hard limits as bit flags (LimitCheck::failed; the /grasps failed_limits column).
enum LimitBit : std::uint32_t {
  kLimitScenePenetration = 1,
  kLimitFloorPenetration = 2,
  kLimitFeetHeight = 4,
  kLimitHandContact = 8,  ///< too few fingertips, or no palm when it is required
  kLimitHandDepth = 16,
};

/// Hard-limit values of a candidate and the violations.
struct LimitCheck {
  double scene_penetration = 0.0, floor_penetration = 0.0, feet_height = 0.0;
  double floor_depth = 0.0;  ///< m
  double hand_depth = 0.0;
  int fingertips = 0;
  bool palm = false;
  int violations = 0;
  std::uint32_t failed = 0;  ///< LimitBit flags of the violated limits
  std::string reason;        ///< "" when every limit holds; else the violations joined by "; "
};
LimitCheck check_hard_limits(const eval::GraspMetrics& metrics, const HardLimits& limits);

struct CandidateDiagnostics {
  StartKind start;
  GraspKind kind = GraspKind::power;
  int iterations = 0;  ///< the solver's (both LM stages with lm) + the hand re-solve's
  double initial_cost = 0.0, cost = 0.0;
  std::array<double, kNumBlocks> block_costs{};
  LimitCheck limits;
  bool contact_resolved = false;             ///< the hand re-solve ran
  bool contact_adopted = false;              ///< and its pose was kept
  double gap_before = 0.0, gap_after = 0.0;  ///< largest template contact gap, m
  bool accepted = false;
  double seconds = 0.0;  ///< solve + metrics (+ re-solve) of this candidate
  body::FullPose pose;
};

struct GraspResult {
  bool success = false;
  int chosen = -1;  ///< index into candidates
  body::FullPose pose;
  GraspKind kind = GraspKind::power;
  eval::GraspMetrics metrics;                   ///< of the chosen pose
  std::vector<std::uint32_t> contact_vertices;  ///< metrics.object_contact of the chosen pose
  std::vector<CandidateDiagnostics> candidates;
  std::vector<eval::GraspMetrics> candidate_metrics;  ///< per candidate (metrics = chosen's)
  double seconds = 0.0;
};

/// Candidate indices best first: fewest violated limits, then lowest cost (index breaks ties);
/// the first is GraspResult::chosen.
std::vector<int> candidate_ranking(const GraspResult& result);

/// Makes candidate `index` the result (chosen, success, pose, kind, metrics, contact_vertices):
/// for a later stage that needs another of the solved candidates.
void choose_candidate(GraspResult& result, int index);

/// The starts for an object: postures outer (stand, lean, crouch), approaches inner
/// (approach_offsets in order, then top-down); candidate ids follow that order.
std::vector<StartKind> grasp_starts(const GraspObject& object, const SynthesisOptions& options);

/// The start pose in a posture: stand returns it unchanged; lean and crouch add their joint
/// rotations, are clamped into the joint limits and re-grounded (lowest sole vertex on the
/// floor surface: min over soles of z - h(x, y) = 0; h = 0 without a surface).
body::FullPose posture_pose(const GraspBody& body, const body::FullPose& start, Posture posture,
                            const SynthesisOptions& options = {},
                            const geometry::HeightMap* floor_surface = nullptr);

/// A copy of `body` whose collision_vertices also hold `samples` right-hand vertices
/// (farthest-point sampling at rest; sorted, unique).
GraspBody with_hand_samples(const GraspBody& body, int samples);

/// The whole synthesis. The start pose must have 55 rotations; object.sdf must be set.
GraspResult synthesize_grasp(const GraspBody& body, const body::FullPose& start,
                             const GraspObject& object, const SceneFieldsView& scene,
                             const SynthesisOptions& options = {});

/// Problem with only the right wrist and right-hand joints of `inner` free (the others fixed
/// at inner's start): the contact re-solve. `inner` must outlive it.
class HandOnlyProblem : public LeastSquaresProblem {
 public:
  explicit HandOnlyProblem(GraspProblem& inner);
  int num_parameters() const override { return int(columns_.size()); }
  int num_residuals() const override { return inner_->num_residuals(); }
  Eigen::VectorXd initial_point() const override;
  void bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override;
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& residuals,
                JacobianRows* jacobian) override;
  /// The inner problem's free values for hand values x.
  Eigen::VectorXd inner_point(const Eigen::VectorXd& x) const;

 private:
  GraspProblem* inner_;
  std::vector<int> columns_;   ///< inner column of each hand parameter
  std::vector<int> local_of_;  ///< inner column -> hand parameter or -1
  Eigen::VectorXd x0_, full_;
  JacobianRows inner_jac_;
};

}  // namespace mogras::grasp
