#pragma once
// Scene-aware full-body grasp synthesis as one bounded nonlinear least-squares problem
// (least_squares.hpp) over the free pose parameters of pose_parameters.hpp (transl, global
// orientation, 21 body joints, the right hand's 15 joints). World frame: +Z up, floor at
// z = 0, metres. Residual blocks (Block, in row order): contact, palm target, hand / body /
// scene / floor penetration, floor contact, prior, gaze, wrist, balance, continuity,
// self-penetration; every Jacobian analytic; joint limits as box bounds.
// Details: docs/grasp.md; the blocks' formulas at the top of grasp/grasp_problem.cpp.
#include <array>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "mogras/body/jacobian.hpp"
#include "mogras/geometry/distance_field.hpp"
#include "mogras/geometry/height_map.hpp"
#include "mogras/geometry/mesh.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/grasp/grasp_body.hpp"
#include "mogras/grasp/grasp_template.hpp"
#include "mogras/grasp/least_squares.hpp"
#include "mogras/grasp/levenberg_marquardt.hpp"
#include "mogras/grasp/pose_parameters.hpp"

namespace mogras::grasp {

enum class Block : int {
  contact,
  palm_target,
  hand_object,
  body_object,
  body_scene,
  floor_contact,
  floor_penetration,
  prior,
  gaze,
  wrist,
  balance,
  continuity,
  self_penetration,
};
inline constexpr int kNumBlocks = 13;
std::string_view block_name(Block b);

struct GraspWeights {
  double contact = 100.0;            ///< per m of SDF at a contact vertex
  double palm_target = 0.0;          ///< per m from the pre-grasp point
  double hand_object = 300.0;        ///< per m of hand depth in the object
  double body_object = 100.0;        ///< per m
  double body_scene = 100.0;         ///< per m
  double floor_contact = 100.0;      ///< per m of sole height
  double floor_penetration = 300.0;  ///< per m below z = 0
  double prior_global = 0.3;         ///< per rad, global orientation
  double prior_reach_arm = 0.2;      ///< per rad, right collar, shoulder, elbow, wrist
  double prior_body = 1.0;           ///< per rad, other body joints
  double prior_other_arm = 1.0;      ///< per rad, left collar, shoulder, elbow, wrist
  double prior_hand = 0.2;           ///< per rad, right-hand joints
  double gaze = 0.5;                 ///< per unit of direction difference
  double wrist = 8.0;                ///< per unit of normal difference
  double balance = 20.0;             ///< per m outside the support radius
  double continuity = 5.0;           ///< per m of horizontal root displacement
  double self_penetration = 100.0;   ///< per m of capsule overlap
  double& operator[](Block b);       ///< the block's weight (prior: prior_body)
};

struct GraspOptions {
  GraspWeights weights;
  double hinge_width = 0.002;    ///< m (smooth hinge transition)
  double hand_margin = 0.0;      ///< m, hand vertices kept this far outside the object
  double body_margin = 0.01;     ///< m, other body vertices
  double scene_margin = 0.0;     ///< m
  double support_radius = 0.06;  ///< m, balance dead zone around the mid-feet point
  bool standing = true;          ///< soles on the floor (floor_contact rows)
  bool joint_limits = true;      ///< box bounds from body::smplx_joint_limits()
  /// rad, with joint_limits: the knees' flexion (X) bound is raised to at least this. 0: no
  /// hyperextension (the anatomical table allows 10 degrees), because the approach infill's legs
  /// bend forward only and could not reach a hyperextended knee without a jump.
  double min_knee_flexion = 0.0;
  /// m, palm centre to the object surface at the pre-grasp point, by GraspKind
  /// (power, tripod, pinch).
  std::array<double, 3> pregrasp_offset{0.005, 0.035, 0.04};
};

/// The object: its SDF in the object frame and its pose x_world = rotation x_object +
/// translation. `centre` (world) is the gaze target. The field must outlive the problem.
struct GraspObject {
  const geometry::DistanceField* sdf = nullptr;
  /// Optional, object frame: exact distances near the surface for the metrics and hard limits
  /// of synthesize_grasp (eval::PlacedObject::exact); the solver always uses the grid.
  const geometry::MeshPredicates* exact = nullptr;
  Mat3d rotation = Mat3d::Identity();
  Vec3d translation = Vec3d::Zero();
  Vec3d centre = Vec3d::Zero();
  Box3d bounds;  ///< world bounding box (template choice)
  /// phi and its world gradient at a world point.
  double value_and_gradient(const Vec3d& p, Vec3d& gradient) const;
};

/// From the object's mesh in its own frame (centre = the pose applied to the bounding-box
/// centre; bounds = the box of the posed vertices).
GraspObject make_grasp_object(const geometry::TriMesh& mesh, const geometry::DistanceField& sdf,
                              const Mat3d& rotation = Mat3d::Identity(),
                              const Vec3d& translation = Vec3d::Zero());

/// Everything a problem is built from besides the body and the options.
struct GraspInputs {
  body::FullPose start;  ///< start pose (55 rotations), e.g. the walk's last frame
  body::FullPose prior;  ///< pose prior; empty rotations: the start pose
  GraspObject object;
  const geometry::DistanceField* scene_sdf = nullptr;  ///< world frame; null: no scene rows
  /// The scene's local floor surface (null or empty: the plane z = 0): the floor rows measure
  /// z - h(x, y) instead of z.
  const geometry::HeightMap* floor_surface = nullptr;
  GraspTemplate grasp_template = make_template(GraspKind::power);
  Vec3d approach = Vec3d::UnitX();    ///< unit; the palm normal's target
  Vec3d root_target = Vec3d::Zero();  ///< transl the root stays near (x, y used)
};

/// Default inputs: template chosen by object size, horizontal approach from the start root to
/// the object centre, root target = start transl, prior = start.
GraspInputs default_grasp_inputs(const GraspBody& body, const body::FullPose& start,
                                 const GraspObject& object,
                                 const geometry::DistanceField* scene_sdf = nullptr,
                                 const TemplateChoiceOptions& choice = {});

class GraspProblem : public LeastSquaresProblem {
 public:
  GraspProblem(const GraspBody& body, const GraspInputs& inputs, const GraspOptions& options);

