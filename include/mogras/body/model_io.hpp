#pragma once
// Body models in SMPL-X's .npz key layout (SMPLX_NEUTRAL.npz, SMPLX_MALE.npz, ...; also what
// `mogras make-body` writes for the built-in body). Only the arrays the forward model needs are
// read (landmark arrays and pickled object arrays are never touched):
//   v_template (V, 3), f (F, 3), J_regressor (J, V) dense, weights (V, J),
//   kintree_table (2, J) (row 0 = parents; the root's parent is -1 or a large value),
//   shapedirs (V, 3, B) optional, posedirs (V, 3, 9 (J - 1)) optional,
//   hands_componentsl/r (45, 45) and hands_meanl/r (45) optional.
// The split of shapedirs into shape and expression coefficients follows SMPL-X: with more
// than 300 columns (v1.1: 300 + 100) the first 300 are shape; with exactly 20 (v1.0) the first
// 10; otherwise every column is shape.
// See docs/body.md, "SMPL-X model files".
#include <filesystem>
#include <string>

#include "mogras/body/lbs.hpp"

namespace mogras::body {

/// Reads and finalize()s the model. InputError naming the file, the array and the expected
/// shape or type on any inconsistency; "unsupported array encoding" for a pickled array
/// among the required keys.
BodyModel load_body_model(const std::filesystem::path& npz);
/// The rest body's height (the largest extent of v_template) must be 0.5-2.5 m: a model in
/// millimetres or centimetres would otherwise walk 1000x too tall through free space that
/// the collision grid does not cover. InputError naming `source` otherwise; load_body_model
/// calls it.
void check_body_scale(const BodyModel& model, const std::string& source);
/// Writes the model's arrays in the same layout (float64; f as int32; kintree_table as int64
/// with -1 for the root), deflated when `compress`, atomically.
void save_body_model(const std::filesystem::path& npz, const BodyModel& model,
                     bool compress = true);

}  // namespace mogras::body
