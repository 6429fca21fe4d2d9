#pragma once
// The placement stage of one approach: an object of the library (of the scene's split only,
// splits.hpp) put on the receptacle within reach of the walk's end pelvis (object::place_object).
// The k-th kept approach of a receptacle tries the object drawn from Rng({seed, hash_string(scene
// id), hash_string("object"), receptacle, k}) first, then the next ones in library order,
// kObjectsTried in all (fewer when the library is smaller); each attempt draws from its own stream
// Rng({seed, hash_string(scene id), hash_string("place"), receptacle, k, attempt}). The approach is
// kept without an object (object = -1) when none fits. Rules of the whole approach stage:
// docs/approaches.md.
#include <cstdint>
#include <span>
#include <vector>

#include "mogras/dataset/scene_record.hpp"
#include "mogras/object/object.hpp"
#include "mogras/object/placement.hpp"
#include "mogras/scene/receptacles.hpp"

namespace mogras::dataset {

inline constexpr int kObjectsTried = 4;

/// Library indices of the objects tried for object slot `slot` of the k-th kept alignment of
/// `receptacle`, in order (empty for an empty library); the objects in `exclude` (those of the
/// alignment's earlier slots) are left out. Slot 0 draws exactly as before slots existed.
std::vector<int> objects_to_try(std::uint64_t seed, std::uint64_t scene_key,
                                std::uint64_t receptacle, std::uint64_t k, int num_objects,
                                std::uint64_t slot = 0, std::span<const int> exclude = {});
/// The same draw among `candidates` (library indices, e.g. the objects of the scene's split,
/// splits.hpp): the i-th of objects_to_try(..., candidates.size(), ...) mapped through
/// candidates. With candidates = 0, 1, ..., n - 1 it is objects_to_try(..., n, ...).
std::vector<int> objects_to_try(std::uint64_t seed, std::uint64_t scene_key,
                                std::uint64_t receptacle, std::uint64_t k,
                                std::span<const int> candidates, std::uint64_t slot = 0,
                                std::span<const int> exclude = {});

/// Places an object (slot `slot`) for the k-th kept alignment of `receptacle` (its index in
/// the scene; `rc` is that receptacle) ending at `end_pelvis`: fills row.object and the object
/// columns of `row` with the first object that fits (none of `exclude`), and counts
/// counts.objects_placed or counts.placement_failures. Only the library indices in
/// `candidates` are tried (null: the whole library).
void place_approach_object(const object::PlacementScene& scene, const scene::Receptacle& rc,
                           std::uint64_t receptacle, std::uint64_t k, const Vec2d& end_pelvis,
                           const std::vector<object::Object>& objects,
                           const object::PlacementOptions& options, std::uint64_t seed,
                           std::uint64_t scene_key, ApproachRow& row, AlignmentCounts& counts,
                           std::uint64_t slot = 0, std::span<const int> exclude = {},
                           const std::vector<int>* candidates = nullptr);

}  // namespace mogras::dataset