  int num_parameters() const override { return params_.size(); }
  int num_residuals() const override { return num_rows_; }
  Eigen::VectorXd initial_point() const override;
  void bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override;
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& residuals,
                JacobianRows* jacobian) override;

  const PoseParameters& parameters() const { return params_; }
  const GraspInputs& inputs() const { return inputs_; }
  const GraspOptions& options() const { return options_; }
  /// Changes the weights (e.g. between solver stages); rows stay the same.
  void set_weights(const GraspWeights& weights);
  /// The pre-grasp point p* (world).
  const Vec3d& pregrasp_point() const { return pregrasp_point_; }
  /// Rows [first, second) of a block.
  std::pair<int, int> block_rows(Block b) const { return rows_[static_cast<int>(b)]; }
  /// 1/2 sum r^2 per block of a residual vector.
  std::array<double, kNumBlocks> block_costs(const Eigen::VectorXd& residuals) const;
  /// The model vertices of the contact rows (template order: fingers by body::Finger, palm).
  const std::vector<std::uint32_t>& contact_vertices() const { return contact_vertices_; }

 private:
  struct VertexRow {
    int row;
    int u;        // index into union_
    Vec3d coeff;  // d r / d v
  };
  // Residual blocks (grasp_problem.cpp): each writes its rows of r and its Jacobian. Vertex
  // blocks record d r / d v per active row in vrows_ (when jac); vertex_jacobian_rows turns
  // those into Jacobian rows. The others append their rows to the Jacobian when it is given.
  void contact_block(Eigen::VectorXd& r, bool jac);
  void palm_target_block(Eigen::VectorXd& r, bool jac);
  template <class Field>
  void penetration_block(Block b, const std::vector<int>& vertices, double margin,
                         const Field& field, Eigen::VectorXd& r, bool jac);
  void floor_contact_block(Eigen::VectorXd& r, bool jac);
  void vertex_jacobian_rows();  // into jac_
  void prior_block(const Eigen::VectorXd& x, Eigen::VectorXd& r, JacobianRows* jacobian);
  void gaze_block(Eigen::VectorXd& r, JacobianRows* jacobian);
  void wrist_block(Eigen::VectorXd& r, JacobianRows* jacobian);
  void balance_block(Eigen::VectorXd& r, JacobianRows* jacobian);
  void continuity_block(Eigen::VectorXd& r, JacobianRows* jacobian);
  void self_penetration_block(Eigen::VectorXd& r, JacobianRows* jacobian);
  void check_rows(Block b, int end) const;
  Vec3d posed(int u) const { return Vec3d(positions_.row(u).transpose()); }

