#pragma once
// What every scene of a run shares, built once per rank before the scenes: the body model's
// vertex groups, the walking-clip library (each clip posed once for the alignment) and the
// object library (each object with its signed distance grid). Every rank ends with the same
// resources (deterministic builds; objects are built by one rank each and broadcast).
// Sources that cannot be read are recorded as failures and the run goes on without them
// (docs/architecture.md, step 2 of the data flow).
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "mogras/body/lbs.hpp"
#include "mogras/body/vertex_groups.hpp"
#include "mogras/config/run_config.hpp"
#include "mogras/dataset/splits.hpp"
#include "mogras/geometry/mesh_predicates.hpp"
#include "mogras/grasp/grasp_body.hpp"
#include "mogras/motion/alignment.hpp"
#include "mogras/motion/clip_library.hpp"
#include "mogras/object/object.hpp"
#include "mogras/parallel/comm.hpp"

namespace mogras::dataset {

/// A clip or object source that could not be used.
struct LibraryFailure {
  std::string kind;  ///< "clip" or "object"
  std::string file;
  std::string reason;
};

struct RunResources {
  const body::BodyModel* body = nullptr;
  body::VertexGroups groups;
  motion::ClipLibrary clips;
  std::vector<motion::PreparedClip> prepared;  ///< clips.clips posed once, same order
  std::vector<object::Object> objects;         ///< in configuration order
  /// Split code of each object (splits.hpp) and, per split, the library indices of its
  /// objects: the only ones the placement of a scene of that split may use.
  std::vector<std::uint8_t> object_split;
  std::array<std::vector<int>, kNumSplits> split_objects;
  /// Per object, exact mesh distances for the grasp metrics (null for an open mesh).
  std::vector<std::unique_ptr<const geometry::MeshPredicates>> exact;
  grasp::GraspBody grasp_body;  ///< mean shape; when grasp.enabled
  std::vector<LibraryFailure> failures;
  double clip_seconds = 0, object_seconds = 0;
};

/// Collective. Builds the libraries for `body` (which must outlive the result): clips on every
/// rank (cheap), objects round-robin over the ranks and broadcast (the SDF build dominates),
/// so every rank ends with identical libraries. Throws ConfigError (on every rank) when the
/// configuration asks for approaches but no clip or no object could be loaded, or names an
/// unknown built-in object.
RunResources build_run_resources(const config::RunConfig& cfg, const body::BodyModel& body,
                                 const parallel::Comm& comm);

/// Whether the configuration runs the approach stage (alignment.enabled and a signed
/// distance field to check penetration with).
bool approaches_enabled(const config::RunConfig& cfg);

}  // namespace mogras::dataset
