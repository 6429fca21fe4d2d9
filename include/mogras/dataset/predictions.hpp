#pragma once
// The predictions file of `mogras evaluate`: full-body grasps (SMPL-X parameters) of named
// methods for the samples of a mogras dataset, one group per method. Layout (all row-aligned
// per method; float32 or float64):
//   /                     attributes predictions_version = 1, dataset_fingerprint (string,
//                         optional: dataset_fingerprint() of the dataset the grasps are for)
//   /methods/<name>/      one group per method (attribute description, optional)
//       sequence_row      K      int64  the sample: its row in the dataset's /sequences
//       transl            K x 3  m      SMPL-X root translation (world: +Z up, floor z = 0)
//       global_orient     K x 3  rad    root axis-angle
//       body_pose         K x 63 rad    21 body joints, axis-angle
//       left_hand_pose    K x 45 rad    15 joints, full axis-angle (not PCA)
//       right_hand_pose   K x 45 rad
//       betas             K x B         optional shape; absent: the sample's own shape
// docs/evaluation.md, "Predictions file", with a converter from per-sample .npz arrays
// (tools/npz_to_predictions.py).
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/core/error.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

inline constexpr std::int64_t kPredictionsVersion = 1;
/// SMPL-X values per grasp: transl 3, global_orient 3, body 63, left hand 45, right hand 45.
inline constexpr int kGraspParams = 159;

/// A predictions file that cannot be used at all (not HDF5, no /methods, another dataset's
/// fingerprint).
class PredictionsError : public mogras::Error {
 public:
  using mogras::Error::Error;
};

struct MethodPredictions {
  std::string name, description;
  std::vector<std::int64_t> sequence_row;  ///< K
  std::vector<double> params;              ///< K x kGraspParams, the order above
  std::vector<double> betas;               ///< K x num_betas, or empty
  int num_betas = 0;
  /// Why the method cannot be scored at all (missing or misshapen columns), "" if it can.
  std::string error;
  std::size_t size() const { return sequence_row.size(); }
  /// Grasp k as a body pose (betas when given, else `default_betas`).
  body::BodyPose pose(std::size_t k, const std::vector<double>& default_betas) const;
  /// Appends a grasp.
  void add(std::int64_t row, const body::BodyPose& pose);
};

/// Hex FNV-1a 64 of the little-endian bytes of /sequences/object_position (S x 3 float64)
/// followed by those of /sequences/object_yaw (S float64): the samples' object placements,
/// which differ between any two datasets worth telling apart. Python:
/// tools/npz_to_predictions.py, fingerprint().
std::string dataset_fingerprint(std::span<const double> object_position,
                                std::span<const double> object_yaw);

/// Reads every method (in name order). Throws PredictionsError naming the file for a file that
/// is not a predictions file or whose dataset_fingerprint differs from `fingerprint`
/// (non-empty). A method with missing or misshapen columns, or with more than `max_rows` rows
/// (each sample is predicted at most once: sizes in the file are bounded before anything is
/// allocated), comes back with `error` set and no rows. Values are not checked here
/// (evaluate_grasps() checks each grasp).
std::vector<MethodPredictions> read_predictions(const std::filesystem::path& path,
                                                const std::string& fingerprint,
                                                std::int64_t max_rows);

/// Collective: writes the methods (each rank holds a contiguous block of every method's rows,
/// in rank order) to `path` (replaced). `fingerprint` goes to the root attribute.
void write_predictions(const std::filesystem::path& path,
                       const std::vector<MethodPredictions>& local, const std::string& fingerprint,
                       const parallel::Comm& comm);

}  // namespace mogras::dataset