  // Jacobian row assembly: rowbuf_ holds up to 3 rows being built, flush_rows appends them.
  void add_point(int u_active, const Vec3d& coeff);
  void add_attached_point(int joint, const Vec3d& q, const Mat3d& dr_dq);
  void add_attached_vector(int joint, const Vec3d& v, const Mat3d& dr_dv);
  void flush_rows(int count);

  const GraspBody* body_;
  GraspInputs inputs_;
  GraspOptions options_;
  PoseParameters params_;
  int num_rows_ = 0;
  std::array<std::pair<int, int>, kNumBlocks> rows_{};
  std::vector<std::uint32_t> contact_vertices_;
  std::vector<std::uint32_t> union_;  // sorted model vertices evaluated each time
  std::vector<int> contact_u_, hand_u_, body_u_, collision_u_, sole_u_;
  std::vector<int> prior_columns_;
  std::vector<double> prior_weights_, prior_values_;
  int palm_u_ = 0;
  Vec3d pregrasp_point_ = Vec3d::Zero();
  Eigen::VectorXd lower_, upper_;

  // Workspace (reused; no allocation once warm).
  body::FullPose pose_;
  body::Kinematics kin_;
  body::RowMatX3d positions_;
  body::PosedPoints vjac_;
  std::vector<VertexRow> vrows_;
  std::vector<int> active_of_u_;
  std::vector<std::uint32_t> active_;
  std::size_t active_capacity_ = 0;
  Eigen::Matrix<double, Eigen::Dynamic, 3> rowbuf_;  // n x up to 3 rows being assembled
  std::vector<int> touched_;
  std::vector<char> mark_;
  JacobianRows* jac_ = nullptr;  // the Jacobian being filled (null: residuals only)
};

/// Two stages: a pre-grasp stage (contact weight scaled by pregrasp_contact_scale, palm
/// target weight pregrasp_palm_target: the hand moves to the pre-grasp point with the palm
/// facing the object), then the problem's own weights from the stage's result. Without
/// pregrasp_stage: one solve with the problem's weights.
struct GraspSolveOptions {
  LmOptions lm;  ///< the final stage
  bool pregrasp_stage = true;
  LmOptions pregrasp_lm = [] {
    LmOptions o;
    o.max_iterations = 30;
    return o;
  }();
  double pregrasp_contact_scale = 0.0;
  double pregrasp_palm_target = 100.0;
};

/// One solved grasp.
struct GraspSolution {
  body::FullPose pose;
  LmResult solve;                                ///< the final stage
  LmResult pregrasp;                             ///< the pre-grasp stage (iterations 0 when off)
  std::array<double, kNumBlocks> block_costs{};  ///< final weights, at the solution
  double seconds = 0.0;                          ///< both stages
};

/// Solves one problem (its weights are restored afterwards).
GraspSolution solve_grasp(GraspProblem& problem, const GraspSolveOptions& options,
                          LmWorkspace& workspace);
/// Solves each problem from its initial point (OpenMP over problems; results do not depend on
/// the thread count). threads <= 0: OpenMP's default.
std::vector<GraspSolution> solve_grasps(std::span<GraspProblem> problems,
                                        const GraspSolveOptions& options = {}, int threads = 0);

}  // namespace mogras::grasp
