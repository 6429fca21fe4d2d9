#pragma once
// The built-in body's skin: a closed, manifold, self-intersection-free triangle mesh of the
// rest (T-) pose in SMPL-X's canonical frame (+Y up, facing +Z, left at +X), built from a
// smooth signed distance function (tapered capsules, ellipsoids and rounded boxes per bone,
// radii from adult girths) polygonised by marching tetrahedra on a rectilinear grid that is
// fine around the hands, simplified by edge collapse (CGAL) to the target vertex count and
// mirrored, so the mesh is exactly left/right symmetric. Soles are flat at floor_y.
// See docs/body.md, "Built-in skin".
#include <span>

#include "mogras/body/lbs.hpp"
#include "mogras/body/rest_pose.hpp"
#include "mogras/geometry/mesh.hpp"

namespace mogras::body {

struct SkinOptions {
  double coarse_spacing = 0.011;  ///< m, marching grid spacing away from the hands
  double fine_spacing = 0.002;    ///< m, around the fingers (gaps ~4 mm); twice that over the hand
  double finger_gap_spacing = 0.0025;  ///< m, z spacing across the fingers (< the gaps)
  int target_vertices = 10000;         ///< after simplification (approximate, +-10 %)
  /// Edge-collapse cost = length^2 / (s0 s1) with s = (local part radius)^detail_exponent:
  /// 0 gives uniform edges, 1 edges proportional to the part radius.
  double detail_exponent = 0.75;
};

/// Figures of one run.
struct SkinStats {
  std::size_t grid_points = 0;       ///< of the rectilinear grid (half body)
  std::size_t evaluated_points = 0;  ///< where the distance function was evaluated
  std::size_t raw_vertices = 0;      ///< marching-tetrahedra half mesh
  std::size_t raw_faces = 0;
  int retries = 0;              ///< simplifications redone after a self-intersection
  double march_seconds = 0;     ///< distance function and marching tetrahedra
  double simplify_seconds = 0;  ///< edge collapse
  double seconds = 0;           ///< total
};

/// The skin of `rest` (which must be rest_pose(shape, ...)); `shape` supplies the girth and
/// the length scale of the radii. Deterministic: the same input gives the same bytes.
geometry::TriMesh make_skin(const RestPose& rest, const RestShape& shape,
                            const SkinOptions& options = {}, SkinStats* stats = nullptr);

/// The signed distance function the skin is the zero set of (negative inside; a lower bound
/// of the true distance, 1-Lipschitz away from the part bounding boxes). For tests.
double skin_distance(const RestPose& rest, const RestShape& shape, const Vec3d& p);

/// The bone of each joint, the segment its skin follows: from the joint to its main child
/// (pelvis -> spine1, spine3 -> neck, wrist -> middle1, collar -> shoulder), to the fingertip,
/// toe tip or head top for the leaves; jaw and eyes have none (length-0 bones, never weighted).
/// The ankles have a second segment a -> c into the heel (so the heel follows the foot).
struct Bone {
  Vec3d a, b, c;
  bool has_c = false;
  bool weighted = true;
  double distance(const Vec3d& p, Vec3d* closest = nullptr) const;
};
std::array<Bone, kNumJoints> rest_bones(const RestPose& rest);

struct SkinWeightOptions {
  /// w_k ~ exp(-(d_k - d_min) / (falloff * d_min)), d_k the distance to bone k.
  double falloff = 0.3;
  int max_influences = 4;
  /// Rounds of averaging each vertex's weights with its mesh neighbours' (the mesh keeps
  /// fingers apart, so this does not leak across a gap).
  int smoothing_iterations = 4;
  /// Rigid soles: below sole_rigid_low x (ankle height above the soles) a foot vertex has no
  /// knee weight (it goes to the ankle/foot, so a planted sole stays put while the shin turns
  /// over it); the knee weight ramps back linearly up to sole_rigid_high x ankle height.
  double sole_rigid_low = 0.35, sole_rigid_high = 0.9;
  /// A vertex keeps weights only on joints at most this many kinematic-tree edges from its
  /// heaviest joint (the rest is dropped and the row renormalised), so distance-based weights
  /// cannot leak across a gap to another limb: without it a sole vertex carried 0.5 % of the
  /// other leg's ankle and slid at ~3 cm/s while that foot swung. -1: no limit.
  int max_tree_distance = 2;
};

/// (V x 55) skinning weights: non-negative, rows summing to one, at most max_influences
/// non-zeros per vertex, zero for the jaw and the eyes.
RowMatXd skinning_weights(const geometry::TriMesh& mesh, const RestPose& rest,
                          const SkinWeightOptions& options = {});

/// (J x V) joint regressor: row j is a convex combination of the vertices nearest the joint
/// in 26 directions, solved on the simplex so that J_regressor * vertices = joints (the
/// residual is checked to be below 0.1 mm; throws mogras::Error otherwise).
SparseRowMatd joint_regressor(const geometry::TriMesh& mesh, std::span<const Vec3d> joints);

struct BuiltinBodyOptions {
  RestShape shape;
  SkinOptions skin;
  SkinWeightOptions weights;
};

/// The built-in body as a finalized BodyModel in the SMPL-X layout: v_template (the skin of
/// rest_pose(shape), pelvis at the origin), f, weights, J_regressor, parents, posedirs empty
/// (zero) and four shape directions linearised about `shape`: beta 0 scales the body about the
/// pelvis as shape_from_betas' stature (+0.075 m per unit), beta 1 moves the trunk and limb
/// skin away from the bones as its girth (+12 % per unit; hands, feet and head unchanged),
/// betas 2 and 3 lengthen the legs (limb_ratio +0.03 per unit) and the arms (arm_span_ratio
/// +0.02 per unit): each vertex moves with the nearest point of its main bone.
BodyModel make_builtin_body(const BuiltinBodyOptions& options = {});
}  // namespace mogras::body
